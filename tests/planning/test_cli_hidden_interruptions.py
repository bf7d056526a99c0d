"""A signal whose KeyboardInterrupt Python hides still stops a script: exit 130, one line.

CI failed on 2480d73 (tests/diagrams/test_issue13_tester4_startup_signals.py, "sigterm to
the parent"): the SIGTERM landed while numpy imported ``platform``, inside the class body
of ``uname_result``, where Python 3.11 wraps an exception raised in ``__set_name__``:

    RuntimeError: Error calling __set_name__ on 'cached_property' instance 'processor' in
    'uname_result'

and ``run_main`` let it out as a traceback with exit 1. A signal landing inside ``__del__``
was worse: Python printed "Exception ignored in: ..." and the script ran on to exit 0.
And a signal landing inside pydrake's own import printed a 40-line stack (pydrake logs it
as critical) before the one line. Each case here makes the signal land in the same place,
every time.
"""

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from planning.cli import interruption

ROOT = Path(__file__).resolve().parents[2]

# The script's main sends itself the signal from inside the place Python hides it in,
# then runs Python code there, so the handler runs inside it too.
SCRIPT = textwrap.dedent("""
    import os, signal, sys, time
    from planning.cli import run_main

    WHERE, SIGNAL, AFTER = sys.argv[1], getattr(signal, sys.argv[2]), sys.argv[3]

    def land_here():
        os.kill(os.getpid(), SIGNAL)
        for _ in range(10_000):
            pass

    def main(argv):
        if WHERE == "set_name":
            class Descriptor:
                def __set_name__(self, owner, name):
                    land_here()

            class Owner:
                field = Descriptor()
        elif WHERE == "del":
            class Doomed:
                def __del__(self):
                    land_here()

            Doomed()
        if AFTER == "work":
            for _ in range(300):  # 3 s of work the signal should have stopped
                time.sleep(0.01)
            print("ran on", file=sys.stderr)
        return 0

    run_main(main)
""")


def run(where, signal_name, after="work"):
    return subprocess.run([sys.executable, "-c", SCRIPT, where, signal_name, after],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("signal_name, line", [("SIGTERM", "interrupted (SIGTERM)"),
                                               ("SIGINT", "interrupted")])
@pytest.mark.parametrize("where", ["set_name", "del"])
def test_a_hidden_interruption_exits_130_with_one_line(where, signal_name, line):
    done = run(where, signal_name)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines() == [line]


def test_a_swallowed_signal_is_not_sent_again_once_main_has_returned():
    # main returns at once after the __del__: the resent signal must not then kill the
    # process (by SIGTERM's default action, once run_main has restored it).
    for _ in range(20):
        done = run("del", "SIGTERM", after="return")
        assert done.returncode in (0, 130), done
        assert len(done.stderr.splitlines()) <= 1, done.stderr
        assert "Exception ignored" not in done.stderr


def test_interruption_finds_the_cause_and_unsuppressed_contexts_only():
    stop = KeyboardInterrupt("interrupted (SIGTERM)")
    try:
        try:
            raise stop
        except KeyboardInterrupt as e:
            raise RuntimeError("Error calling __set_name__") from e
    except RuntimeError as wrapped:
        assert interruption(wrapped) is stop
    try:
        try:
            raise stop
        except KeyboardInterrupt:
            raise OSError("a cleanup failed while stopping")
    except OSError as during:
        assert interruption(during) is stop  # still the user's stop
    try:
        try:
            raise stop
        except KeyboardInterrupt:
            raise ValueError("a finding of its own") from None
    except ValueError as suppressed:
        assert interruption(suppressed) is None
    assert interruption(ValueError("x")) is None
    assert interruption(None) is None
    looped = RuntimeError("a")
    other = RuntimeError("b")
    looped.__context__, other.__context__ = other, looped
    assert interruption(looped) is None  # a cycle ends the walk


# Loaded at start-up (sitecustomize, from PYTHONPATH): sends the script itself SIGTERM
# from inside pydrake's initialisation, where it asks Python's logging for the "drake"
# logger. Before the scripts imported Drake inside planning.cli.signals_held, pydrake
# caught the KeyboardInterrupt there and logged "Could not initialize pydrake:
# KeyboardInterrupt: interrupted (SIGTERM)" with a 40-line stack before the one line.
SEND_INSIDE_PYDRAKE = textwrap.dedent("""
    import logging, os, signal, sys
    _get_logger = logging.getLogger

    def getLogger(name=None):
        if name == "drake" and sys.argv[0].endswith(".py") and not getLogger.sent:
            getLogger.sent = True
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(10_000):
                pass
        return _get_logger(name)

    getLogger.sent = False
    logging.getLogger = getLogger
""")


@pytest.mark.parametrize("script, args", [
    ("run_scenario.py", ["scenarios/paper-textbook-water.yaml"]),
    ("run_paper.py", []),
    ("ablate.py", ["sweeps/paper-closed-loop.yaml"]),
    ("bench_ablation.py", ["--quick"]),
])
def test_a_signal_inside_pydrakes_import_stops_a_script_with_one_line(tmp_path, script, args):
    (tmp_path / "hook").mkdir()
    (tmp_path / "hook" / "sitecustomize.py").write_text(SEND_INSIDE_PYDRAKE)
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "hook"))
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / script), *args, "--out",
                           str(tmp_path / "out")], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines() == ["interrupted (SIGTERM)"]


# Loaded at start-up: a Ctrl-C (SIGINT, to the script alone) the moment the script first
# imports numpy, the first of its heavy imports. run_paper.py imported them at module level,
# before run_main took Ctrl-C (0.9 s), plan.py too (0.25 s): a traceback, killed by SIGINT.
CTRL_C_AT_NUMPY = textwrap.dedent("""
    import os, signal, sys

    class CtrlCAtNumpy:
        def find_spec(self, name, path=None, target=None):
            if name == "numpy" and sys.argv[0].endswith(".py"):
                sys.meta_path.remove(self)
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(10_000):
                    pass
            return None

    sys.meta_path.insert(0, CtrlCAtNumpy())
""")


@pytest.mark.parametrize("script, args", [
    ("plan.py", ["data/maps/textbook-map.yaml", "--planner", "dijkstra"]),
    ("run_paper.py", ["--out", "OUT"]),
    ("reproduce_paper.py", ["--out", "OUT"]),
    ("run_scenario.py", ["scenarios/paper-textbook-water.yaml", "--out", "OUT"]),
    ("ablate.py", ["sweeps/paper-closed-loop.yaml", "--out", "OUT"]),
])
def test_ctrl_c_in_a_scripts_first_heavy_import_is_one_line(tmp_path, script, args):
    (tmp_path / "hook").mkdir()
    (tmp_path / "hook" / "sitecustomize.py").write_text(CTRL_C_AT_NUMPY)
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "hook"))
    args = [str(tmp_path / "out") if a == "OUT" else a for a in args]
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / script), *args], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines() == ["interrupted"]
