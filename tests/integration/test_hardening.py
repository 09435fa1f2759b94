"""Hardening of `sinew solve` (issue: hardening): interrupted, killed, failed and concurrent
solves, a corrupted compile cache, hostile YAML, oversized meshes, and shipped models and
problems from any working directory. Every solve here is the 1-coordinate pendulum swing-up
(about 2 s a process), so the file runs in about two minutes."""
from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
PENDULUM = ROOT / "problems" / "pendulum" / "swing_up.yaml"
RUN_FILES = ("summary.json", "solution.npz", "solution.sto", "run.yaml", "ipopt.log")


def sinew_cmd(*args):
    return [sys.executable, "-m", "ocp", *map(str, args)]


def sinew(*args, cwd=ROOT, env=None):
    return subprocess.run(sinew_cmd(*args), capture_output=True, text=True, cwd=cwd, env=env)


def runs(out: Path, problem: str = "pendulum_swing_up") -> list[Path]:
    folder = out / problem
    return sorted(p for p in folder.iterdir() if not p.name.startswith(".")) if folder.is_dir() else []


def partials(out: Path, problem: str = "pendulum_swing_up") -> list[Path]:
    folder = out / problem
    return sorted(folder.glob(".tmp-*")) if folder.is_dir() else []


def assert_complete_run(folder: Path) -> dict:
    """A run directory every reader accepts: all files present, summary and solution readable."""
    for name in RUN_FILES:
        assert (folder / name).is_file(), f"{folder} lacks {name}"
    info = json.loads((folder / "summary.json").read_text())
    assert info["status"] in ("success", "failed")
    with np.load(folder / "solution.npz", allow_pickle=False) as d:
        assert bool(d["success"]) == (info["status"] == "success")
        assert np.all(np.isfinite(d["w"]))
    yaml.safe_load((folder / "run.yaml").read_text())
    return info


# ---------------------------------------------------------------- signals


def test_sigint_inside_ipopt_writes_the_last_iterate_as_a_failed_run(tmp_path):
    """SIGINT during the iterations stops Ipopt at the next one (intermediate callback): exit
    130 and a complete run marked failed and interrupted. The swing-up is slowed down to a
    few hundred iterations (tight tolerance, tiny effort weight, many intervals) so the signal
    lands inside them."""
    proc = subprocess.Popen(sinew_cmd("solve", PENDULUM, "--out", tmp_path, "--set", "mesh.intervals=400",
                                      "--set", "solver.print_level=0"),
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in proc.stdout:  # the progress lines: Ipopt is iterating
        if line.split()[:1] == ["3"]:
            proc.send_signal(signal.SIGINT)
            break
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (out, err)
    (run,) = runs(tmp_path)
    info = assert_complete_run(run)
    assert info["status"] == "failed" and info["ipopt_status"] == "User_Requested_Stop"
    assert info["interrupted"] == "SIGINT" and info["most_violated"]
    assert not partials(tmp_path)


def test_sigterm_while_building_writes_nothing(tmp_path):
    """Outside Ipopt's iterations (here: building a 3000-interval NLP) a signal ends the command
    at once; the partial folder is removed and no run exists."""
    proc = subprocess.Popen(sinew_cmd("solve", PENDULUM, "--out", tmp_path, "--set", "mesh.intervals=3000"),
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not partials(tmp_path) and time.time() < deadline:  # the run folder exists: past the reading
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, (out, err)
    assert "interrupted (SIGTERM); nothing was written" in err
    assert "Traceback" not in err
    assert not runs(tmp_path) and not partials(tmp_path)


def test_random_kills_leave_complete_runs_or_none(tmp_path):
    """24 solves killed by SIGINT, SIGTERM or SIGKILL (seeded choices), half at a random time
    after the start (mostly while importing, building or writing: the pendulum's Ipopt takes
    0.1 s of its 3 s) and half at a random Ipopt iteration (0-20, read from the progress
    lines): every folder a reader sees is a complete run, a signal handled inside Ipopt leaves
    one marked interrupted, partial folders remain only after a SIGKILL, and the next run
    removes every one of them (their processes are dead)."""
    rng = random.Random(22)
    kills = []
    for k in range(24):
        sig = rng.choice((signal.SIGINT, signal.SIGTERM, signal.SIGKILL))
        before = set(runs(tmp_path))
        proc = subprocess.Popen(sinew_cmd("solve", PENDULUM, "--out", tmp_path, "--set", "mesh.intervals=100"),
                                cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if k % 2:
            at = f"{rng.uniform(0.0, 3.0):.2f} s"
            time.sleep(float(at[:-2]))
        else:
            it = rng.randint(0, 20)
            at = f"iteration {it}"
            for line in proc.stdout:
                if line.split()[:1] == [str(it)]:
                    break
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        new = sorted(set(runs(tmp_path)) - before)
        kills.append((sig.name, at, proc.returncode, len(new)))
        # 0: finished first; 128+n: sinew handled it; -n: the signal came before sinew's handlers
        assert proc.returncode in (0, 128 + sig, -sig), (sig.name, at, proc.returncode, err)
        if sig != signal.SIGKILL:
            assert "Traceback" not in err, (sig.name, at, err)
        for run in new:
            info = assert_complete_run(run)
            assert info.get("interrupted") == (sig.name if proc.returncode == 128 + sig else None), info
        n_killed = sum(name == "SIGKILL" for name, *_ in kills)
        assert len(partials(tmp_path)) <= n_killed, kills
    assert {name for name, *_ in kills} == {"SIGINT", "SIGTERM", "SIGKILL"}
    assert any(n for name, at, rc, n in kills if rc == 130) and any(n for name, at, rc, n in kills if rc == 143)
    done = sinew("solve", PENDULUM, "--out", tmp_path, "--quiet")
    assert done.returncode == 0, done.stderr
    assert not partials(tmp_path), kills
    for run in runs(tmp_path):
        assert_complete_run(run)
    print(kills)


def test_partial_folder_of_a_live_process_is_kept(tmp_path):
    """Only dead owners' partial folders are removed: another running solve's stays."""
    from ocp.io.results import OWNER_FILE, new_run_dir, remove_stale_partials

    mine, _ = new_run_dir(tmp_path, "p")
    dead = tmp_path / "p" / ".tmp-dead"
    dead.mkdir()
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    import socket
    (dead / OWNER_FILE).write_text(f"{child.pid} {socket.gethostname()}")
    assert remove_stale_partials(tmp_path / "p") == [dead]
    assert mine.is_dir() and not dead.exists()


def test_signal_handling_outside_the_main_thread_leaves_the_handlers_alone():
    """Only the main thread may install signal handlers: the CLI's main() run from a thread
    (a notebook's executor) must not fail on it."""
    import threading

    from ocp import interrupt

    before = signal.getsignal(signal.SIGINT)
    errors = []

    def command():
        try:
            with interrupt.handling():
                pass
        except Exception as exc:  # noqa: BLE001 - any failure is the test's finding
            errors.append(exc)

    worker = threading.Thread(target=command)
    worker.start()
    worker.join()
    assert not errors and signal.getsignal(signal.SIGINT) is before


def test_a_signal_swallowed_by_a_weakref_callback_is_raised_again():
    """A signal landing while Python runs a weakref callback (or a finalizer) raises there, and
    Python only reports it ("Exception ignored in ...", with a traceback, seen once in the kill
    test) and goes on. sinew's unraisable hook keeps that quiet and check(), called before each
    solve and before a run is renamed into place, raises it again."""
    import os
    import weakref

    from ocp import interrupt

    class Thing:
        pass

    with interrupt.handling():
        thing = Thing()
        ref = weakref.ref(thing, lambda r: os.kill(os.getpid(), signal.SIGINT))
        del thing  # the callback runs and the handler raises inside it
        assert ref() is None and interrupt.received() == signal.SIGINT
        with pytest.raises(interrupt.Interrupted):
            interrupt.check()
        interrupt.check()  # once
    # the command's signal does not outlive it: a later in-process solve would stop at once
    assert interrupt.received() is None and not interrupt.stop_requested()


def test_sigint_inside_a_study_point_leaves_it_unsolved_and_resume_solves_it(tmp_path, monkeypatch, capsys):
    """An in-process sweep (--workers 0) hit by a real SIGINT inside the second point's Ipopt
    iterations: Ipopt stops at its next iteration, the sweep stops with exit 130, the first
    point stays written, the second is not written at all (so it is not taken for a failed
    point), and --resume solves it. The signal is sent from Ipopt's own iteration callback once
    the first point's folder exists, so it lands inside the second point's solve every time."""
    from ocp import solver
    from ocp.cli import main

    study = ROOT / "problems/studies/pendulum_mass.yaml"
    args = ["sweep", str(study), "--out", str(tmp_path), "--workers", "0", "--quiet",
            "--set", "parameters={goals.effort.weight: [0.05, 0.1, 0.2]}"]
    sent = []
    original = solver.StopCheck.eval

    def eval_(self, arg):
        if not sent and list(tmp_path.glob("pendulum_mass/*/points/0000/summary.json")):
            sent.append(os.getpid())
            os.kill(os.getpid(), signal.SIGINT)
        return original(self, arg)

    monkeypatch.setattr(solver.StopCheck, "eval", eval_)
    assert main(args) == 130
    assert sent
    (run_dir,) = (tmp_path / "pendulum_mass").iterdir()
    assert sorted(p.name for p in (run_dir / "points").iterdir()) == ["0000"]  # no partial, no failed point
    assert json.loads((run_dir / "points/0000/summary.json").read_text())["status"] == "success"
    assert "sweep --resume" in capsys.readouterr().err
    monkeypatch.setattr(solver.StopCheck, "eval", original)
    assert main(["sweep", str(study), "--resume", str(run_dir), "--workers", "0", "--quiet",
                 "--set", "parameters={goals.effort.weight: [0.05, 0.1, 0.2]}"]) == 0
    assert sorted(p.name for p in (run_dir / "points").iterdir()) == ["0000", "0001", "0002"]
    assert all(json.loads((run_dir / f"points/{k:04d}/summary.json").read_text())["status"] == "success"
               for k in range(3))


# ---------------------------------------------------------------- solver failures


@pytest.mark.parametrize("settings, status", [
    (["solver.max_iterations=3"], "Maximum_Iterations_Exceeded"),
    (["dynamics.actuators.theta.bounds=[-0.001, 0.001]", "time.final=0.5"], "Infeasible_Problem_Detected"),
    (["solver.max_wall_time=0.005", "mesh.intervals=200"], "Maximum_WallTime_Exceeded"),
    (["solver.objective_scale=1e308"], "Invalid_Number_Detected"),  # the scaled objective overflows
])
def test_solver_failures_are_failed_runs_never_results(tmp_path, settings, status):
    """Each Ipopt failure: exit 1, a complete run with status failed, Ipopt's status and the most
    violated constraints by label; its sealed solution is refused as a guess unless
    --allow-failed-guess."""
    sets = [a for s in settings for a in ("--set", s)]
    out = sinew("solve", PENDULUM, "--out", tmp_path, "--quiet", *sets)
    assert out.returncode == 1, out.stdout + out.stderr
    assert "FAILED" in out.stdout and "Traceback" not in out.stderr
    (run,) = runs(tmp_path)
    info = assert_complete_run(run)
    assert info["status"] == "failed" and info["ipopt_status"] == status
    assert info["most_violated"] and all("swing_up.yaml" in v["label"] for v in info["most_violated"])
    refused = sinew("solve", PENDULUM, "--out", tmp_path, "--quiet", "--guess", run)
    assert refused.returncode == 2 and "--allow-failed-guess" in refused.stderr
    assert f"that run failed ({status})" in refused.stderr
    if status == "Maximum_Iterations_Exceeded":
        accepted = sinew("solve", PENDULUM, "--out", tmp_path, "--quiet", "--guess", run, "--allow-failed-guess")
        assert accepted.returncode == 0, accepted.stdout + accepted.stderr
    assert len(runs(tmp_path)) == (2 if status == "Maximum_Iterations_Exceeded" else 1)


# ---------------------------------------------------------------- concurrency and the cache


def test_concurrent_solves_and_compiles_share_a_results_folder_and_cache(tmp_path):
    """Two compiled solves of the same problem at once, into one results folder and one empty
    compile cache: both succeed, as two complete runs, and the cache holds intact libraries."""
    from ocp.compiler import intact

    env = {**os.environ, "SINEW_CACHE_DIR": str(tmp_path / "cache")}
    cmd = sinew_cmd("solve", PENDULUM, "--out", tmp_path / "results", "--quiet", "--set", "solver.compile=true")
    procs = [subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    both = runs(tmp_path / "results")
    assert len(both) == 2
    assert [assert_complete_run(r)["objective"] for r in both][0] == pytest.approx(
        json.loads((both[1] / "summary.json").read_text())["objective"], rel=1e-9)
    libs = sorted((tmp_path / "cache").glob("*.so"))
    assert libs and all(intact(lib) for lib in libs)
    assert not list((tmp_path / "cache").glob("tmp*"))


@pytest.mark.parametrize("derivatives", ["whole", "per_point"])
def test_corrupted_cache_entry_is_rebuilt_not_loaded(tmp_path, derivatives):
    """A truncated library in the compile cache (loading one kills the process with SIGBUS) is
    detected by its digest and compiled again; the solve is unchanged."""
    env = {**os.environ, "SINEW_CACHE_DIR": str(tmp_path / "cache")}
    args = ("solve", PENDULUM, "--out", tmp_path, "--quiet", "--set", "solver.compile=true",
            "--set", f"solver.derivatives={derivatives}")
    first = sinew(*args, env=env)
    assert first.returncode == 0, first.stderr
    for lib in (tmp_path / "cache").glob("*.so"):
        lib.write_bytes(lib.read_bytes()[:1000])
    again = sinew(*args, env=env)
    assert again.returncode == 0, again.stderr
    objectives = [json.loads((r / "summary.json").read_text())["objective"] for r in runs(tmp_path)]
    assert objectives[0] == pytest.approx(objectives[1], rel=1e-12)


# ---------------------------------------------------------------- hostile input


def test_deep_nesting_alias_bombs_and_recursive_aliases_are_input_errors(tmp_path):
    deep = tmp_path / "deep.yaml"
    deep.write_text("name: x\ngoals: " + "[" * 5000 + "]" * 5000 + "\n")
    bomb = tmp_path / "bomb.yaml"
    lines = ['a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for prev, cur in zip("abcdefgh", "bcdefghi"):
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]")
    bomb.write_text("\n".join(lines) + "\n")
    loop = tmp_path / "loop.yaml"
    loop.write_text("a: &a [1, *a]\n")
    for path, message in ((deep, "nested more than 100 levels deep"),
                          (bomb, "expands to more than 1000000 values"),
                          (loop, "an alias refers to a value that contains it")):
        out = sinew("check", path)
        assert out.returncode == 2, out.stderr
        assert message in out.stderr and str(path) in out.stderr and "Traceback" not in out.stderr


def test_a_mesh_too_large_for_memory_is_refused_before_building():
    out = sinew("check", PENDULUM, "--set", "mesh.intervals=2000000000")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "swing_up.yaml: mesh.intervals: 2000000000 mesh intervals make an NLP of" in out.stderr
    assert "GiB of memory" in out.stderr and "available" in out.stderr


@pytest.mark.parametrize("setting, message", [("solver.threads=100000", "expected at most 256"),
                                              ("solver.print_level=99", "expected at most 12")])
def test_integer_solver_settings_have_upper_limits(setting, message):
    out = sinew("check", PENDULUM, "--set", setting)
    assert out.returncode == 2 and f"solver.{setting.split('.')[1].split('=')[0]}: {message}" in out.stderr


def test_command_line_values_are_read_like_yaml_files():
    """--set solver.tolerance=1e-5 is a number, as in a YAML file (YAML 1.1 alone reads a string)."""
    out = sinew("check", PENDULUM, "--set", "solver.tolerance=1e-5")
    assert out.returncode == 0, out.stderr


# ---------------------------------------------------------------- packaging


def test_shipped_models_and_problems_from_any_folder(tmp_path):
    """A user's problem naming a shipped model by short name, and a shipped example problem by
    its relative name, both work from a folder that is not the repository."""
    own = yaml.safe_load(PENDULUM.read_text())
    own["mesh"]["intervals"] = 20
    (tmp_path / "mine.yaml").write_text(yaml.safe_dump(own))
    out = sinew("solve", "mine.yaml", "--quiet", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert_complete_run(runs(tmp_path / "results")[0])
    shipped = sinew("check", "problems/jump/squat_jump_2d.yaml", cwd=tmp_path)
    assert shipped.returncode == 0, shipped.stderr
    assert "using the shipped problem" in shipped.stderr
    typo = sinew("check", "jump/squat_jmp", cwd=tmp_path)
    assert typo.returncode == 2 and "did you mean 'jump/squat_jump_2d.yaml'" in typo.stderr


# ---------------------------------------------------------------- output conventions


def test_json_summary_on_stdout_console_lines_in_the_run_and_exit_codes_in_help(tmp_path):
    """--json: stdout is exactly the run's summary (plus run_dir and exit_code), every other
    line goes to stderr; each run keeps its console lines in sinew.log; --help lists the exit
    codes; --verbose adds Ipopt's own log (and excludes --json)."""
    out = sinew("solve", PENDULUM, "--out", tmp_path, "--json")
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout)
    run = Path(info["run_dir"])
    assert info["exit_code"] == 0 and info["status"] == "success"
    assert {k: v for k, v in info.items() if k not in ("run_dir", "exit_code")} == json.loads(
        (run / "summary.json").read_text())
    assert "solved: Solve_Succeeded" in out.stderr
    log = (run / "sinew.log").read_text()
    assert "solving pendulum_swing_up" in log and "solved: Solve_Succeeded" in log and f"results: {run}" in log
    failed = sinew("solve", PENDULUM, "--out", tmp_path, "--json", "--set", "solver.max_iterations=2")
    assert failed.returncode == 1 and json.loads(failed.stdout)["exit_code"] == 1
    help_text = sinew("--help").stdout
    assert "exit codes:" in help_text and "143 SIGTERM" in help_text
    verbose = sinew("solve", PENDULUM, "--out", tmp_path, "--quiet", "--verbose")
    assert verbose.returncode == 0 and "Number of Iterations....: 25" in verbose.stdout  # Ipopt's own log
    both = sinew("solve", PENDULUM, "--out", tmp_path, "--json", "--verbose")
    assert both.returncode == 2 and "not allowed with argument" in both.stderr
