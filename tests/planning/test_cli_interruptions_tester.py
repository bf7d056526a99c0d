"""An independent tester's cases against planning.cli.run_main's interruption contract
(d8cd29b): once a script runs, Ctrl-C or SIGTERM exits 130 with exactly one stderr line,
leaves no half-written file, and a finished script is not killed afterwards.

Each case makes the signal land in the same place every time (sent from inside the code
it must interrupt), so none depends on timing luck.
"""

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from planning import io

ROOT = Path(__file__).resolve().parents[2]


def run_script(text, *args, env=None, timeout=60):
    return subprocess.run([sys.executable, "-c", textwrap.dedent(text), *map(str, args)],
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout, env=env)


# The resend of a signal swallowed in a __del__ ran in a threading.Timer started from inside
# the unraisablehook: Timer.start() waits for the new thread, and when that took longer than
# RESEND_DELAY (a loaded machine: 2 of 10 runs of test_cli_hidden_interruptions.py failed
# with a CPU burner beside it) the resent signal landed inside the hook itself. Python then
# printed "Exception ignored in sys.unraisablehook" with a stack, and the script ran on to
# exit 0. RESEND_DELAY = 0 is that slow start, every time.
SLOW_THREAD_START = """
    import os, signal, sys, time
    import planning.cli
    from planning.cli import run_main

    planning.cli.RESEND_DELAY = 0.0  # the resend due before the thread has even started
    SIGNAL = getattr(signal, sys.argv[1])

    class Doomed:
        def __del__(self):
            os.kill(os.getpid(), SIGNAL)
            for _ in range(10_000):
                pass

    def main(argv):
        Doomed()
        for _ in range(300):  # 3 s of work the signal should have stopped
            time.sleep(0.01)
        print("ran on", file=sys.stderr)
        return 0

    run_main(main)
"""


@pytest.mark.parametrize("signal_name, line", [("SIGTERM", "interrupted (SIGTERM)"),
                                               ("SIGINT", "interrupted")])
def test_a_resend_due_before_its_thread_starts_still_stops_the_script(signal_name, line):
    for _ in range(3):
        done = run_script(SLOW_THREAD_START, signal_name)
        assert done.returncode == 130, done.stderr
        assert done.stderr.splitlines() == [line]


# Double Ctrl-C (or Ctrl-C after a SIGTERM): the second signal lands while run_main reports
# the first. The report is the one line; it printed a KeyboardInterrupt traceback instead.
SECOND_SIGNAL_WHILE_REPORTING = """
    import os, signal, sys
    from planning.cli import run_main

    SECOND = getattr(signal, sys.argv[1])

    class Stderr:  # the second signal arrives as the line is written
        def __init__(self, real):
            self.real, self.sent = real, False

        def write(self, text):
            if not self.sent:
                self.sent = True
                os.kill(os.getpid(), SECOND)
                for _ in range(10_000):
                    pass
            return self.real.write(text)

        def flush(self):
            self.real.flush()

    def main(argv):
        sys.stderr = Stderr(sys.__stderr__)
        raise KeyboardInterrupt("interrupted (SIGTERM)")

    run_main(main)
"""


@pytest.mark.parametrize("second", ["SIGINT", "SIGTERM"])
def test_a_second_signal_while_the_first_is_reported_keeps_the_one_line(second):
    done = run_script(SECOND_SIGNAL_WHILE_REPORTING, second)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines() == ["interrupted (SIGTERM)"]


def test_a_signal_just_after_the_temp_file_is_made_leaves_no_temp_file(tmp_path, monkeypatch):
    # atomic_write made its temp file, then closed it and set its mode before the try that
    # removes it: a signal there left ".summary.json.XXXX.tmp" (empty) beside the outputs.
    def interrupted():
        raise KeyboardInterrupt("interrupted (SIGTERM)")

    monkeypatch.setattr(io, "_umask", interrupted)
    with pytest.raises(KeyboardInterrupt):
        io.atomic_write_text(tmp_path / "summary.json", "{}\n")
    assert list(tmp_path.iterdir()) == []


# Loaded at start-up (sitecustomize, from PYTHONPATH): sends run_scenario.py SIGTERM once
# summary.json has been written, the second of its files (it writes for some 3 s after the
# simulation, half of a short run's time).
SIGNAL_AFTER_SUMMARY = textwrap.dedent("""
    import os, signal, sys
    _replace = os.replace

    def replace(src, dst, *args, **kwargs):
        _replace(src, dst, *args, **kwargs)
        if str(dst).endswith("summary.json") and sys.argv[0].endswith("run_scenario.py"):
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(10_000):
                pass

    os.replace = replace
""")


def test_run_scenario_interrupted_while_writing_writes_nothing(tmp_path):
    # README: "Ctrl-C or SIGTERM exits 130 with one line and writes nothing". A signal
    # while the files were written left trajectory.csv and summary.json of this run beside
    # the plots of an earlier one in the same folder.
    (tmp_path / "hook").mkdir()
    (tmp_path / "hook" / "sitecustomize.py").write_text(SIGNAL_AFTER_SUMMARY)
    out = tmp_path / "out"
    out.mkdir()
    (out / "timeseries.png").write_text("an earlier run's plot")
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "hook"))
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "run_scenario.py"),
         "scenarios/paper-textbook-water.yaml", "--no-replay", "--out", str(out),
         "--scenario_text", "{planner: {kind: dijkstra}, sensor: {kind: ideal}, "
                            "simulation_duration: 2.0}"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines() == [f"interrupted: nothing written to {out}/"]
    assert sorted(p.name for p in out.iterdir()) == ["timeseries.png"]
    assert (out / "timeseries.png").read_text() == "an earlier run's plot"


TWICE = """
    import gc, signal, sys
    from planning.cli import run_main

    before = sys.unraisablehook, signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)

    class Broken:
        def __del__(self):
            raise OSError("a close that failed")

    def main(argv):
        assert sys.unraisablehook is not before[0]
        Broken()
        gc.collect()
        return 0

    for _ in range(2):  # twice in one process
        try:
            run_main(main, [])
        except SystemExit as exit:
            assert exit.code == 0, exit.code
        after = sys.unraisablehook, signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
        assert after == before, (after, before)
    print("both returned")
"""


def test_run_main_twice_restores_the_hook_and_other_unraisables_still_print():
    done = run_script(TWICE)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "both returned\n"
    assert done.stderr.count("Exception ignored in: <function Broken.__del__") == 2
    assert done.stderr.count("OSError: a close that failed") == 2


# The interpreter's shutdown after run_main (some 170 ms for run_scenario.py: atexit
# callbacks, then the modules' teardown) had the default handlers back: a second Ctrl-C
# there killed the process by SIGINT (returncode -2) after the one line, a SIGTERM by
# SIGTERM (-15), and a signal there after finished work did the same, or printed
# "Exception ignored in atexit callback" with a stack. (Found by signalling
# run_scenario.py at random times: 6 of 13 double Ctrl-Cs.) The signal here lands in an
# atexit callback registered before run_main, so it runs after run_main's own.
SIGNAL_IN_SHUTDOWN = """
    import atexit, os, signal, sys
    from planning.cli import run_main

    SIGNAL, HOW = getattr(signal, sys.argv[1]), sys.argv[2]

    def late():
        os.kill(os.getpid(), SIGNAL)
        for _ in range(10_000):
            pass

    atexit.register(late)

    def main(argv):
        if HOW == "interrupted":
            raise KeyboardInterrupt("interrupted (SIGTERM)")
        return 0

    run_main(main)
"""


@pytest.mark.parametrize("signal_name", ["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("how, code, stderr", [("interrupted", 130, ["interrupted (SIGTERM)"]),
                                               ("finished", 0, [])])
def test_a_signal_during_the_shutdown_after_run_main_changes_nothing(signal_name, how, code,
                                                                      stderr):
    done = run_script(SIGNAL_IN_SHUTDOWN, signal_name, how)
    assert done.returncode == code, done.stderr
    assert done.stderr.splitlines() == stderr


# plan.py and run_paper.py imported numpy, shapely, yaml (and matplotlib) at module
# level, before run_main: 0.2-0.7 s of the script's own lines where a Ctrl-C printed a
# 15-line traceback and a SIGTERM killed the script silently (-15). (Found by signalling
# plan.py at random times: 5 of 30; main's 3c54983 moved those imports into main.) The
# signal here lands inside the import of yaml, which both need.
SIGNAL_IN_YAML_IMPORT = textwrap.dedent("""
    import os, signal, sys

    class SignalOnImport:
        def find_spec(self, name, path=None, target=None):
            if name == "yaml" and sys.argv[0].endswith(os.environ["SCRIPT"]):
                sys.meta_path.remove(self)
                os.kill(os.getpid(), getattr(signal, os.environ["SIGNAL"]))
                for _ in range(10_000):
                    pass
            return None

    sys.meta_path.insert(0, SignalOnImport())
""")


@pytest.mark.parametrize("signal_name, line", [("SIGTERM", "interrupted (SIGTERM)"),
                                               ("SIGINT", "interrupted")])
@pytest.mark.parametrize("script, args", [
    ("plan.py", ["data/maps/textbook-map.yaml", "--planner", "dijkstra"]),
    ("run_paper.py", ["--out", "OUT"]),
])
def test_a_signal_in_a_scripts_module_level_imports_exits_130_with_one_line(
        tmp_path, script, args, signal_name, line):
    (tmp_path / "hook").mkdir()
    (tmp_path / "hook" / "sitecustomize.py").write_text(SIGNAL_IN_YAML_IMPORT)
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "hook"), SCRIPT=script, SIGNAL=signal_name)
    args = [str(tmp_path / "out") if a == "OUT" else a for a in args]
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / script), *args], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines() == [line]
    assert not (tmp_path / "out").exists()


# run_main starts its resend thread before main; a thread's start waits for the thread,
# and a signal landing there must not escape as a traceback.
SIGNAL_WHILE_RUN_MAIN_STARTS = """
    import os, signal, sys, threading
    from planning.cli import run_main

    _start = threading.Thread.start

    def start(self):
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(10_000):
            pass
        _start(self)

    threading.Thread.start = start
    run_main(lambda argv: 0)
"""


def test_a_signal_while_run_main_starts_its_resend_thread_exits_130_with_one_line():
    done = run_script(SIGNAL_WHILE_RUN_MAIN_STARTS)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines() == ["interrupted (SIGTERM)"]
