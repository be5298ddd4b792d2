"""The Python module `tra` against the program: each function's numbers equal the files `tra COMMAND`
writes for the same study (exactly, apart from timings and the folders' own paths), a bad option
raises ValueError with the command's message, and an interrupted Monte Carlo or optimisation call
raises KeyboardInterrupt and leaves no thread running.

Run by ctest: TRA=BUILD/src/tra TRA_SOURCE=REPOSITORY PYTHONPATH=BUILD/python python3 -m pytest THIS_FILE
"""
import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import pytest

import tra

TRA = os.environ["TRA"]
SOURCE = os.environ["TRA_SOURCE"]
CASE1 = os.path.join(SOURCE, "studies", "case1.ini")
ROBUSTNESS = os.path.join(SOURCE, "studies", "robustness.ini")
sys.path.insert(0, os.path.join(SOURCE, "tests", "golden"))
from compare import scrub  # noqa: E402  the timings of a JSON file, as the golden harness drops them


def cli(*words, check=True):
    """Runs `tra WORDS...`: (exit code, stdout, stderr)."""
    run = subprocess.run([TRA, *words], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
    if check and run.returncode != 0:
        raise AssertionError(f"tra {' '.join(words)} exited {run.returncode}:\n{run.stderr}")
    return run.returncode, run.stdout, run.stderr


def without_paths(value, folder):
    """A result with its timings and its output folder's path as DIR."""
    text = json.dumps(scrub(value))
    return json.loads(text.replace(str(folder), "DIR") if str(folder) else text)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def numbers(fields):
    return np.array([float(x) if x != "" else np.nan for x in fields])


def test_simulate_equals_the_program_bit_for_bit(tmp_path):
    cli("simulate", CASE1, "--sim.t_end=1", "--controller.type=pid", "--out", str(tmp_path))
    r = tra.simulate(CASE1, {"sim.t_end": 1}, controller__type="pid")
    header, rows = read_csv(tmp_path / "trajectory.csv")
    assert list(r["trajectory"]) == header
    for c, name in enumerate(header):
        column = [row[c] for row in rows]
        expected = np.array([int(x) for x in column]) if name == "mass_mode" else numbers(column)
        assert np.array_equal(r["trajectory"][name], expected), name
    summary = json.load(open(tmp_path / "summary.json"))
    assert r["summary"] == summary
    assert r["metrics"] == summary["metrics"] and r["events"] == summary["events"]
    assert r["status"] == "ok" and r["status"] == summary["status"]
    assert len(rows) == 1001  # 1 s at the study's 1 ms


def test_options_dict_and_keywords_are_the_same_settings():
    a = tra.simulate(options={"sim.t_end": 0.5, "controller.type": "pid", "mass.J_m": 1.5})
    b = tra.simulate(sim__t_end=0.5, controller__type="pid", mass__J_m=1.5)
    c = tra.simulate(sim__t_end=0.5, controller__type="pid")
    assert a["summary"] == b["summary"]
    assert a["metrics"]["rmse_rad"] != c["metrics"]["rmse_rad"]  # the option took effect


@pytest.mark.parametrize("command,words,call", [
    ("simulate", ["--controller.type=fuzzy"], lambda: tra.simulate(controller__type="fuzzy")),
    ("simulate", ["--sim.no_such_key=1"], lambda: tra.simulate(sim__no_such_key=1)),
    ("simulate", ["--sim.t_end=-1"], lambda: tra.simulate(sim__t_end=-1)),
    ("linearize", ["--controller.switching=sign"], lambda: tra.linearize(controller__switching="sign")),
    ("montecarlo", [ROBUSTNESS, "--mc.runs=0"], lambda: tra.montecarlo(ROBUSTNESS, runs=0)),
    ("optimize", ["--optimize.max_evals=many"], lambda: tra.optimize(optimize__max_evals="many")),
    ("fit", ["--fit.params=mass.nothing"], lambda: tra.fit(fit__params="mass.nothing")),
    ("worstcase", [ROBUSTNESS, "--worstcase.global_evals=1.5"],
     lambda: tra.worstcase(ROBUSTNESS, worstcase__global_evals=1.5)),
])
def test_bad_input_raises_value_error_with_the_commands_message(tmp_path, command, words, call):
    code, _, err = cli(command, *words, "--out", str(tmp_path / "out"), check=False)
    assert code == 2, err
    tag = f"tra {command}: error: "
    message = err[err.rindex(tag) + len(tag):].rstrip("\n")
    with pytest.raises(ValueError) as raised:
        call()
    assert str(raised.value) == message


def test_linearize_gives_the_programs_matrices_and_margins(tmp_path):
    cli("linearize", CASE1, "--sim.t_end=1", "--no-figures", "--out", str(tmp_path))
    expected = json.load(open(tmp_path / "linear.json"))
    r = tra.linearize(CASE1, sim__t_end=1)
    for m in "ABCD":
        assert isinstance(r[m], np.ndarray) and r[m].dtype == np.float64
        assert np.array_equal(r[m], np.array(expected["loop"][m])), m
    assert r["Ts"] == expected["loop"]["Ts"] == 0.001
    assert r["margins"] == expected["margins"]
    assert r["linear"] == expected
    n = r["A"].shape[0]
    assert r["B"].shape == (n, 1) and r["C"].shape == (1, n) and r["D"].shape == (1, 1)


def test_montecarlo_gives_the_programs_runs_and_summary(tmp_path):
    cli("montecarlo", ROBUSTNESS, "--mc.runs=8", "--mc.threads=2", "--sim.t_end=1", "--no-report", "--no-progress",
        "--out", str(tmp_path / "cli"))
    r = tra.montecarlo(ROBUSTNESS, runs=8, threads=2, sim__t_end=1, out=tmp_path / "py")
    header, rows = read_csv(tmp_path / "cli" / "runs.csv")
    assert list(r["runs"]) == header
    for c, name in enumerate(header):
        column = [row[c] for row in rows]
        got = r["runs"][name]
        if isinstance(got, list):
            assert got == column, name
        elif got.dtype.kind in "iu":
            assert got.tolist() == [int(x) for x in column], name
        else:
            assert np.array_equal(got, numbers(column), equal_nan=True), name
    assert len(rows) == 16  # 8 runs x the study's two controllers
    expected = json.load(open(tmp_path / "cli" / "summary.json"))
    assert without_paths(r["summary"], tmp_path / "py") == without_paths(expected, tmp_path / "cli")
    # Without out= the study runs in a temporary folder that is removed.
    assert without_paths(tra.montecarlo(ROBUSTNESS, runs=8, threads=2, sim__t_end=1)["summary"], "") == \
        without_paths(r["summary"], "")


def tasks():
    return len(os.listdir("/proc/self/task"))


def interrupt(call):
    """Runs call(), sends this process SIGINT 0.5 s in, and checks that the call
    raises KeyboardInterrupt within 30 s (each call given here takes far longer
    uninterrupted) and leaves no thread behind."""
    before_threads, before_tasks = threading.active_count(), tasks()
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        call()
    elapsed = time.monotonic() - start
    timer.join()
    assert elapsed < 30, elapsed  # the call stopped
    assert threading.active_count() == before_threads
    assert tasks() == before_tasks
    # The module works on afterwards, and the handler of SIGINT is Python's again.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def pid_data(tmp_path):
    """Synthetic data of a fit: phi etc. of a PID run with mass.J_m = 1.6 (1 s)."""
    cli("simulate", "--controller.type=pid", "--mass.J_m=1.6", "--sim.t_end=1", "--out", str(tmp_path / "truth"))
    header, rows = read_csv(tmp_path / "truth" / "trajectory.csv")
    data = tmp_path / "data.csv"
    with open(data, "w", newline="") as f:
        csv.writer(f).writerows([header[:5]] + [row[:5] for row in rows])
    return data


def test_an_interrupted_montecarlo_raises_keyboard_interrupt_and_leaves_no_thread():
    # 100000 runs of 10 s take hours.
    interrupt(lambda: tra.montecarlo(ROBUSTNESS, runs=100000, threads=2))
    assert tra.simulate(sim__t_end=0.1)["status"] == "ok"


def test_an_interrupted_optimize_raises_keyboard_interrupt():
    # 200 starts of up to 100000 evaluations each take hours (one start alone may
    # converge within the 0.5 s of the timer).
    interrupt(lambda: tra.optimize(optimize__controller="pid", optimize__max_evals=100000, optimize__starts=200,
                                   sim__t_end=2))


def test_an_interrupted_worstcase_raises_keyboard_interrupt_and_writes_nothing(tmp_path):
    # 100000 evaluations of 10 s runs per controller take hours.
    interrupt(lambda: tra.worstcase(ROBUSTNESS, worstcase__global_evals=100000, out=tmp_path / "wc"))
    assert not (tmp_path / "wc" / "summary.json").exists()


def test_an_interrupted_fit_raises_keyboard_interrupt_and_writes_nothing(tmp_path):
    data = pid_data(tmp_path)
    # 100000 starts of a fit take hours.
    interrupt(lambda: tra.fit(options={"fit.data": str(data), "fit.params": "mass.J_m", "fit.lower.mass.J_m": 0.5,
                                       "fit.upper.mass.J_m": 3, "fit.starts": 100000, "controller.type": "pid",
                                       "sim.t_end": 1}, out=tmp_path / "fit"))
    assert not (tmp_path / "fit" / "fit.json").exists()


def test_the_worstcase_command_stops_on_sigint_and_writes_nothing(tmp_path):
    out = tmp_path / "wc"
    run = subprocess.Popen([TRA, "worstcase", ROBUSTNESS, "--worstcase.global_evals=100000", "--no-progress",
                            "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    run.send_signal(signal.SIGINT)
    _, err = run.communicate(timeout=30)
    assert run.returncode == 130, err
    assert "interrupted by signal 2: nothing written into" in err
    assert not (out / "summary.json").exists()


def test_optimize_gives_the_programs_result(tmp_path):
    cli("optimize", "--optimize.controller=pid", "--optimize.max_evals=8", "--optimize.starts=1", "--sim.t_end=0.5",
        "--no-figures", "--out", str(tmp_path / "cli"))
    r = tra.optimize(optimize__controller="pid", optimize__max_evals=8, optimize__starts=1, sim__t_end=0.5,
                     out=tmp_path / "py")
    expected = json.load(open(tmp_path / "cli" / "result.json"))
    assert without_paths(r, tmp_path / "py") == without_paths(expected, tmp_path / "cli")


def test_fit_gives_the_programs_result(tmp_path):
    data = pid_data(tmp_path)
    options = {"fit.data": str(data), "fit.params": "mass.J_m", "fit.lower.mass.J_m": 0.5, "fit.upper.mass.J_m": 3,
               "fit.max_evals": 20, "fit.starts": 1, "controller.type": "pid", "sim.t_end": 1}
    cli("fit", *[f"--{k}={v}" for k, v in options.items()], "--no-figures", "--out", str(tmp_path / "cli"))
    r = tra.fit(options=options, out=tmp_path / "py")
    expected = json.load(open(tmp_path / "cli" / "fit.json"))
    assert without_paths(r, tmp_path / "py") == without_paths(expected, tmp_path / "cli")
    assert abs(r["result"]["starts"][0]["x"][0] - 1.6) < 1e-6  # the truth of the data, found again


def test_worstcase_gives_the_programs_summary(tmp_path):
    options = {"worstcase.global_evals": 10, "worstcase.local_evals": 4, "worstcase.polishes": 1,
               "worstcase.design_points": 8, "worstcase.check_points": 8, "worstcase.samples": 8, "sim.t_end": 0.5}
    cli("worstcase", ROBUSTNESS, *[f"--{k}={v}" for k, v in options.items()], "--no-progress",
        "--out", str(tmp_path / "cli"))
    r = tra.worstcase(ROBUSTNESS, options, out=tmp_path / "py")
    expected = json.load(open(tmp_path / "cli" / "summary.json"))
    assert without_paths(r, tmp_path / "py") == without_paths(expected, tmp_path / "cli")
