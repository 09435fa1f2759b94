""".osim reading (ocp.model.osim) against OpenSim 4.6.

For the four shipped OpenSim models and a generated "zoo" model (every supported joint type
with random offsets, a CustomJoint with random non-orthogonal axes and linear / polynomial /
spline / multiplier / constant functions, nested offset frames, a marker, a contact sphere and
a rotated half-space), at 20 random coordinate values within the ranges, speeds and
accelerations, sinew's Skeleton is compared with OpenSim on: body frame origins and rotation
matrices, marker and contact positions, total mass, whole-body centre of mass, kinetic energy,
mass matrix, and inverse dynamics with every force disabled (gravity only, plus the inertial
terms; also at zero speed and acceleration).

OpenSim runs in a subprocess: the opensim wheel bundles its own libcasadi with the same soname
as the casadi wheel, so the two cannot be imported in one process. For the same reason
``pytest.importorskip("opensim")`` cannot be used here (after casadi it would fail to import
and silently skip); ``importlib.util.find_spec`` checks that it is installed.

Conventions reconciled in the OpenSim script:

* OpenSim's mass matrix and inverse dynamics are in Simbody's mobility order; each
  coordinate's mobility index is found by setting its speed alone to 1 and reading the state's
  ``u`` vector.
* For BallJoint and FreeJoint, OpenSim's coordinate *speeds* are the angular velocity of the
  child joint frame in the parent joint frame (expressed in the parent), not the rates of the
  Euler angle coordinates, while sinew's speeds are always coordinate rates. With ``u = E v``,
  ``du/dt = E a + dE/dt v``, the OpenSim results are mapped as ``M = Eᵀ M_u E`` and
  ``tau = Eᵀ tau_u``. (For every other joint, and all shipped models, ``E = I``.)
* ``squatToStand_3dof9musc`` has a CoordinateCouplerConstraint (``knee_angle_r_beta`` follows
  ``knee_angle_r``), which sinew ignores: its dependent coordinate is set freely in both. OpenSim's
  InverseDynamicsSolver ignores constraints too, so its inverse dynamics is comparable.
"""
from __future__ import annotations

import dataclasses
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest
from ocp.errors import InputError
from ocp.model import load_model
from ocp.model.osim import UnsupportedOsimWarning, load_osim
from ocp.model.skeleton import Skeleton
from opensim_oracle import needs_opensim, opensim_json

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ["2D_gait", "gait10dof18musc", "squatToStand_3dof9musc", "arm26"]
MODELS = SHIPPED + ["zoo"]
N_SAMPLES = 20
TOL_KINEMATICS = 1e-9  # m, and rotation matrix entries
TOL_DYNAMICS = 1e-8  # relative

# Reads {"models": {name: path}, "zoo": path, "n": int, "seed": int} on stdin, builds the zoo
# model and writes it to the "zoo" path, then prints "@@JSON@@" and {"zoo_osim": the zoo model's
# text, "models": {name: results}} as JSON (the text rebuilds the zoo from a stored answer).
OPENSIM_SCRIPT = textwrap.dedent(
    r"""
    import json, sys
    import numpy as np
    import opensim as osim

    osim.Logger.setLevelString("Off")

    def v3(x):
        return osim.Vec3(*[float(c) for c in x])

    def vec(v, n=3):
        return [v.get(i) for i in range(n)]

    def mat(R):
        return [[R.get(i, j) for j in range(3)] for i in range(3)]

    def rot_x(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    def rot_y(b):
        c, s = np.cos(b), np.sin(b)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def build_zoo(path, rng):
        model = osim.Model()
        model.setName("zoo")
        model.setGravity(osim.Vec3(0.3, -9.7, 0.2))

        def body(name):
            Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            I = Q @ np.diag(rng.uniform(0.02, 0.04, 3)) @ Q.T
            b = osim.Body(name, float(rng.uniform(0.5, 3.0)), v3(rng.uniform(-0.1, 0.1, 3)),
                          osim.Inertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]))
            model.addBody(b)
            return b

        def loc():
            return v3(rng.uniform(-0.2, 0.2, 3))

        def ori():
            return v3(rng.uniform(-1.0, 1.0, 3))

        b = [body(f"b{i}") for i in range(10)]
        joints = [
            osim.FreeJoint("free", model.getGround(), loc(), ori(), b[0], loc(), ori()),
            osim.BallJoint("ball", b[0], loc(), ori(), b[1], loc(), ori()),
            osim.UniversalJoint("universal", b[1], loc(), ori(), b[2], loc(), ori()),
            osim.GimbalJoint("gimbal", b[2], loc(), ori(), b[3], loc(), ori()),
            osim.SliderJoint("slider", b[3], loc(), ori(), b[4], loc(), ori()),
            osim.PlanarJoint("planar", b[4], loc(), ori(), b[5], loc(), ori()),
        ]
        st = osim.SpatialTransform()
        spline = osim.SimmSpline()
        for x, y in zip([-1.5, -0.7, 0.0, 0.4, 1.5], [0.02, -0.01, 0.03, 0.05, -0.02]):
            spline.addPoint(x, y)
        inner = spline.clone()
        inner.thisown = False  # the MultiplierFunction owns (and deletes) it
        axes = [
            ("c_a", osim.LinearFunction(1.0, 0.0)),
            ("c_b", osim.LinearFunction(-1.0, 0.3)),
            ("", osim.Constant(0.4)),
            ("c_a", osim.PolynomialFunction(osim.Vector([0.05, -0.02, 0.1]))),
            ("c_c", osim.LinearFunction(1.0, 0.0)),
            ("c_b", osim.MultiplierFunction(inner, 0.7)),
        ]
        for i, (coordinate, function) in enumerate(axes):
            axis = st.updTransformAxis(i)
            axis.setAxis(v3(rng.normal(size=3)))
            names = osim.ArrayStr()
            if coordinate:
                names.append(coordinate)
            axis.setCoordinateNames(names)
            axis.set_function(function)
        joints.append(osim.CustomJoint("custom", b[5], loc(), ori(), b[6], loc(), ori(), st))
        site = osim.PhysicalOffsetFrame()
        site.setName("b6_site")
        site.setParentFrame(b[6])
        site.set_translation(loc())
        site.set_orientation(ori())
        b[6].addComponent(site)
        joints.append(osim.PinJoint("pin", site, loc(), ori(), b[7], loc(), ori()))
        joints.append(osim.WeldJoint("weld", b[7], loc(), ori(), b[8], loc(), ori()))
        joints.append(osim.PinJoint("pin2", b[8], b[9]))  # sockets straight on the bodies
        for j in joints:
            model.addJoint(j)
        model.addMarker(osim.Marker("site_marker", site, loc()))
        model.addMarker(osim.Marker("b9_marker", b[9], loc()))
        plane = osim.ContactHalfSpace(loc(), ori(), site, "plane")
        sphere = osim.ContactSphere(0.03, loc(), b[8], "sphere")
        model.addContactGeometry(plane)
        model.addContactGeometry(sphere)
        force = osim.SmoothSphereHalfSpaceForce("contact", sphere, plane)
        force.set_stiffness(1e6)
        model.addForce(force)
        actuator = osim.CoordinateActuator("c_a")
        actuator.setName("act")
        model.addForce(actuator)
        model.finalizeConnections()
        for c in model.getCoordinateSet():
            bound = 0.3 if c.getMotionType() == 2 else 1.2
            c.setRangeMin(-bound)
            c.setRangeMax(bound)
        model.printToXML(path)

    def euler_rate_map(q, qd, qdd):
        # Ball/Free: angular velocity in the parent frame w = E(q) qd, and dw/dt (Simbody's u)
        a, b = q[0], q[1]
        c1 = np.array([1.0, 0.0, 0.0])
        c2 = rot_x(a) @ [0.0, 1.0, 0.0]
        c3 = rot_x(a) @ rot_y(b) @ [0.0, 0.0, 1.0]
        E = np.column_stack([c1, c2, c3])
        dc2 = qd[0] * np.cross(c1, c2)
        dc3 = np.cross(qd[0] * c1 + qd[1] * c2, c3)
        return E, E @ qdd + qd[1] * dc2 + qd[2] * dc3

    def run(path, n, rng):
        model = osim.Model(path)
        state = model.initSystem()
        coords = model.getCoordinateSet()
        names = [coords.get(i).getName() for i in range(coords.getSize())]
        nc, nu = len(names), state.getNU()
        perm = []  # mobility (u) index of each coordinate
        for i in range(nc):
            for k in range(nc):
                coords.get(k).setSpeedValue(state, 1.0 if k == i else 0.0)
            perm.append(int(np.argmax(np.abs(vec(state.getU(), nu)))))
        assert sorted(perm) == list(range(nu)), perm
        euler = []  # coordinate indices of Ball/Free rotations
        for joint in model.getJointSet():
            if joint.getConcreteClassName() in ("BallJoint", "FreeJoint"):
                euler.append([names.index(joint.get_coordinates(k).getName()) for k in range(3)])
        for component in model.getComponentsList():
            force = osim.Force.safeDownCast(component)
            if force is not None:
                force.setAppliesForce(state, False)
        matter = model.getMatterSubsystem()
        solver = osim.InverseDynamicsSolver(model)
        spheres = [osim.SmoothSphereHalfSpaceForce.safeDownCast(c) for c in model.getComponentsList()]
        spheres = [s for s in spheres if s is not None]
        out = {"names": names, "total_mass": model.getTotalMass(state),
               "gravity": vec(model.getGravity()), "samples": []}

        def inverse_dynamics(u, udot):
            for i in range(nc):
                coords.get(i).setSpeedValue(state, u[i])
            ud = osim.Vector(nu, 0.0)
            for i in range(nc):
                ud.set(perm[i], udot[i])
            model.realizeDynamics(state)
            tau = solver.solve(state, ud)
            return np.array([tau.get(perm[i]) for i in range(nc)])

        for _ in range(n):
            q = np.array([rng.uniform(c.getRangeMin(), c.getRangeMax()) for c in coords])
            v, a = rng.normal(size=nc), rng.normal(size=nc)
            for i in range(nc):
                coords.get(i).setValue(state, q[i], False)
            B, u, udot = np.eye(nc), v.copy(), a.copy()
            for idx in euler:
                E, w_dot = euler_rate_map(q[idx], v[idx], a[idx])
                B[np.ix_(idx, idx)] = E
                u[idx], udot[idx] = E @ v[idx], w_dot
            for i in range(nc):
                coords.get(i).setSpeedValue(state, u[i])
            model.realizeVelocity(state)
            res = {"q": dict(zip(names, q.tolist())), "v": dict(zip(names, v.tolist())),
                   "a": dict(zip(names, a.tolist()))}
            res["bodies"] = {}
            for body in model.getBodySet():
                T = body.getTransformInGround(state)
                res["bodies"][body.getName()] = [vec(T.p()), mat(T.R())]
            res["markers"] = {m.getName(): vec(m.getLocationInGround(state)) for m in model.getMarkerSet()}
            res["spheres"] = {}
            for force in spheres:
                sphere = osim.ContactSphere.safeDownCast(force.getConnectee("sphere"))
                res["spheres"][force.getName()] = vec(
                    sphere.getFrame().findStationLocationInGround(state, sphere.get_location()))
            res["half_spaces"] = {}
            for g in model.getContactGeometrySet():
                if g.getConcreteClassName() == "ContactHalfSpace":
                    frame = g.getFrame().getTransformInGround(state)
                    offset = g.getTransform()
                    R_frame, R_offset = np.array(mat(frame.R())), np.array(mat(offset.R()))
                    origin = np.array(vec(frame.p())) + R_frame @ np.array(vec(offset.p()))
                    res["half_spaces"][g.getName()] = [origin.tolist(), (R_frame @ R_offset).tolist()]
            res["com"] = vec(model.calcMassCenterPosition(state))
            res["ke"] = model.calcKineticEnergy(state)
            M = osim.Matrix()
            matter.calcM(state, M)
            Mu = np.array([[M.get(i, j) for j in range(nu)] for i in range(nu)])[np.ix_(perm, perm)]
            res["M"] = (B.T @ Mu @ B).tolist()
            res["tau"] = (B.T @ inverse_dynamics(u, udot)).tolist()
            res["tau_gravity"] = (B.T @ inverse_dynamics(np.zeros(nc), np.zeros(nc))).tolist()
            out["samples"].append(res)
        return out

    request = json.load(sys.stdin)
    rng = np.random.default_rng(request["seed"])
    build_zoo(request["zoo"], rng)
    results = {name: run(path, request["n"], rng) for name, path in request["models"].items()}
    with open(request["zoo"]) as f:
        zoo = f.read()
    sys.stdout.write("\n@@JSON@@" + json.dumps({"zoo_osim": zoo, "models": results}))
    """
)


def _load(path: Path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnsupportedOsimWarning)
        return load_osim(path)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    """OpenSim results for every model (one subprocess) and the sinew Skeletons."""
    zoo = tmp_path_factory.mktemp("osim") / "zoo.osim"
    paths = {m: str(ROOT / "models" / "opensim" / f"{m}.osim") for m in SHIPPED}
    paths["zoo"] = str(zoo)
    request = {"models": paths, "zoo": str(zoo), "n": N_SAMPLES, "seed": 20240601}
    out = opensim_json(OPENSIM_SCRIPT, request, skip_import_errors=False)
    zoo.write_text(out["zoo_osim"])  # already written by live OpenSim; not by a stored answer
    results = out["models"]
    for name, path in paths.items():
        # the couplers removed: every coordinate free, as in these OpenSim samples (which set
        # each coordinate without assembling); the coupled skeleton is tested further below
        results[name]["skeleton"] = Skeleton(dataclasses.replace(_load(Path(path)), couplers=()))
    return results


def _samples(ref: dict, name: str):
    """(skeleton, [(q, v, a, OpenSim sample)]) with q, v, a in sinew's coordinate order."""
    sk = ref[name]["skeleton"]
    out = []
    for s in ref[name]["samples"]:
        q, v, a = (np.array([s[k][c] for c in sk.coordinate_names]) for k in ("q", "v", "a"))
        out.append((q, v, a, s))
    return sk, out


def _to_sinew_order(sk, names: list[str]) -> list[int]:
    return [names.index(c) for c in sk.coordinate_names]


# ------------------------------------------------------------------------------ against OpenSim
@needs_opensim
@pytest.mark.parametrize("name", MODELS)
def test_coordinates_mass_and_gravity_match_opensim(reference, name):
    ref = reference[name]
    sk = ref["skeleton"]
    assert sorted(sk.coordinate_names) == sorted(ref["names"])
    assert sk.spec.total_mass == pytest.approx(ref["total_mass"], rel=1e-12)
    np.testing.assert_allclose(sk.spec.gravity, ref["gravity"], rtol=0, atol=1e-15)


@needs_opensim
@pytest.mark.parametrize("name", MODELS)
def test_body_frames_match_opensim(reference, name):
    sk, samples = _samples(reference, name)
    assert set(sk.body_names) == set(samples[0][3]["bodies"])
    for q, _, _, s in samples:
        for body, (p, R) in s["bodies"].items():
            np.testing.assert_allclose(np.array(sk.frame_position(body)(q)).ravel(), p, rtol=0,
                                       atol=TOL_KINEMATICS, err_msg=f"{name} {body} origin")
            np.testing.assert_allclose(np.array(sk.frame_rotation(body)(q)), R, rtol=0,
                                       atol=TOL_KINEMATICS, err_msg=f"{name} {body} rotation")


@needs_opensim
def test_spline_knee_is_exercised(reference):
    """gait10dof18musc's knee translates along SimmSplines of the knee angle: the tibia origin
    in the femur frame moves by millimetres over the samples (and matched OpenSim above)."""
    sk, samples = _samples(reference, "gait10dof18musc")
    rel = []
    for q, _, _, _ in samples:
        R = np.array(sk.frame_rotation("femur_r")(q))
        offset = np.array(sk.frame_position("tibia_r")(q)) - np.array(sk.frame_position("femur_r")(q))
        rel.append(R.T @ offset.ravel())
    spread = np.ptp(np.array(rel), axis=0)
    assert spread[0] > 1e-3 and spread[1] > 1e-3


@needs_opensim
@pytest.mark.parametrize("name", MODELS)
def test_markers_and_contact_geometry_match_opensim(reference, name):
    sk, samples = _samples(reference, name)
    spec = sk.spec
    s0 = samples[0][3]
    assert {p.name for p in spec.points} == set(s0["markers"])
    assert {c.name for c in spec.contact_spheres} == set(s0["spheres"])
    assert {h.name for h in spec.half_spaces} == set(s0["half_spaces"])
    for q, _, _, s in samples:
        for point, p in {**s["markers"], **s["spheres"]}.items():
            np.testing.assert_allclose(np.array(sk.frame_position(point)(q)).ravel(), p, rtol=0,
                                       atol=TOL_KINEMATICS, err_msg=f"{name} {point}")
        for plane, (p, R) in s["half_spaces"].items():
            np.testing.assert_allclose(np.array(sk.frame_position(plane)(q)).ravel(), p, rtol=0, atol=TOL_KINEMATICS)
            np.testing.assert_allclose(np.array(sk.frame_rotation(plane)(q)), R, rtol=0, atol=TOL_KINEMATICS)


@needs_opensim
@pytest.mark.parametrize("name", MODELS)
def test_center_of_mass_matches_opensim(reference, name):
    sk, samples = _samples(reference, name)
    for q, v, _, s in samples:
        np.testing.assert_allclose(np.array(sk.center_of_mass(q, v)[0]).ravel(), s["com"], rtol=0,
                                   atol=TOL_KINEMATICS)


@needs_opensim
@pytest.mark.parametrize("name", MODELS)
def test_kinetic_energy_and_mass_matrix_match_opensim(reference, name):
    sk, samples = _samples(reference, name)
    order = _to_sinew_order(sk, reference[name]["names"])
    for q, v, _, s in samples:
        M_os = np.array(s["M"])[np.ix_(order, order)]
        M = np.array(sk.mass_matrix(q))
        scale = np.abs(M_os).max()
        np.testing.assert_allclose(M, M_os, rtol=0, atol=TOL_DYNAMICS * scale)
        assert float(sk.energy(q, v)[0]) == pytest.approx(s["ke"], rel=TOL_DYNAMICS, abs=1e-12)
        assert 0.5 * v @ M @ v == pytest.approx(s["ke"], rel=TOL_DYNAMICS, abs=1e-12)


@needs_opensim
@pytest.mark.parametrize("name", MODELS)
def test_inverse_dynamics_matches_opensim(reference, name):
    """Every force disabled: gravity plus the inertial terms, at random q, v, a and at rest."""
    sk, samples = _samples(reference, name)
    order = _to_sinew_order(sk, reference[name]["names"])
    zero = np.zeros(sk.n_q)
    for q, v, a, s in samples:
        for (vv, aa), key in (((v, a), "tau"), ((zero, zero), "tau_gravity")):
            tau_os = np.array(s[key])[order]
            tau = np.array(sk.inverse_dynamics(q, vv, aa, 0)).ravel()
            np.testing.assert_allclose(tau, tau_os, rtol=0, atol=TOL_DYNAMICS * max(1.0, np.abs(tau_os).max()),
                                       err_msg=f"{name} {key}")


# ------------------------------------------------------------------------------ reading
def test_shipped_models_load_through_load_model():
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnsupportedOsimWarning)  # everything in it is read now
        spec = load_model(ROOT / "models" / "opensim" / "gait10dof18musc.osim")
    assert spec.name == "gait10dof18musc"
    assert [b.name for b in spec.bodies][:3] == ["pelvis", "femur_r", "tibia_r"]
    assert len(spec.coordinates) == 10


@pytest.mark.parametrize("name", [*SHIPPED, "gait2354_simbody"])
def test_shipped_models_are_read_completely(name):
    """Muscles, wraps, actuators, contacts and couplers are all read: no warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnsupportedOsimWarning)
        spec = load_osim(ROOT / "models" / "opensim" / f"{name}.osim")
    if name == "squatToStand_3dof9musc":
        assert [(c.dependent, c.independent) for c in spec.couplers] == [("knee_angle_r_beta", "knee_angle_r")]


def test_one_warning_lists_the_ignored_elements(tmp_path):
    text = _MINIMAL.format(joint=_CUSTOM).replace("  </Model>", """    <ForceSet><objects>
      <PrescribedForce name="push" /><PrescribedForce name="pull" /><ExpressionBasedBushingForce name="b" />
    </objects></ForceSet>
    <ConstraintSet><objects><WeldConstraint name="weld" /></objects></ConstraintSet>
  </Model>""")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_osim(_write(tmp_path, text))
    ours = [w for w in caught if issubclass(w.category, UnsupportedOsimWarning)]
    assert len(ours) == 1
    message = str(ours[0].message)
    for text in ("2 PrescribedForce (push, pull)", "1 ExpressionBasedBushingForce (b)", "1 WeldConstraint (weld)"):
        assert text in message


@pytest.mark.parametrize("name", SHIPPED)
def test_bodies_and_joints_are_in_tree_order(name):
    spec = _load(ROOT / "models" / "opensim" / f"{name}.osim")
    seen = {"ground"}
    for body, joint in zip(spec.bodies, spec.joints):
        assert joint.child == body.name and joint.parent in seen
        seen.add(body.name)


def test_custom_joint_chain_is_translations_then_rotations():
    spec = _load(ROOT / "models" / "opensim" / "gait10dof18musc.osim")
    knee = next(j for j in spec.joints if j.name == "knee_r")
    assert [(t.kind, t.axis, t.coordinate) for t in knee.transforms] == [
        ("P", (1.0, 0.0, 0.0), "knee_angle_r"), ("P", (0.0, 1.0, 0.0), "knee_angle_r"),
        ("R", (0.0, 0.0, 1.0), "knee_angle_r")]
    assert [type(t.function).__name__ for t in knee.transforms] == ["SimmSpline", "SimmSpline", "Linear"]
    assert [(c.name, c.motion) for c in spec.joints[0].coordinates] == [
        ("pelvis_tilt", "rotational"), ("pelvis_tx", "translational"), ("pelvis_ty", "translational")]
    squat = _load(ROOT / "models" / "opensim" / "squatToStand_3dof9musc.osim")
    coordinates = {c.name: c for c in squat.coordinates}
    assert coordinates["knee_angle_r_beta"].motion == "rotational"  # OpenSim: Coupled
    assert coordinates["hip_flexion_r"].clamped and not coordinates["knee_angle_r"].clamped


# ------------------------------------------------------------------------------ errors
_MINIMAL = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="mini">
    <Ground name="ground" />
    <BodySet name="bodyset"><objects>
      <Body name="link"><mass>1</mass><mass_center>0 -0.5 0</mass_center>
        <inertia>0.1 0.01 0.1 0 0 0</inertia></Body>
    </objects></BodySet>
    <JointSet name="jointset"><objects>
      {joint}
    </objects></JointSet>
  </Model>
</OpenSimDocument>
"""
_CUSTOM = """<CustomJoint name="hinge">
        <socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/link</socket_child_frame>
        <coordinates><Coordinate name="angle" /><Coordinate name="spare" /></coordinates>
        <SpatialTransform>
          <TransformAxis name="rotation3"><coordinates>angle</coordinates><axis>0 0 1</axis></TransformAxis>
          <TransformAxis name="translation2"><coordinates></coordinates><axis>0 1 0</axis>
            <Constant name="function"><value>0.25</value></Constant></TransformAxis>
        </SpatialTransform>
      </CustomJoint>"""


def _write(tmp_path, text: str, name: str = "m.osim") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_minimal_custom_joint_defaults(tmp_path):
    spec = load_osim(_write(tmp_path, _MINIMAL.format(joint=_CUSTOM)))
    joint = spec.joints[0]
    # 'spare' drives no axis but is still a coordinate; defaults are OpenSim's
    assert [c.name for c in joint.coordinates] == ["angle", "spare"]
    assert joint.coordinates[0].range == (-10.0, 10.0) and joint.coordinates[0].default == 0.0
    assert [(t.kind, t.axis, t.coordinate) for t in joint.transforms] == [
        ("P", (0.0, 1.0, 0.0), None), ("R", (0.0, 0.0, 1.0), "angle")]
    assert joint.transforms[0].function(0.0) == 0.25
    assert joint.transforms[1].function.to_spec() == {"type": "linear", "slope": 1.0, "intercept": 0.0}


@pytest.mark.parametrize("text, where, message", [
    ('<?xml version="1.0"?>\n<!DOCTYPE x [<!ENTITY a "aaaa">]>\n<OpenSimDocument/>', "m.osim", "DOCTYPE"),
    ("<OpenSimDocument><Model>", "m.osim:1", "XML syntax error"),
    ("<Model name='x'/>", "m.osim: /bodyset", "no bodies"),
    ("<Other/>", "m.osim", "not an OpenSim model"),
    (_MINIMAL.format(joint='<EllipsoidJoint name="e"/>'), "m.osim: /jointset/e", "unsupported joint type"),
    (_MINIMAL.format(joint="""<PinJoint name="p"><socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/nope</socket_child_frame></PinJoint>"""),
     "m.osim: /jointset/p/socket_child_frame", "no component at path"),
    (_MINIMAL.format(joint="""<PinJoint name="p"><socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/link</socket_child_frame></PinJoint>"""),
     "m.osim: /jointset/p/coordinates", "1 coordinate"),
    (_MINIMAL.format(joint=_CUSTOM.replace("<axis>0 1 0</axis>", "<axis>0 0 2</axis>")
                     .replace('"translation2"', '"rotation2"')),
     "m.osim: /jointset/hinge/SpatialTransform", "collinear"),
    (_MINIMAL.format(joint=_CUSTOM.replace("<value>0.25</value>", "<value>x</value>")),
     "m.osim: /jointset/hinge/translation2/Constant", "expected"),
    (_MINIMAL.format(joint=_CUSTOM).replace("<mass>1</mass>", "<mass>-1</mass>"),
     "m.osim: /bodyset/link/mass", "mass >= 0"),
    (_MINIMAL.format(joint=_CUSTOM).replace("0.1 0.01 0.1 0 0 0", "0.1 0.01 0.5 0 0 0"),
     "m.osim: /bodyset/link/inertia", "triangle inequality"),
    (_MINIMAL.format(joint=_CUSTOM.replace("<coordinates>angle</coordinates>",
                                           "<coordinates>angle spare</coordinates>")),
     "m.osim: /jointset/hinge/rotation3/coordinates", "several coordinates"),
])
def test_errors_name_file_and_element(tmp_path, text, where, message):
    path = _write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_osim(path)
    assert info.value.where.startswith(str(tmp_path / where)), info.value.where
    assert message in info.value.message, info.value.message


def test_unconnected_body_is_an_error(tmp_path):
    text = _MINIMAL.format(joint=_CUSTOM).replace(
        "</objects></BodySet>", '<Body name="loose"><mass>1</mass></Body></objects></BodySet>')
    with pytest.raises(InputError, match="not the child of any joint"):
        load_osim(_write(tmp_path, text))


def test_defusedxml_is_used_when_importable(tmp_path, monkeypatch):
    """With defusedxml importable, it parses (here a stub recording the call and refusing DTDs)."""
    import types
    import xml.etree.ElementTree as ET

    class DefusedXmlException(ValueError):
        pass

    calls = []

    def fromstring(data, forbid_dtd=False, forbid_entities=True, forbid_external=True):
        calls.append((forbid_dtd, forbid_entities, forbid_external))
        if b"<!DOCTYPE" in data:
            raise DefusedXmlException("DTDForbidden")
        return ET.fromstring(data)

    package = types.ModuleType("defusedxml")
    package.DefusedXmlException = DefusedXmlException
    module = types.ModuleType("defusedxml.ElementTree")
    module.fromstring, module.ParseError = fromstring, ET.ParseError
    package.ElementTree = module
    monkeypatch.setitem(sys.modules, "defusedxml", package)
    monkeypatch.setitem(sys.modules, "defusedxml.ElementTree", module)
    spec = load_osim(_write(tmp_path, _MINIMAL.format(joint=_CUSTOM)))
    assert spec.bodies[0].name == "link" and calls == [(True, True, True)]
    with pytest.raises(InputError, match="refusing"):
        load_osim(_write(tmp_path, '<?xml version="1.0"?><!DOCTYPE x><OpenSimDocument/>', "d.osim"))
    with pytest.raises(InputError, match="XML syntax error"):
        load_osim(_write(tmp_path, "<OpenSimDocument>", "s.osim"))


def test_legacy_bare_socket_names_and_relative_paths(tmp_path):
    joint = """<PinJoint name="p"><socket_parent_frame>ground</socket_parent_frame>
        <socket_child_frame>link_offset</socket_child_frame>
        <coordinates><Coordinate name="q"><range>-1 1</range><default_value>0.5</default_value>
          <locked>true</locked></Coordinate></coordinates>
        <frames><PhysicalOffsetFrame name="link_offset"><socket_parent>../../../bodyset/link</socket_parent>
          <translation>0 0.5 0</translation><orientation>0.1 0 0</orientation></PhysicalOffsetFrame></frames>
      </PinJoint>"""
    spec = load_osim(_write(tmp_path, _MINIMAL.format(joint=joint)))
    j = spec.joints[0]
    assert (j.type, j.parent, j.child, j.axis) == ("revolute", "ground", "link", (0.0, 0.0, 1.0))
    assert j.child_frame.translation == (0.0, 0.5, 0.0) and j.child_frame.rotation == (0.1, 0.0, 0.0)
    c = j.coordinates[0]
    assert (c.range, c.default, c.locked, c.clamped, c.motion) == ((-1.0, 1.0), 0.5, True, False, "rotational")
