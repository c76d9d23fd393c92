"""The command line: click's runner for the commands, one real subprocess for the whole path."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from click.testing import CliRunner

from mrexplore.cli import app
from mrexplore.cli.common import fmt
from mrexplore.evaluation.record import MACHINE_DEPENDENT, METRICS

runner = CliRunner()

QUICK = ["--world", "warehouse", "--strategy", "nearest", "--max-time", "30"]


def invoke(*args: str):
    return runner.invoke(app, list(args))


def test_run_json_prints_the_metrics(tmp_path):
    result = invoke("run", *QUICK, "--json", "--out", str(tmp_path / "r"))
    assert result.exit_code == 0, result.output
    metrics = json.loads(result.stdout)
    for key in ("world", "start", "strategy", "robots", "seed", "stop_reason", "complete",
                *(m.key for m in METRICS), "version", "start_poses", "scenario"):
        assert key in metrics
    assert set(metrics["time_to"]) == {"0.5", "0.75", "0.9", "0.95", "0.99"}
    assert set(metrics["map_overlap"]) == {"robot_1", "robot_2", "robot_3", "merged"}
    written = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert written == metrics


def test_run_summary_prints_the_values_of_the_json_record(tmp_path):
    result = runner.invoke(app, ["run", *QUICK, "--out", str(tmp_path / "r")],
                           env={"COLUMNS": "250"})
    assert result.exit_code == 0, result.output
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())
    rows = {}
    for line in result.stdout.splitlines():
        cells = [c.strip() for c in line.strip("│| ").split("│")]
        if len(cells) == 2:
            rows[cells[0]] = cells[1]
    shown = [m.key for m in METRICS if m.summary]
    assert set(shown) <= set(rows)
    for key in ("stop_reason", *shown):
        if key not in MACHINE_DEPENDENT:
            assert rows[key] == fmt(metrics[key]), key


@pytest.mark.parametrize(("args", "needle"), [
    (["--world", "offce"], "did you mean 'office'"),
    (["--strategy", "nerest"], "did you mean 'nearest'"),
    (["--set", "nav.goal_tol=1"], "did you mean 'goal_tolerance'"),
    (["--set", "nav.goal_tolerance=abc"], "not a valid float"),
    (["--set", "navv.goal_tolerance=1"], "unknown section 'navv'"),
    (["--start", "0,0,0;0,1,0;100,100,0"], "off the map"),
    (["--start", "7.45,0,0;0,1,0;0,-1,0"], "start pose 1"),
    (["--start", "1,2"], "start poses given for a team of 3"),
    (["--world", "/no/such/map.yaml"], "file not found"),
])
def test_bad_input_is_one_line_without_traceback(args, needle, tmp_path):
    result = invoke("run", "--quiet", "--out", str(tmp_path / "r"), *args)
    assert result.exit_code == 2
    text = result.output
    assert needle in text
    assert "Traceback" not in text
    assert not (tmp_path / "r").exists()


def test_truncated_map_file(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"P5\n10 10\n255\n" + bytes(20))
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")
    result = invoke("run", "--world", str(tmp_path / "m.yaml"), "--quiet")
    assert result.exit_code == 2 and "m.pgm" in result.output and "Traceback" not in result.output


def test_yaml_without_resolution(tmp_path):
    (tmp_path / "m.yaml").write_text("image: m.pgm\norigin: [0, 0, 0]\n")
    result = invoke("run", "--world", str(tmp_path / "m.yaml"), "--quiet")
    assert result.exit_code == 2 and "resolution" in result.output


def test_worlds_and_stats_and_strategies():
    result = invoke("worlds")
    assert result.exit_code == 0
    for name in ("blocks", "maze", "office", "warehouse"):
        assert name in result.stdout
    result = invoke("world-stats", "office")
    assert result.exit_code == 0 and "Free_Area" in result.stdout
    result = invoke("strategies")
    assert result.exit_code == 0
    for name in ("nearest", "cfe", "cfe-thesis", "rrt"):
        assert name in result.stdout
    result = invoke("strategies", "cfe")
    assert result.exit_code == 0 and "c_weight" in result.stdout


def test_plugin_strategy(tmp_path):
    plugin = tmp_path / "mine.py"
    plugin.write_text(
        "import dataclasses\n"
        "from mrexplore.params import param\n"
        "from mrexplore.strategies import StrategySpec, register, make_strategy\n"
        "@dataclasses.dataclass(frozen=True)\n"
        "class P:\n"
        "    rate_hz: float = param(1.0, 'rate')\n"
        "class Mine:\n"
        "    def __init__(self, params):\n"
        "        self.inner = make_strategy('nearest')\n"
        "        self.rate_hz = params.rate_hz\n"
        "    def reset(self, team, rng):\n"
        "        self.inner.reset(team, rng)\n"
        "    def decide(self, obs):\n"
        "        return self.inner.decide(obs)\n"
        "register(StrategySpec('mine', 'nearest, as a plugin', P, Mine))\n")
    result = invoke("run", "--plugin", str(plugin), "--strategy", "mine", "--world", "warehouse",
                    "--max-time", "20", "--json", "--out", str(tmp_path / "r"))
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["strategy"] == "mine"


def test_real_subprocess(tmp_path):
    cmd = [sys.executable, "-m", "mrexplore.cli", "run", *QUICK, "--json", "--quiet",
           "--out", str(tmp_path / "r")]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["world"] == "warehouse"
    bad = subprocess.run([*cmd[:4], "--world", "nowhere"], capture_output=True, text=True,
                         timeout=300)
    assert bad.returncode == 2
    assert "unknown world 'nowhere'" in bad.stderr and "Traceback" not in bad.stderr
