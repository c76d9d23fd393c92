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
    (["--set", "nav.goal_tol=1"], "did you mean 'nav.goal_tolerance'"),
    (["--set", "nav.goal_tolerance=abc"], "not a valid float"),
    (["--set", "navv.goal_tolerance=1"], "unknown section 'navv'"),
    (["--start", "0,0,0;0,1,0;100,100,0"], "off the map"),
    (["--start", "7.45,0,0;0,1,0;0,-1,0"], "start pose 1"),
    (["--start", "1,2", "--robots", "3"], "start poses given for a team of 3"),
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


# -- a newcomer's way in: params, check, --start, plugins everywhere ---------------------------------

WIDE = {"COLUMNS": "250", "MREXPLORE_PLUGINS": None}


def _listed_keys(text: str) -> set[str]:
    return {cells[1].strip() for line in text.splitlines()
            if len(cells := line.split("│")) > 2 and "." in cells[1]}


def test_params_lists_every_key_of_every_section_with_unit_and_range():
    from mrexplore.config import SECTIONS
    from mrexplore.params import field_names

    result = runner.invoke(app, ["params"], env=WIDE)
    assert result.exit_code == 0, result.output
    expected = {f"{section}.{name}" for section, cls in SECTIONS.items() for name in field_names(cls)}
    assert _listed_keys(result.stdout) == expected
    row = next(line for line in result.stdout.splitlines() if "│ robot.v_max " in line)
    assert [c.strip() for c in row.split("│")[1:6]] == ["robot.v_max", "0.3", "m/s",
                                                        "a number > 0", "max forward speed (max_vel_x)"]
    assert "│ seed " in result.stdout and "an integer >= 0" in result.stdout
    assert "cfe.c_weight" not in result.stdout


@pytest.mark.parametrize("args", [["params", "cfe"], ["params", "--strategy", "cfe"]])
def test_params_of_a_strategy_adds_its_keys(args):
    from mrexplore.params import field_names
    from mrexplore.strategies import strategy_params

    result = runner.invoke(app, args, env=WIDE)
    assert result.exit_code == 0, result.output
    keys = _listed_keys(result.stdout)
    assert {f"cfe.{name}" for name in field_names(strategy_params("cfe"))} <= keys
    assert "nav.goal_tolerance" in keys
    row = next(line for line in result.stdout.splitlines() if "│ cfe.cost_path " in line)
    assert "one of 'straight', 'planned'" in row


def test_start_poses_set_the_team_size(tmp_path):
    result = runner.invoke(app, ["run", *QUICK, "--max-time", "4", "--start", "0,0,0;-2,0,0",
                                 "--json", "--out", str(tmp_path / "r")], env=WIDE)
    assert result.exit_code == 0, result.output
    metrics = json.loads(result.stdout)
    assert metrics["robots"] == 2 and metrics["start_poses"] == [[0.0, 0.0, 0.0], [-2.0, 0.0, 0.0]]
    assert len(metrics["distance_m"]) == 2


CHECKED_PLUGIN = '''
import dataclasses

import numpy as np

from mrexplore.params import param
from mrexplore.strategies import StrategySpec, make_strategy, register


@dataclasses.dataclass(frozen=True)
class P:
    rate_hz: float = param(1.0, "decisions per simulated second [Hz]", gt=0.0)


class Good:
    def __init__(self, params):
        self.rate_hz = params.rate_hz
        self.inner = make_strategy("nearest")

    def reset(self, team, rng):
        self.inner.reset(team, rng)

    def decide(self, obs):
        return self.inner.decide(obs)


class GlobalRng(Good):
    def decide(self, obs):  # numpy's global RNG: not reproducible from the run's seed
        spec = obs.spec
        return {0: (spec.origin_x + np.random.random() * spec.cols * spec.resolution,
                    spec.origin_y + np.random.random() * spec.rows * spec.resolution)}


register(StrategySpec("SUFFIX-good", "nearest, wrapped", P, Good))
BROKEN
'''


@pytest.mark.slow
def test_check_passes_a_conforming_plugin_and_names_the_broken_rule(tmp_path):
    good = tmp_path / "good.py"
    good.write_text(CHECKED_PLUGIN.replace("SUFFIX", "chk1").replace("BROKEN", ""))
    result = runner.invoke(app, ["check", str(good), "--max-time", "20"], env=WIDE)
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines() == ["PASS chk1-good"]
    mixed = tmp_path / "mixed.py"
    mixed.write_text(CHECKED_PLUGIN.replace("SUFFIX", "chk2").replace(
        "BROKEN", 'register(StrategySpec("chk2-random", "global rng", P, GlobalRng))'))
    result = runner.invoke(app, ["check", str(mixed), "--max-time", "20"], env=WIDE)
    assert result.exit_code == 1, result.output
    assert result.stdout.splitlines() == [
        "PASS chk2-good", "FAIL chk2-random: the same seed gave different goals: is a global RNG "
        "in use?"]


def test_batch_plugin_option_and_experiment_plugins_key(tmp_path):
    from mrexplore.io.records import read_results_csv

    (tmp_path / "lib").mkdir()
    plugin = tmp_path / "lib" / "mine_b.py"
    plugin.write_text(CHECKED_PLUGIN.replace("SUFFIX", "bat").replace("BROKEN", ""))
    common = ["--worlds", "warehouse", "--strategies", "bat-good", "--runs", "1",
              "--set", "sim.max_time=4", "--robots", "2"]
    result = runner.invoke(app, ["batch", "--out", str(tmp_path / "b1"), "--workers", "2",
                                 "--plugin", str(plugin), *common], env=WIDE)
    assert result.exit_code == 0, result.output
    rows = read_results_csv(tmp_path / "b1" / "results.csv")
    assert [(r["strategy"], r["stop_reason"]) for r in rows] == [("bat-good", "time_limit")]
    experiment = tmp_path / "e.yaml"
    experiment.write_text("plugins: [lib/mine_b.py]\nworlds: [warehouse]\nstrategies: [bat-good]\n"
                          "runs: 2\nrobots: 2\nsettings: {sim.max_time: 4}\n")
    result = runner.invoke(app, ["batch", "--out", str(tmp_path / "b2"), "--workers", "2",
                                 "--config", str(experiment)], env=WIDE)
    assert result.exit_code == 0, result.output
    rows = read_results_csv(tmp_path / "b2" / "results.csv")
    assert [r["stop_reason"] for r in rows] == ["time_limit", "time_limit"]
