"""OpenSim-style scalar functions (ocp.model.functions) against OpenSim 4.6.

Values come from the float path and from CasADi SX; first and second derivatives from
``casadi.jacobian`` / ``casadi.hessian`` of the SX expression. They are compared with OpenSim's
``calcValue`` / ``calcDerivative`` at many points inside and outside the knot range.

OpenSim runs in a subprocess: the opensim wheel bundles its own libcasadi with the same soname
(libcasadi.so.3.7) as the casadi wheel, so the two cannot be imported in one process (whichever
comes second fails with an undefined symbol). ``pytest.importorskip("opensim")`` cannot be used
here for the same reason: after casadi it would fail to import and silently skip everything.
"""
from __future__ import annotations

import json
import math
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ocp.errors import InputError
from ocp.model.functions import (
    FUNCTION_TYPES,
    Constant,
    Linear,
    Multiplier,
    NaturalCubicSpline,
    Polynomial,
    SimmSpline,
    find_osim_function,
    function_from_osim,
    function_from_spec,
)
from opensim_oracle import opensim_json

GAIT10 = Path(__file__).resolve().parents[2] / "models" / "opensim" / "gait10dof18musc.osim"
RTOL = 1e-12
"""Error allowed, relative to max(|OpenSim value|, 1e-3 * largest |OpenSim value| of that quantity
for that function): relative where the value is not near a zero crossing."""

# ---------------------------------------------------------------------------------------------
# OpenSim reference (subprocess)
# ---------------------------------------------------------------------------------------------
# Reads {"cases": [...]} as JSON on stdin and prints "@@JSON@@" and one result per case (after
# the marker: OpenSim prints warnings on stdout while loading models). A case builds an
# OpenSim function from a spec with OpenSim's Python classes ("spec"), from XML text read by
# OpenSim's own deserializer ("xml"), or takes a CustomJoint transform of a model ("model").
OPENSIM_SCRIPT = textwrap.dedent(
    """
    import json, os, sys, tempfile
    import opensim as osim

    def from_spec(spec):
        kind = spec["type"]
        if kind == "constant":
            return osim.Constant(spec["value"])
        if kind == "linear":
            return osim.LinearFunction(spec["slope"], spec["intercept"])
        if kind == "polynomial":
            return osim.PolynomialFunction(osim.Vector(spec["coefficients"]))
        if kind == "simm_spline":
            spline = osim.SimmSpline()
            for x, y in zip(spec["x"], spec["y"]):
                spline.addPoint(x, y)
            return spline
        if kind == "multiplier":
            inner = from_spec(spec["function"])
            inner.this.disown()  # the MultiplierFunction owns and deletes it
            return osim.MultiplierFunction(inner, spec["scale"])
        raise ValueError("no OpenSim Python class for " + kind)

    def from_xml(text, folder):
        path = os.path.join(folder, "function.xml")
        with open(path, "w") as f:
            f.write('<?xml version="1.0" encoding="UTF-8"?>\\n<OpenSimDocument Version="40000">'
                    + text + '</OpenSimDocument>')
        return osim.Function.safeDownCast(osim.OpenSimObject.makeObjectFromFile(path))

    models = {}
    def from_model(path, joint, axis):
        if path not in models:
            models[path] = osim.Model(path)
        transform = osim.CustomJoint.safeDownCast(models[path].getJointSet().get(joint)).getSpatialTransform()
        names = ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"]
        return transform.getTransformAxis(names.index(axis)).getFunction()

    request = json.load(sys.stdin)
    folder = tempfile.mkdtemp()
    results = []
    for case in request["cases"]:
        if case["kind"] == "spec":
            f = from_spec(case["spec"])
        elif case["kind"] == "xml":
            f = from_xml(case["xml"], folder)
        else:
            f = from_model(case["path"], case["joint"], case["axis"])
        d1, d2 = osim.StdVectorInt([0]), osim.StdVectorInt([0, 0])
        xs = [osim.Vector(1, x) for x in case["x"]]
        results.append({
            "class": f.getConcreteClassName(),
            "value": [f.calcValue(x) for x in xs],
            "d1": [f.calcDerivative(d1, x) for x in xs],
            "d2": [f.calcDerivative(d2, x) for x in xs],
        })
    print("@@JSON@@" + json.dumps(results))
    """
)


def opensim_evaluate(cases: list[dict]) -> list[dict]:
    """OpenSim's class name, value, first and second derivative at each case's ``x``."""
    return opensim_json(OPENSIM_SCRIPT, {"cases": cases})


# ---------------------------------------------------------------------------------------------
# Our side: float path and CasADi AD
# ---------------------------------------------------------------------------------------------
def casadi_evaluate(fn, xs, symbol=ca.SX) -> dict[str, np.ndarray]:
    """Value, d/dx and d2/dx2 by CasADi AD (jacobian, hessian) of the symbolic expression."""
    x = symbol.sym("x")
    expr = fn(x)
    assert isinstance(expr, symbol)
    f = ca.Function("f", [x], [expr, ca.jacobian(expr, x), ca.hessian(expr, x)[0]])
    rows = [[float(v) for v in f(xi)] for xi in xs]
    value, d1, d2 = np.array(rows).T
    return {"value": value, "d1": d1, "d2": d2}


def relative_errors(ours: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """|ours - ref| / max(|ref|, 1e-3 max|ref|, tiny): relative away from zero crossings."""
    ref = np.asarray(ref, dtype=float)
    floor = max(1e-3 * float(np.max(np.abs(ref))), 1e-300)
    return np.abs(np.asarray(ours) - ref) / np.maximum(np.abs(ref), floor)


def assert_matches_opensim(fn, xs, reference: dict) -> dict[str, float]:
    """Assert the float path, SX and MX match OpenSim to RTOL; return the max errors."""
    sx = casadi_evaluate(fn, xs, ca.SX)
    mx = casadi_evaluate(fn, xs, ca.MX)
    floats = np.array([fn(float(x)) for x in xs])
    assert all(type(fn(float(x))) is float for x in xs[:3])
    errors = {
        "value (float)": relative_errors(floats, reference["value"]),
        "value (SX)": relative_errors(sx["value"], reference["value"]),
        "value (MX)": relative_errors(mx["value"], reference["value"]),
        "d1 (SX AD)": relative_errors(sx["d1"], reference["d1"]),
        "d1 (MX AD)": relative_errors(mx["d1"], reference["d1"]),
        "d2 (SX AD)": relative_errors(sx["d2"], reference["d2"]),
        "d2 (MX AD)": relative_errors(mx["d2"], reference["d2"]),
    }
    for name, err in errors.items():
        worst = int(np.argmax(err))
        assert err[worst] <= RTOL, f"{fn!r}: {name} off by {err[worst]:.3g} (relative) at x = {xs[worst]!r}"
    return {name: float(err.max()) for name, err in errors.items()}


def sample_points(knots) -> list[float]:
    """Points in and around [knots[0], knots[-1]]: a dense grid, the knots themselves, points
    1e-9 on either side of each knot, and points far outside. (Points within 2e-13 of an end
    knot are tested separately, see test_end_knot_tolerance_of_opensim.)"""
    lo, hi = float(knots[0]), float(knots[-1])
    span = hi - lo
    xs = list(np.linspace(lo, hi, 97))
    for k in knots:
        xs += [float(k), float(k) - 1e-9, float(k) + 1e-9]
    xs += [lo - d * span for d in (1e-6, 0.01, 0.3, 2.0)] + [hi + d * span for d in (1e-6, 0.01, 0.3, 2.0)]
    return sorted(xs)


# ---------------------------------------------------------------------------------------------
# Cases
# ---------------------------------------------------------------------------------------------
def _random_spline(rng: np.random.Generator, n: int) -> dict:
    x = np.cumsum(rng.uniform(0.02, 0.6, n)) - 1.0
    return {"type": "simm_spline", "x": x.tolist(), "y": rng.normal(0.0, 0.05, n).tolist()}


_rng = np.random.default_rng(4_2_0)
KNEE_X1 = {"type": "simm_spline",  # gait10dof18musc knee_r translation1
           "x": [-2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344, 0.337395,
                 0.490178, 1.52146, 2.0944],
           "y": [-0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435, -0.005574,
                 -0.005435, -0.00525]}
SPEC_CASES = {
    "constant": {"type": "constant", "value": 0.37},
    "constant_zero": {"type": "constant", "value": 0.0},
    "linear_identity": {"type": "linear", "slope": 1.0, "intercept": 0.0},
    "linear": {"type": "linear", "slope": -2.5, "intercept": 0.3},
    "polynomial_quartic": {"type": "polynomial",  # subject_walk_scaled.osim, highest power first
                           "coefficients": [0.0108320945, -0.0252183255, -0.0328478104, 0.079100012, -1.47e-08]},
    "polynomial_constant": {"type": "polynomial", "coefficients": [2.0]},
    "polynomial_linear": {"type": "polynomial", "coefficients": [3.0, -1.0]},
    "spline_2_points": {"type": "simm_spline", "x": [-2.0944, 0.1745], "y": [0.0014, 0.0027]},
    "spline_3_points": {"type": "simm_spline", "x": [-1.0, 0.2, 0.5], "y": [0.3, -0.1, 0.25]},
    "spline_4_points": {"type": "simm_spline", "x": [0.0, 1.0, 2.0, 3.0], "y": [0.0, 2.0, 1.5, 4.0]},
    "spline_5_points": {"type": "simm_spline", "x": [-0.5, -0.1, 0.0, 0.7, 2.0], "y": [1.0, 0.2, 0.1, -0.4, 0.0]},
    "spline_knee": KNEE_X1,
    "spline_close_knots": {"type": "simm_spline",  # 1.7e-4 spacing, as in the patella path points
                           "x": [-0.174533, 0.0, 0.00017453, 0.00034907, 0.0279253, 0.0872665],
                           "y": [0.0534299, 0.0617576, 0.0617669, 0.0617762, 0.0633083, 0.066994]},
    **{f"spline_random_{n}": _random_spline(_rng, n) for n in (6, 9, 14, 20)},
    "multiplier_spline": {"type": "multiplier", "scale": 0.966732152034662, "function": KNEE_X1},
    "multiplier_nested": {"type": "multiplier", "scale": -1.5,
                          "function": {"type": "multiplier", "scale": 0.25,
                                       "function": {"type": "polynomial", "coefficients": [1.0, -2.0, 0.5, 3.0]}}},
}


def _x_range(spec: dict) -> list[float]:
    if "x" in spec:
        return spec["x"]
    if spec["type"] == "multiplier":
        return _x_range(spec["function"])
    return [-2.0, 2.0]


def spec_to_osim_xml(spec: dict, name: str | None = "function") -> str:
    """OpenSim XML for a spec, in the shapes used by the .osim files (e.g. gait10dof18musc)."""
    attr = f' name="{name}"' if name else ""
    numbers = lambda values: " ".join(repr(float(v)) for v in values)
    kind = spec["type"]
    if kind == "constant":
        return f"<Constant{attr}><value>{spec['value']!r}</value></Constant>"
    if kind == "linear":
        return f"<LinearFunction{attr}><coefficients> {spec['slope']!r} {spec['intercept']!r}</coefficients></LinearFunction>"
    if kind == "polynomial":
        return f"<PolynomialFunction{attr}><coefficients>{numbers(spec['coefficients'])}</coefficients></PolynomialFunction>"
    if kind in ("simm_spline", "natural_cubic_spline"):
        tag = "SimmSpline" if kind == "simm_spline" else "NaturalCubicSpline"
        return f"<{tag}{attr}><x> {numbers(spec['x'])}</x><y> {numbers(spec['y'])}</y></{tag}>"
    if kind == "multiplier":
        inner = spec_to_osim_xml(spec["function"], None)
        return f"<MultiplierFunction{attr}><function>{inner}</function><scale>{spec['scale']!r}</scale></MultiplierFunction>"
    raise ValueError(kind)


# ---------------------------------------------------------------------------------------------
# Against OpenSim
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def opensim_results():
    """OpenSim results for every SPEC_CASES entry, built from Python objects and from XML,
    plus the natural_cubic_spline variants (XML only: OpenSim 4.6 has no Python class)."""
    cases = []
    for name, spec in SPEC_CASES.items():
        xs = sample_points(_x_range(spec))
        cases.append({"name": name, "kind": "spec", "spec": spec, "x": xs})
        cases.append({"name": name, "kind": "xml", "xml": spec_to_osim_xml(spec), "x": xs})
        if spec["type"] == "simm_spline":
            natural = dict(spec, type="natural_cubic_spline")
            cases.append({"name": name + "_natural", "kind": "xml", "xml": spec_to_osim_xml(natural), "x": xs,
                          "spec": natural})
    results = opensim_evaluate(cases)
    return {(c["name"], c["kind"]): dict(r, case=c) for c, r in zip(cases, results)}


@pytest.mark.parametrize("name", list(SPEC_CASES))
def test_spec_matches_opensim_python_object(opensim_results, name):
    result = opensim_results[(name, "spec")]
    fn = function_from_spec(SPEC_CASES[name], f"SPEC_CASES[{name!r}]")
    assert_matches_opensim(fn, result["case"]["x"], result)


@pytest.mark.parametrize("name", list(SPEC_CASES))
def test_osim_xml_matches_opensim_deserializer(opensim_results, name):
    result = opensim_results[(name, "xml")]
    element = ET.fromstring(result["case"]["xml"])
    fn = function_from_osim(element)
    assert fn == function_from_spec(SPEC_CASES[name], name)
    assert_matches_opensim(fn, result["case"]["x"], result)


@pytest.mark.parametrize("name", [n for n, s in SPEC_CASES.items() if s["type"] == "simm_spline"])
def test_natural_cubic_spline_is_opensims_simm_spline(opensim_results, name):
    """OpenSim 4.x reads <NaturalCubicSpline> as a SimmSpline (it is not a natural spline)."""
    result = opensim_results[(name + "_natural", "xml")]
    assert result["class"] == "SimmSpline"
    fn = function_from_osim(ET.fromstring(result["case"]["xml"]))
    assert isinstance(fn, NaturalCubicSpline)
    assert fn == function_from_spec(result["case"]["spec"], name)
    assert_matches_opensim(fn, result["case"]["x"], result)


def test_end_knot_tolerance_of_opensim():
    """Within 2e-13 (ROUNDOFF_ERROR) of an end knot OpenSim returns y[0] (y[-1]) exactly; here
    the end segment's cubic is used, which differs by at most 2e-13 * |slope|."""
    spec = SPEC_CASES["spline_4_points"]  # y[0] = 0: no relative comparison possible there
    fn = function_from_spec(spec, "spline_4_points")
    lo, hi = spec["x"][0], spec["x"][-1]
    xs = [lo + 1e-13, lo + 2e-13, hi - 1e-13, hi - 2e-13]
    (result,) = opensim_evaluate([{"kind": "spec", "spec": spec, "x": xs}])
    assert result["value"] == [spec["y"][0], spec["y"][0], spec["y"][-1], spec["y"][-1]]
    slopes = fn.coefficients[0]
    for x, ref, slope in zip(xs, result["value"], [slopes[0]] * 2 + [slopes[-1]] * 2):
        assert 0.0 < abs(fn(x) - ref) <= 2.1e-13 * abs(slope)
    ours = casadi_evaluate(fn, xs)
    np.testing.assert_allclose(ours["d1"], result["d1"], rtol=1e-11)
    np.testing.assert_allclose(ours["d2"], result["d2"], rtol=1e-11)


def _custom_joint_axis(root: ET.Element, joint: str, axis: str) -> ET.Element:
    joint_element = next(j for j in root.iter("CustomJoint") if j.get("name") == joint)
    return next(a for a in joint_element.iter("TransformAxis") if a.get("name") == axis)


@pytest.mark.skipif(not GAIT10.is_file(), reason=f"{GAIT10} not found")
def test_gait10dof18musc_knee_splines_match_opensim_model():
    """The knee translations of gait10dof18musc.osim read by function_from_osim against the
    functions of the model loaded by OpenSim."""
    root = ET.parse(GAIT10).getroot()
    cases, functions = [], []
    for joint in ("knee_r", "knee_l"):
        for axis in ("rotation1", "translation1", "translation2"):
            fn = function_from_osim(find_osim_function(_custom_joint_axis(root, joint, axis)))
            functions.append(fn)
            xs = sample_points(fn.x if isinstance(fn, SimmSpline) else [-2.0944, 2.0944])
            cases.append({"kind": "model", "path": str(GAIT10), "joint": joint, "axis": axis, "x": xs})
    results = opensim_evaluate(cases)
    assert [type(f).__name__ for f in functions[:3]] == ["Linear", "SimmSpline", "SimmSpline"]
    for fn, case, result in zip(functions, cases, results):
        assert_matches_opensim(fn, case["x"], result)


@pytest.mark.skipif(not GAIT10.is_file(), reason=f"{GAIT10} not found")
def test_every_gait10dof18musc_function_matches_opensim():
    """Every function element of gait10dof18musc.osim (joints and moving path points), each
    given to OpenSim's deserializer as XML."""
    root = ET.parse(GAIT10).getroot()
    elements = [e for e in root.iter() if e.tag in ("SimmSpline", "LinearFunction", "Constant", "MultiplierFunction")]
    assert sum(e.tag == "SimmSpline" for e in elements) == 16
    functions = [function_from_osim(e) for e in elements]
    cases = [{"kind": "xml", "xml": ET.tostring(e, encoding="unicode"),
              "x": sample_points(f.x if isinstance(f, SimmSpline) else [-2.0944, 2.0944])}
             for e, f in zip(elements, functions)]
    for fn, case, result in zip(functions, cases, opensim_evaluate(cases)):
        assert_matches_opensim(fn, case["x"], result)


# ---------------------------------------------------------------------------------------------
# Properties that need no OpenSim
# ---------------------------------------------------------------------------------------------
@st.composite
def spline_specs(draw, min_points: int = 2):
    n = draw(st.integers(min_points, 12))
    steps = draw(st.lists(st.floats(1e-3, 2.0), min_size=n - 1, max_size=n - 1))
    x0 = draw(st.floats(-3.0, 3.0))
    x = list(np.cumsum([x0, *steps]))
    y = draw(st.lists(st.floats(-1.0, 1.0), min_size=n, max_size=n))
    return {"type": "simm_spline", "x": x, "y": y}


@settings(max_examples=60, deadline=None)
@given(spline_specs())
def test_spline_interpolates_knots_and_extrapolates_linearly(spec):
    fn = function_from_spec(spec, "spec")
    scale = max(1.0, max(abs(fn(x)) for x in sample_points(spec["x"])))  # splines can overshoot a lot
    for x, y in zip(spec["x"], spec["y"]):
        assert fn(x) == pytest.approx(y, abs=1e-13 * scale)
    b = fn.coefficients[0]
    lo, hi = spec["x"][0], spec["x"][-1]
    assert fn(lo - 0.5) == pytest.approx(spec["y"][0] - 0.5 * b[0], rel=1e-14, abs=1e-14 * scale)
    assert fn(hi + 0.5) == pytest.approx(spec["y"][-1] + 0.5 * b[-1], rel=1e-14, abs=1e-14 * scale)


@settings(max_examples=40, deadline=None)
@given(spline_specs())
def test_float_and_symbolic_evaluation_agree_and_spec_round_trips(spec):
    fn = function_from_spec(spec, "spec")
    assert function_from_spec(fn.to_spec(), "round trip") == fn
    xs = sample_points(spec["x"])[::5]
    sx = casadi_evaluate(fn, xs)["value"]
    assert np.array_equal(sx, [fn(x) for x in xs])


def test_spline_is_c2_inside_and_c1_at_the_ends():
    fn = function_from_spec(SPEC_CASES["spline_knee"], "knee")
    derivatives = lambda x: casadi_evaluate(fn, [x - 1e-10, x + 1e-10])
    for k in fn.x[1:-1]:
        d = derivatives(k)
        assert d["d1"][0] == pytest.approx(d["d1"][1], abs=1e-8)
        assert d["d2"][0] == pytest.approx(d["d2"][1], abs=1e-6)
    for end in (fn.x[0], fn.x[-1]):
        d = derivatives(end)
        assert d["d1"][0] == pytest.approx(d["d1"][1], abs=1e-8)
        assert 0.0 in d["d2"] and abs(d["d2"]).max() > 1e-3  # linear outside, curved inside


def test_three_point_spline_is_the_parabola_and_two_point_spline_the_line():
    x, y = [-1.0, 0.2, 0.5], [0.3, -0.1, 0.25]
    parabola = np.polyfit(x, y, 2)
    fn = SimmSpline(x, y)
    for xi in np.linspace(-1.0, 0.5, 11):
        assert fn(xi) == pytest.approx(np.polyval(parabola, xi), abs=1e-14)
    line = SimmSpline([0.0, 2.0], [1.0, 2.0])
    assert [line(v) for v in (-1.0, 0.5, 3.0)] == [0.5, 1.25, 2.5]


def test_polynomial_coefficients_are_highest_power_first():
    assert Polynomial([2.0, 3.0, 5.0])(10.0) == 2.0 * 100 + 3.0 * 10 + 5.0


def test_call_types():
    fn = SimmSpline([0.0, 1.0, 2.0], [0.0, 1.0, 0.0])
    assert type(fn(1)) is float and type(fn(np.float64(0.5))) is float and type(fn(ca.DM(0.5))) is float
    assert isinstance(fn(ca.SX.sym("q")), ca.SX) and isinstance(fn(ca.MX.sym("q")), ca.MX)
    assert isinstance(Constant(2.0)(ca.SX.sym("q")), ca.SX) and Constant(2.0)(7.0) == 2.0
    with pytest.raises(ValueError, match="scalar"):
        fn(ca.SX.sym("q", 2))


def test_to_spec_round_trip_of_every_type():
    for name, spec in SPEC_CASES.items():
        fn = function_from_spec(spec, name)
        assert fn.to_spec() == json.loads(json.dumps(fn.to_spec()))  # plain data
        assert function_from_spec(fn.to_spec(), name) == fn
    nested = Multiplier(2.0, NaturalCubicSpline([0.0, 1.0], [1.0, 2.0]))
    assert function_from_spec(nested.to_spec(), "nested") == nested
    assert Linear(1.0, 0.0).to_spec() == {"type": "linear", "slope": 1.0, "intercept": 0.0}


# ---------------------------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------------------------
WHERE = "models/x/model.yaml: joints.knee.transforms[3].function"


@pytest.mark.parametrize("spec, where, message", [
    ({"type": "cubic"}, WHERE + ".type", "unknown function type 'cubic'; valid types: " + ", ".join(FUNCTION_TYPES)),
    ({"value": 1.0}, WHERE, "missing key 'type'; valid types: constant, linear"),
    ("linear", WHERE, "expected a mapping"),
    ({"type": "linear", "slope": 1.0}, WHERE, "missing key 'intercept' for function type 'linear'"),
    ({"type": "constant", "value": 1.0, "slope": 2.0}, WHERE, "unexpected key 'slope' for function type 'constant'"),
    ({"type": "constant", "value": "1"}, WHERE + ".value", "expected a number, got str"),
    ({"type": "constant", "value": True}, WHERE + ".value", "expected a number, got bool"),
    ({"type": "constant", "value": math.inf}, WHERE + ".value", "expected a finite number"),
    ({"type": "simm_spline", "x": [0.0, 1.0, 1.0], "y": [0.0, 1.0, 2.0]}, WHERE + ".x",
     r"x must be strictly increasing, but x\[2\] = 1.0 <= x\[1\] = 1.0"),
    ({"type": "simm_spline", "x": [0.0, 2.0, 1.0], "y": [0.0, 1.0, 2.0]}, WHERE + ".x", "strictly increasing"),
    ({"type": "natural_cubic_spline", "x": [0.0, 1.0, 2.0], "y": [0.0, 1.0]}, WHERE + ".y",
     "x and y must have the same length, got 3 x and 2 y values"),
    ({"type": "simm_spline", "x": [0.0], "y": [1.0]}, WHERE + ".x", "at least 2 points, got 1"),
    ({"type": "simm_spline", "x": 0.0, "y": [1.0]}, WHERE + ".x", "expected a list of numbers, got float"),
    ({"type": "simm_spline", "x": [0.0, "a"], "y": [1.0, 2.0]}, WHERE + ".x[1]", "expected a number"),
    ({"type": "polynomial", "coefficients": []}, WHERE + ".coefficients", "at least one coefficient"),
    ({"type": "multiplier", "scale": 2.0, "function": {"type": "simm_spline", "x": [1.0, 0.0], "y": [0.0, 1.0]}},
     WHERE + ".function.x", "strictly increasing"),
    ({"type": "multiplier", "scale": 2.0, "function": {"type": "sine"}}, WHERE + ".function.type", "unknown"),
])
def test_bad_specs_raise_input_error(spec, where, message):
    with pytest.raises(InputError, match=message) as info:
        function_from_spec(spec, WHERE)
    assert info.value.where == where
    assert str(info.value).startswith(where + ": ")


@pytest.mark.parametrize("xml, message", [
    ("<Sine name='function'><amplitude>1</amplitude></Sine>",
     "unsupported OpenSim function <Sine>; supported: Constant, LinearFunction, SimmSpline"),
    ("<SimmSpline name='function'><x>0 1 2</x><y>0 1</y></SimmSpline>", "same length"),
    ("<SimmSpline name='function'><x>0 1 x</x><y>0 1 2</y></SimmSpline>", "expected numbers, got '0 1 x'"),
    ("<SimmSpline name='function'><y>0 1 2</y></SimmSpline>", "has no <x>"),
    ("<LinearFunction name='function'><coefficients>1 0 2</coefficients></LinearFunction>",
     r"expected 2 numbers \(slope intercept\), got 3"),
    ("<MultiplierFunction><function></function><scale>2</scale></MultiplierFunction>",
     "no supported function element"),
])
def test_bad_osim_elements_raise_input_error(xml, message):
    with pytest.raises(InputError, match=message):
        function_from_osim(ET.fromstring(xml), "gait.osim: knee_r.translation1")


def test_osim_defaults_are_opensims():
    assert function_from_osim(ET.fromstring("<Constant/>")) == Constant(0.0)
    assert function_from_osim(ET.fromstring("<LinearFunction/>")) == Linear(1.0, 0.0)
    assert function_from_osim(ET.fromstring("<PolynomialFunction/>")) == Polynomial((1.0,))
    assert function_from_osim(ET.fromstring("<MultiplierFunction><function><Constant><value>3</value></Constant>"
                                            "</function></MultiplierFunction>")) == Multiplier(1.0, Constant(3.0))
