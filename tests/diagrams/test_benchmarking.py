"""The speed benchmark's parts: the C++ floor probe's event pattern, the workers, the CLI."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from diagrams.benchmarking import MakeFloorProbeDiagram, Worker, run_floor_probe
from diagrams.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
WATER = ROOT / "scenarios" / "paper-textbook-water.yaml"


def test_floor_probe_has_the_scenarios_event_pattern():
    scenario, _ = load_scenario(WATER)
    diagram = MakeFloorProbeDiagram(scenario)
    # Only C++ systems: none of ours.
    assert all(type(s).__module__.startswith("pydrake") for s in diagram.GetSystems())
    # Events at 60 Hz and 50 Hz end steps: in 1 s, 60 + 50 - 10 shared times = 100 steps,
    # give or take one for the rounding of the last event time. (At 60 Hz alone, 60.)
    result = run_floor_probe(scenario, 1.0)
    assert 100 <= result["steps"] <= 101
    assert result["real_time_factor"] > 0


def test_worker_times_a_scenario_and_reports_errors():
    with Worker(ROOT, "this") as worker:
        reply = worker.request(scenario=str(WATER), overrides="simulation_duration: 0.5")
        assert reply["sim_time_s"] == pytest.approx(0.5)
        assert reply["real_time_factor"] > 0
        with pytest.raises(RuntimeError, match="this worker"):
            worker.request(scenario=str(ROOT / "scenarios" / "missing.yaml"))


def test_bench_simulation_cli(tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "bench_simulation.py"), "--out", str(tmp_path),
         "--repeats", "1", "--scenario", "paper-textbook-water",
         "--scenario_text", "simulation_duration: 0.5"],
        capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    data = json.loads((tmp_path / "bench_simulation.json").read_text())
    entry = data["scenarios"]["paper-textbook-water"]
    assert entry["rtf_median"] > 0 and data["floor"]["rtf_median"] > 0
    assert entry["ratio_to_floor"] == pytest.approx(entry["rtf_median"]
                                                    / data["floor"]["rtf_median"])
    assert "C++ floor probe" in out.stdout


def test_bench_simulation_bad_arguments(tmp_path):
    script = str(ROOT / "scripts" / "bench_simulation.py")
    for extra in (["--scenario", "nonsense"], ["--baseline", "no-such-revision-xyz"]):
        out = subprocess.run([sys.executable, script, "--out", str(tmp_path), "--repeats", "1",
                              *extra], capture_output=True, text=True, cwd=ROOT)
        assert out.returncode == 2, out.stderr
        assert len(out.stderr.strip().splitlines()) == 1
