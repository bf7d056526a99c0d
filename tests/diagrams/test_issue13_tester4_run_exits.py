"""A run whose code calls sys.exit() or raises KeyboardInterrupt (a user's kind, or a library
it calls) fails that run only: it is recorded with the error and the sweep goes on. It
ended the whole sweep: SystemExit(3) from a worker's future made ablate.py exit 3 without a
word, and a KeyboardInterrupt from a run was taken for Ctrl-C (exit 130, "interrupted")."""

import json

import pytest

from tests.diagrams.test_sweep_robustness import ablate, lines, write_sweep

KINDS = '''
import sys

from diagrams.registry import register_sensor


def exits(section, build):
    sys.exit(3)


def interrupts(section, build):
    raise KeyboardInterrupt("raised by a run")


register_sensor("exits", exits, replace=True)
register_sensor("interrupts", interrupts, replace=True)
'''


@pytest.mark.parametrize("kind, error", [("exits", "SystemExit: 3"),
                                         ("interrupts", "KeyboardInterrupt: raised by a run")])
def test_a_run_that_exits_fails_alone(tmp_path, kind, error):
    (tmp_path / "exit_kinds.py").write_text(KINDS)
    sweep = write_sweep(tmp_path, seeds=[0, 1], imports=["exit_kinds"],
                        axes={"sensor.kind": ["ideal", kind]})
    out = tmp_path / "out"
    result = ablate(sweep, "--out", out, "--workers", "2", "--no-progress", timeout=120)
    assert result.returncode == 0, result.stderr
    records = [json.loads(x) for x in lines(out / "runs.jsonl")]
    assert len(records) == 4
    ok = {(r["axes"]["sensor.kind"], r["seed"]): r for r in records}
    assert all(ok[("ideal", s)]["ok"] for s in (0, 1))
    for seed in (0, 1):
        assert not ok[(kind, seed)]["ok"] and error in ok[(kind, seed)]["error"]
    assert "4 runs (4 in this invocation, 2 failed to build or crashed" in result.stdout
