"""The contract of scripts/run_scenario.py: its four files, and exit 2 on bad scenarios."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from diagrams.simulation import TRAJECTORY_COLUMNS

ROOT = Path(__file__).resolve().parents[1]
WATER = ROOT / "scenarios" / "paper-textbook-water.yaml"
SUMMARY_KEYS = {"reached_goal", "time_to_goal_s", "final_position_error_m", "min_clearance_m",
                "hull_clearance_m", "planned_length_m", "travelled_length_m",
                "max_cross_track_error_m", "sim_time_s", "wall_time_s", "real_time_factor",
                "planner", "plant", "sensor", "controller", "seed"}


def run(*args):
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "run_scenario.py"),
                           *map(str, args)], capture_output=True, text=True, cwd=ROOT)


def test_writes_the_four_files(tmp_path):
    out = run(WATER, "--out", tmp_path, "--seed", "4", "--scenario_text",
              "{simulation_duration: 4.0, sensor: {kind: ideal}}")
    assert out.returncode == 0, out.stderr
    assert "paper-textbook-water" in out.stdout
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0]
    assert header == ",".join(TRAJECTORY_COLUMNS)
    data = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    assert data.shape == (201, 15) and data[0, 0] == 0.0 and data[-1, 0] == pytest.approx(4.0)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(summary)
    assert summary["seed"] == 4 and summary["sensor"] == "ideal"
    assert summary["sim_time_s"] == pytest.approx(4.0)
    assert (tmp_path / "trajectory.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "diagram.dot").read_text().startswith("digraph")
    assert not list(tmp_path.glob(".*.tmp"))  # no temporary files left behind


BAD = {
    "unknown-key": ("{plant: {kind: water, wheels: 4}}", "wheels"),
    "wrong-type": ("{simulation_duration: soon}", "simulation_duration"),
    "unknown-planner": ("{planner: {kind: teleport}}", "planner.kind"),
    "unknown-plant": ("{plant: {kind: air}}", "plant.kind"),
    "unknown-sensor": ("{sensor: {kind: gps}}", "sensor.kind"),
    "negative-duration": ("{simulation_duration: -1.0}", "simulation_duration"),
    "negative-rate": ("{sensor: {ndi: {rate: -60.0}}}", "sensor.ndi.rate"),
    "negative-period": ("{controller: {los: {period: -0.02}}}", "controller.period"),
    "bad-dropout": ("{sensor: {ndi: {dropout_probability: 2.0}}}", "dropout_probability"),
    "bad-ants": ("{planner: {aco: {ants: 0}}}", "planner.aco.ants"),
    "map-missing": ("{map: {file: nowhere.yaml}}", "not found"),
    "map-error": ("{map: {file: '', bounds: [0, 0, 2, 2], obstacles: [[[0, 0], [1, 1]]], "
                  "start: [0.1, 0.1], goal: [1.9, 1.9]}}", "obstacles[0]"),
    "bad-yaml": ("{planner: [", "YAML"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenarios_exit_2_with_one_line(tmp_path, case):
    text, expected = BAD[case]
    out = run(WATER, "--out", tmp_path, "--scenario_text", text)
    assert out.returncode == 2, (case, out.stdout, out.stderr[-500:])
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0], (case, out.stderr)
    assert not (tmp_path / "summary.json").exists()


def test_missing_scenario_file(tmp_path):
    out = run(tmp_path / "none.yaml", "--out", tmp_path)
    assert out.returncode == 2 and "scenario file not found" in out.stderr
