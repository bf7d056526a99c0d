"""`make run`'s script end to end, with few seeds: plans, reproduction and closed-loop runs."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_run_paper_writes_every_part(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "run_paper.py"), "--out",
                          str(tmp_path), "--seeds", "2"], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    plans = json.loads((tmp_path / "plans" / "textbook.json").read_text())
    assert set(plans) == {"dijkstra", "aco", "improved-aco", "visibility", "gcs"}
    assert plans["dijkstra"]["route"] == [8, 7, 6, 12, 13, 11]
    assert (tmp_path / "reproduction" / "results.md").exists()
    for name in ("paper-textbook-water", "paper-experiment-land", "paper-experiment-land-radius"):
        summary = json.loads((tmp_path / "scenarios" / name / "summary.json").read_text())
        assert summary["reached_goal"] and not summary["collided"], name
        assert name in out.stdout
        replay = tmp_path / "scenarios" / name / "replay.html"
        assert replay.stat().st_size < 5e6, name  # the paper replays stay under 5 MB
