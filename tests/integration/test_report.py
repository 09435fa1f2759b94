"""``sinew report RUN_DIR`` (ocp/io/report.py): the page's content, that nothing else in the run
changes, bad input, and the page rendered in a real headless Chromium (Debian's package, driven
by Playwright): it loads with no console error, every image decodes, and a screenshot is not
blank."""
from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import numpy as np
import pytest

from ocp.cli import main
from ocp.io.report import REPORT_FILE, convergence_svg, ipopt_iterations

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# as the machine notes say: without these, Chromium's background connections hit a closed network
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


def _listing(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def pendulum_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report")
    assert main(["solve", str(ROOT / "problems/pendulum/swing_up.yaml"), "--out", str(out), "--quiet",
                 "--set", "mesh.intervals=20"]) == 0
    (run,) = (out / "pendulum_swing_up").iterdir()
    return run


@pytest.fixture(scope="module")
def study_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report_study")
    assert main(["sweep", str(ROOT / "problems/studies/pendulum_mass.yaml"), "--out", str(out), "--workers", "0",
                 "--quiet", "--set", "parameters={model.bodies.rod.mass: {scale: [0.9, 1.1, 2]}}"]) == 0
    (run,) = (out / "pendulum_mass").iterdir()
    return run


def test_report_adds_one_page_with_the_run_embedded_and_changes_nothing_else(pendulum_run, capsys):
    before = _listing(pendulum_run)
    assert main(["report", str(pendulum_run)]) == 0
    after = _listing(pendulum_run)
    assert set(after) - set(before) == {REPORT_FILE}
    assert {k: v for k, v in after.items() if k != REPORT_FILE} == before  # nothing else touched
    page = (pendulum_run / REPORT_FILE).read_text()
    figures = [p for p in (pendulum_run / "figures").iterdir()]
    assert figures and page.count("<img src=\"data:image/") == len(figures)  # every figure, the animation included
    assert "data:image/gif;base64," in page
    assert "Solve_Succeeded" in page and 'class="ok"' in page
    assert "<svg" in page and "polyline" in page  # Ipopt's convergence
    assert "problem_file" in page and "swing_up" in page  # the problem as run
    assert "http://" not in page.replace('xmlns="http://www.w3.org/2000/svg"', "")  # self-contained
    assert main(["report", str(pendulum_run)]) == 0  # again: the page is replaced, still one file
    assert set(_listing(pendulum_run)) == set(after)


def test_report_of_a_study_has_its_points_table(study_run):
    assert main(["report", str(study_run)]) == 0
    page = (study_run / REPORT_FILE).read_text()
    assert "Study points (2)" in page
    assert "d(objective)/d(scale(model.bodies.rod.mass))" in page
    logs = sorted(study_run.glob("points/*/ipopt.log"))
    assert len(logs) == 2 and all(log.read_text().count("EXIT:") == 1 for log in logs)  # each point's own solve
    assert all(f"{log.relative_to(study_run).as_posix()}: primal" in page for log in logs)  # both in the plot


def test_report_of_a_failed_run_says_so(tmp_path):
    code = main(["solve", str(ROOT / "problems/pendulum/swing_up.yaml"), "--out", str(tmp_path), "--quiet",
                 "--set", "mesh.intervals=20", "--set", "solver.max_iterations=2"])
    assert code == 1
    (run,) = (tmp_path / "pendulum_swing_up").iterdir()
    assert main(["report", str(run)]) == 0
    page = (run / REPORT_FILE).read_text()
    assert 'class="failed"' in page and "Maximum_Iterations_Exceeded" in page


def test_report_refuses_what_is_not_a_run_directory(tmp_path, capsys):
    assert main(["report", str(tmp_path / "missing")]) == 2
    (tmp_path / "notes.txt").write_text("x")
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "not a sinew run directory" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]  # nothing written
    (tmp_path / "summary.json").write_text("{not json")
    assert main(["report", str(tmp_path)]) == 2
    assert "summary.json" in capsys.readouterr().err and not (tmp_path / REPORT_FILE).exists()


def test_ipopt_iterations_reads_restoration_lines_and_several_solves(tmp_path):
    log = tmp_path / "ipopt.log"
    log.write_text("iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls\n"
                   "   0  1.0000000e+00 2.00e+00 3.00e-01  -1.0 0.00e+00    -  0.00e+00 0.00e+00   0\n"
                   "   1r 1.0000000e+00 2.00e-01 3.00e+02  -1.0 5.00e+00    -  1.00e+00 1.00e+00f  1\n"
                   "EXIT: Optimal Solution Found.\n"
                   "   0  5.0000000e-01 1.00e-03 1.00e-03  -1.0 0.00e+00    -  0.00e+00 0.00e+00   0\n")
    assert ipopt_iterations(log) == [(0, 2.0, 0.3), (1, 0.2, 300.0), (0, 1e-3, 1e-3)]
    svg = convergence_svg({"ipopt.log": ipopt_iterations(log)})
    assert svg.startswith("<svg") and svg.count("<polyline") == 2
    assert "No Ipopt iterations" in convergence_svg({})
    many = convergence_svg({f"points/{k:04d}/ipopt.log": ipopt_iterations(log) for k in range(30)})
    assert many.count("<polyline") == 60 and many.count("infeasibility</text>") == 12 and "and 18 more logs" in many


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (apt-get install chromium; .ci/run installs it)")
def test_report_renders_in_headless_chromium(pendulum_run, study_run, tmp_path):
    """Each page in a real browser: no console error or page error, no failed request, every
    image decoded (naturalWidth > 0), and a full-page screenshot that is not blank."""
    from matplotlib.image import imread
    from playwright.sync_api import sync_playwright

    for run in (pendulum_run, study_run):
        assert main(["report", str(run)]) == 0
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            for k, run in enumerate((pendulum_run, study_run)):
                page = browser.new_page(viewport={"width": 1200, "height": 900})
                errors, failed = [], []
                page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
                page.on("pageerror", lambda e: errors.append(str(e)))
                page.on("requestfailed", lambda r: failed.append(r.url[:80]))
                page.goto((run / REPORT_FILE).as_uri(), wait_until="load")
                images = page.eval_on_selector_all("img", "els => els.map(e => [e.complete, e.naturalWidth])")
                assert images and all(done and width > 0 for done, width in images), images
                assert page.locator("svg polyline").count() >= 2
                assert page.locator("table").count() >= 2
                shot = tmp_path / f"report_{k}.png"
                page.screenshot(path=str(shot), full_page=True)
                assert not errors and not failed, (errors, failed)
                pixels = imread(shot)
                assert pixels.shape[0] > 900 and np.std(pixels[..., :3]) > 0.05  # a long page, not blank
                page.close()
        finally:
            browser.close()
