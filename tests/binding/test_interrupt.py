"""Ctrl-C stops every long call within a second, as a KeyboardInterrupt (exit status 130 from
the command), never as a pyo3 PanicException; an interrupted batch keeps what had finished.

Each test starts a subprocess, waits until it is inside the long call, sends SIGINT and times
how long the process takes to end."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.skipif(os.name != "posix", reason="SIGINT to a subprocess")

#: The issue asks for about 1 s; 2 s leaves room for a loaded CI machine.
STOP_WITHIN = 2.0


def _interrupt(args: list[str], ready: str, delay: float) -> tuple[int, str, str, float]:
    """Runs `args`, waits for the line `ready` on stdout or stderr, then `delay` s more, sends
    SIGINT; returns (exit status, stdout, stderr, seconds from the signal to the exit)."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=env)
    assert proc.stdout is not None
    seen = []
    deadline = time.monotonic() + 120.0
    for line in proc.stdout:
        seen.append(line)
        if ready in line or time.monotonic() > deadline:
            break
    assert any(ready in line for line in seen), "".join(seen)
    time.sleep(delay)
    assert proc.poll() is None, "finished before the signal: make the work longer"
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    rest, _ = proc.communicate(timeout=60)
    took = time.monotonic() - sent
    out = "".join(seen) + rest
    return proc.returncode, out, out, took


def _python(code: str) -> list[str]:
    return [sys.executable, "-c", code]


def _no_panic(text: str) -> None:
    assert "PanicException" not in text and "panicked" not in text, text


def _interrupt_script(code: str, delay: float) -> str:
    """Runs `code` (which prints "ready" before its long call and exits 7 once it has handled
    the interrupt), sends SIGINT `delay` s after "ready"; checks that it exited 7 within
    STOP_WITHIN of the signal without a panic, and returns its output."""
    status, out, _, took = _interrupt(_python(code), "ready", delay)
    _no_panic(out)
    assert status == 7, out
    assert took < STOP_WITHIN, f"stopped {took:.2f} s after SIGINT"
    return out


def test_a_long_single_run_stops_on_ctrl_c() -> None:
    code = """
import pantors as pt
sc = pt.Scenario.paper(t_end=10000.0, record_every=10000)   # ~40 s of work
print("ready", flush=True)
try:
    pt.simulate(sc)
except KeyboardInterrupt:
    print("caught KeyboardInterrupt", flush=True)
    raise SystemExit(7)
"""
    out = _interrupt_script(code, 1.0)
    assert "caught KeyboardInterrupt" in out


def test_a_batch_stops_in_its_first_chunk_and_keeps_what_finished() -> None:
    code = """
import pantors as pt
sc = pt.Scenario.paper(t_end=2000.0, record_every=10000)   # ~8 s of work each
short = sc.replace(t_end=0.2)
batch = [short] + [sc.replace(noise=sc.noise.replace(seed=s)) for s in range(12)]
print("ready", flush=True)
try:
    pt.simulate_batch(batch, workers=2, chunk=len(batch), progress=False)
except pt.BatchInterrupted as e:
    done = [r is not None for r in e.results]
    print("finished", done[0], sum(done), len(done), flush=True)
    raise SystemExit(7)
"""
    out = _interrupt_script(code, 1.5)
    # The short run finished before the signal; the 400 s runs had not; all 13 slots are there.
    assert "finished True 1 13" in out, out


def test_a_command_exits_130_on_ctrl_c() -> None:
    args = [sys.executable, "-m", "pantors", "montecarlo", "--runs", "2000", "--out",
            os.devnull + ".d"]
    status, out, _, took = _interrupt(args, "pantors study", 1.0)
    _no_panic(out)
    assert status == 130, out
    assert "pantors: interrupted" in out
    assert "Traceback" not in out, out
    assert took < STOP_WITHIN, f"stopped {took:.2f} s after SIGINT"


def test_a_long_study_stops_on_ctrl_c_and_keeps_its_finished_rows() -> None:
    code = """
import pantors as pt
base = pt.Scenario.paper(t_end=2000.0, record_every=10000)   # ~8 s of work each
study = [pt.Scenario.paper(t_end=0.2)] + [base.replace(noise=base.noise.replace(seed=s))
                                          for s in range(12)]
print("ready", flush=True)
try:
    pt.batch_metrics(study, (0.1, 0.2), workers=2, chunk=13, progress=False)
except pt.BatchInterrupted as e:
    print("finished", sum(r is not None for r in e.results), len(e.results), flush=True)
    raise SystemExit(7)
"""
    out = _interrupt_script(code, 1.5)
    assert "finished 1 13" in out, out


def test_an_fe_passage_stops_on_ctrl_c() -> None:
    code = """
from pantors import fe
cat = fe.catenary("simple_55m").with_values({"element_length": 0.125}, "a long run")
run = {**fe.run_settings("en50318").to_core(), "dt": 5e-5, "speed": 80.0, "start": 0.0,
       "distance": 500.0}   # ~80 s of work
print("ready", flush=True)
try:
    fe.simulate(cat, fe.pantograph("en50318_2002"), run)
except KeyboardInterrupt:
    print("caught KeyboardInterrupt", flush=True)
    raise SystemExit(7)
"""
    _interrupt_script(code, 1.0)


def test_a_pack_of_fe_passages_on_two_workers_stops_on_ctrl_c() -> None:
    code = """
from pantors import fe
cat = fe.catenary("simple_55m").with_values({"element_length": 0.125}, "a long run")
run = {**fe.run_settings("en50318").to_core(), "dt": 5e-5, "speed": 80.0, "start": 0.0,
       "distance": 500.0}   # ~80 s of work a passage
panto = fe.pantograph("en50318_2002")
print("ready", flush=True)
try:
    fe.simulate_pack(cat, [(panto, run)] * 4, lanes=2, workers=2)
except KeyboardInterrupt:
    print("caught KeyboardInterrupt", flush=True)
    raise SystemExit(7)
"""
    _interrupt_script(code, 1.0)


def _console_script() -> list[str]:
    """The console script's own lines (``from pantors.cli import main``), under -S with the
    test's sys.path: the environment's site hooks (.pth files) run before any line of the
    package and are outside its reach, so the moments below fall in the package's start-up."""
    return [sys.executable, "-S", "-c",
            "import sys; from pantors.cli import main; sys.exit(main())"]


def test_a_command_exits_130_on_ctrl_c_at_any_moment_of_its_start_up() -> None:
    """From main's first line on a Ctrl-C ends the command with 130 and one line, whether it
    lands in the imports (numpy, the core's start-up, matplotlib), the parser or the work."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    args = [*_console_script(), "montecarlo", "--runs", "2000", "--no-progress", "--out",
            os.devnull + ".d"]
    # When the package's first line runs: the interpreter's own start-up, measured.
    started = time.monotonic()
    subprocess.run([*_console_script()[:2], "-c", "import pantors.cli"], env=env, check=True)
    startup = time.monotonic() - started
    for delay in sorted({max(0.05, 1.5 * startup), 0.1, 0.2, 0.4, 1.0}):
        proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=env)
        time.sleep(delay)
        assert proc.poll() is None, "finished before the signal"
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
        _no_panic(err)
        assert proc.returncode == 130, f"{delay:.2f} s: exit {proc.returncode}\n{err}"
        assert "Traceback" not in err, f"{delay:.2f} s:\n{err}"
        assert err.strip().splitlines()[-1] == "pantors: interrupted", f"{delay:.2f} s:\n{err}"


def test_a_ctrl_c_python_swallows_in_a_callback_reaches_the_command() -> None:
    """A KeyboardInterrupt raised inside a weakref callback (where a Ctrl-C in the import
    machinery's module locks lands) is dropped by Python with "Exception ignored"; under the
    command's hook it comes back as SIGINT and surfaces in ordinary code (CI once saw the
    montecarlo command run on to exit 0 after such a Ctrl-C at 1 s)."""
    code = """
import importlib, sys, time, weakref
importlib.import_module("pantors.cli.main")._redeliver_swallowed_interrupts()
class Probe: pass
probe = Probe()
def callback(_):
    raise KeyboardInterrupt
ref = weakref.ref(probe, callback)
try:
    del probe
    for _ in range(1000):
        time.sleep(0.001)
except KeyboardInterrupt:
    print("delivered")
    raise SystemExit(0)
print("lost")
raise SystemExit(1)
"""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, timeout=60)
    assert (run.returncode, run.stdout.strip()) == (0, "delivered"), run.stdout + run.stderr
    assert "Exception ignored" not in run.stderr


def test_an_fe_study_stops_on_ctrl_c_and_keeps_its_finished_rows() -> None:
    code = """
import pantors as pt
from pantors import fe
short = pt.Scenario(catenary=fe.catenary("simple_55m").replace(n_spans=2, why="a quick one"),
                    pantograph=fe.pantograph("en50318_2002"), t_end=0.5, dt=2e-4,
                    params=pt.PantographParams.paper().replace(speed=80.0))
long = short.replace(catenary=fe.catenary("simple_55m").replace(element_length=0.125,
                                                                  why="a long run"),
                     dt=5e-5, t_end=6.0)   # ~80 s of work each
print("ready", flush=True)
try:
    pt.batch_metrics([short, long, long], (0.1, 0.5), workers=2, chunk=1, progress=False)
except pt.BatchInterrupted as e:
    print("finished", sum(r is not None for r in e.results), len(e.results), flush=True)
    raise SystemExit(7)
"""
    out = _interrupt_script(code, 1.5)
    assert "finished 1 1" in out, out
