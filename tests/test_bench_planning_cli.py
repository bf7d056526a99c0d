"""scripts/bench_planning.py on its small suite: every planner reported, files written."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_small_planner_benchmark(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench_planning.py"), "--out",
                          str(tmp_path), "--small", "--aco-seeds", "2"],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    data = json.loads((tmp_path / "results.json").read_text())
    assert len(data["maps"]) == 6  # 2 reference maps + 4 random ones
    summary = data["summary"]
    assert set(summary) == {"dijkstra", "aco", "improved-aco", "aco+ls", "improved-aco+ls",
                            "improved-aco+ls+routes", "visibility", "gcs"}
    assert summary["aco"]["runs"] == 12 and summary["dijkstra"]["runs"] == 6
    assert summary["improved-aco+ls+routes"]["runs"] == 12
    for name in ("aco+ls", "improved-aco+ls", "improved-aco+ls+routes"):
        # Polished: never longer than the grid walk, never shorter than the exact optimum.
        assert 1.0 - 1e-9 <= summary[name]["ratio_median"] <= summary[name][
            "ratio_before_polish_median"] + 1e-12
    assert summary["improved-aco+ls+routes"]["ratio_max"] <= summary["improved-aco+ls"][
        "ratio_max"] + 1e-12
    for name, s in summary.items():
        assert s["success_rate"] == 1.0 and s["collision_free_rate"] == 1.0, name
        assert s["ratio_median"] >= 1.0 - 1e-6, name
    assert summary["visibility"]["ratio_max"] == pytest.approx(1.0)
    assert summary["dijkstra"]["ratio_median"] > 1.0
    assert set(data["scaling"]["growth_exponent"]) == {"maklink", "dijkstra", "aco", "visibility", "gcs"}
    assert (tmp_path / "scaling.png").exists() and (tmp_path / "ratios.png").exists()
    assert "Dijkstra corridor" in (tmp_path / "results.md").read_text()
    assert "before the polish" in (tmp_path / "results.md").read_text()
