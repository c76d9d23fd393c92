"""Bad input: a catalogue of parameters, maps, starts, files and plugins that must be refused.

Every case goes through the real command line (click's runner on ``mrexplore.cli.app``; two of
them through a real ``python -m mrexplore.cli`` process) and must end with exit code 2, exactly
one line on stderr that starts with ``error:`` and names the problem, no traceback, and no output
folder: the input is checked before the first simulation step.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import pytest
from click.testing import CliRunner

from mrexplore.cli import app

QUICK = ["--world", "warehouse", "--strategy", "nearest", "--max-time", "20"]
PGM = b"P5\n4 3\n255\n" + bytes([254]) * 12  # a 4 x 3 free map

# CliRunner restores these after each call: a --plugin must not leak into later tests
CLEAN_ENV = {"MREXPLORE_PLUGINS": None, "COLUMNS": "200"}


class Case(NamedTuple):
    args: list[str]
    needle: str  # what the one line must say
    setup: Callable[[Path], None] | None = None


def _map(yaml_text: str, image: bytes | None = PGM, image_name: str = "m.pgm"):
    def setup(folder: Path) -> None:
        (folder / "m.yaml").write_text(yaml_text)
        if image is not None:
            (folder / image_name).write_bytes(image)
    return setup


def _write(name: str, text: str):
    def setup(folder: Path) -> None:
        (folder / name).write_text(text)
    return setup


GOOD_YAML = "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n"

RUN_CASES: dict[str, Case] = {
    # parameters out of their declared range
    "negative seed": Case(["--seed", "-1"], "seed = -1 is out of range: must be an integer >= 0"),
    "negative beams": Case(["--set", "lidar.beams=-5"],
                           "lidar.beams = -5 is out of range: must be an integer >= 1"),
    "zero beams": Case(["--set", "lidar.beams=0"], "lidar.beams = 0 is out of range"),
    "zero range_max": Case(["--set", "lidar.range_max=0"],
                           "lidar.range_max = 0.0 is out of range: must be a number > 0"),
    "zero v_max": Case(["--set", "robot.v_max=0"], "robot.v_max = 0.0 is out of range"),
    "negative goal_tolerance": Case(["--set", "nav.goal_tolerance=-1"],
                                    "nav.goal_tolerance = -1.0 is out of range"),
    "stop-at 0": Case(["--stop-at", "0"], "sim.stop_at = 0.0 is out of range: must be a number "
                                          "in (0, 1]"),
    "stop-at 1.5": Case(["--stop-at", "1.5"], "sim.stop_at = 1.5 is out of range"),
    "stop-at -0.1": Case(["--stop-at", "-0.1"], "sim.stop_at = -0.1 is out of range"),
    "max-time 0": Case(["--max-time", "0"], "sim.max_time = 0.0 is out of range: must be a "
                                            "number > 0"),
    "max-time -5": Case(["--max-time", "-5"], "sim.max_time = -5.0 is out of range"),
    "max-time inf": Case(["--max-time", "inf"], "sim.max_time = inf is out of range"),
    "zero dt": Case(["--set", "sim.dt=0"], "sim.dt = 0.0 is out of range: must be a number in (0, 1]"),
    "nan dt": Case(["--set", "sim.dt=nan"], "sim.dt: 'nan' is not a valid float"),
    "fov 400": Case(["--set", "lidar.fov_deg=400"], "lidar.fov_deg = 400.0 is out of range"),
    "zero robots": Case(["--robots", "0"], "robots = 0 is out of range: must be an integer >= 1"),
    "negative robots via set": Case(["--set", "robots=-1"], "robots = -1 is out of range"),
    "fractional seed": Case(["--set", "seed=1.5"], "seed: '1.5' is not a valid int"),
    "strategy key out of range": Case(["--set", "min_cluster=0"],
                                      "nearest.min_cluster = 0 is out of range"),
    "cfe weight negative": Case(["--strategy", "cfe", "--set", "c_weight=-1"],
                                "cfe.c_weight = -1.0 is out of range"),
    "cfe bad choice": Case(["--strategy", "cfe", "--set", "cfe.cost_path=curvy"],
                           "cfe.cost_path = 'curvy' is out of range: must be one of 'straight', "
                           "'planned'"),
    "rrt zero rate": Case(["--strategy", "rrt", "--set", "rate=0"], "rrt.rate = 0.0 is out of range"),
    "controller choice": Case(["--set", "nav.controller=dwa"], "nav.controller = 'dwa' is out of range"),
    # rules between two keys
    "range_min above range_max": Case(["--set", "lidar.range_min=70"],
                                      "lidar.range_min = 70.0 and lidar.range_max = 60.0"),
    "lidar off the robot": Case(["--set", "lidar.offset_x=0.5"],
                                "need |lidar.offset_x| <= robot.radius"),
    "v_min above v_max": Case(["--set", "robot.v_min=0.4"], "need robot.v_min <= robot.v_max"),
    # unknown keys: "did you mean" over every section, with the full key
    "bare section key": Case(["--set", "goal_tolerance=0.3"],
                             "unknown parameter 'nearest.goal_tolerance' (did you mean "
                             "'nav.goal_tolerance'?)"),
    "key in the wrong section": Case(["--set", "lidar.goal_tolerance=1"],
                                     "unknown parameter 'lidar.goal_tolerance' (did you mean "
                                     "'nav.goal_tolerance'?)"),
    "another strategy's key": Case(["--set", "rrt.rate=5"],
                                   "'rrt.rate' is a parameter of strategy 'rrt'"),
    "unknown sensor": Case(["--set", "sim.sensor=radar"], "unknown sensor"),
    "set without value": Case(["--set", "nav.goal_tolerance"], "--set expects key=value"),
    "strategy typo": Case(["--strategy", "nerest"], "did you mean 'nearest'"),
    # starts
    "fewer poses than robots": Case(["--start", "0,0,0;-2,0,0", "--robots", "3"],
                                    "2 start poses given for a team of 3 robots"),
    "malformed pose": Case(["--start", "0,0,0;x,y"], "start poses: item 2"),
    "pose in a wall": Case(["--start", "100,100,0"], "start pose 1"),
    # maps
    "two-number origin": Case(["--world", "m.yaml"], "'origin' must be [x, y, yaw] (3 numbers",
                              _map("image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0]\n")),
    "wrong magic": Case(["--world", "m.yaml"], "is not a PGM/PNG image (starts with b'XX",
                        _map(GOOD_YAML, b"XX\n4 3\n255\n" + bytes(12))),
    "yaml given as image": Case(["--world", "m.yaml"], "is not a PGM/PNG image (starts with b'imag",
                                _map(GOOD_YAML.replace("m.pgm", "m.yaml"), None)),
    "truncated pgm": Case(["--world", "m.yaml"], "truncated or unreadable",
                          _map(GOOD_YAML, b"P5\n40 30\n255\n" + bytes(10))),
    "missing image": Case(["--world", "m.yaml"], "not found", _map(GOOD_YAML, None)),
    "zero resolution": Case(["--world", "m.yaml"], "'resolution' must be > 0",
                            _map(GOOD_YAML.replace("0.1", "0"))),
    "map yaml is a list": Case(["--world", "m.yaml"], "not a map_server YAML mapping",
                               _map("- 1\n- 2\n")),
    "map yaml broken": Case(["--world", "m.yaml"], "not valid YAML", _map("image: [unclosed\n")),
    "map is a folder": Case(["--world", "d.yaml"], "cannot be read",
                            lambda folder: (folder / "d.yaml").mkdir()),
    # scenario files and plugins
    "missing config": Case(["--config", "nowhere.yaml"], "scenario file not found"),
    "broken config": Case(["--config", "c.yaml"], "is not valid YAML",
                          _write("c.yaml", "nav: [unclosed\nsim: {\n")),
    "config out of range": Case(["--config", "c.yaml"], "sim.stop_at = 2.0 is out of range",
                                _write("c.yaml", "sim: {stop_at: 2.0}\n")),
    "config plugin missing": Case(["--config", "c.yaml"], "strategy plugin not found",
                                  _write("c.yaml", "plugins: [gone.py]\n")),
    "missing plugin": Case(["--plugin", "gone.py"], "strategy plugin not found: gone.py"),
    "plugin that raises": Case(["--plugin", "bad.py"], "failed to import: ZeroDivisionError",
                               _write("bad.py", "x = 1 / 0\n")),
    "plugin not python": Case(["--plugin", "notes.txt"], "is not a Python file",
                              _write("notes.txt", "hello\n")),
}


def _expect_one_error_line(result, needle: str) -> None:
    assert result.exit_code == 2, (result.exit_code, result.output)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ") and needle in lines[0], lines[0]
    assert "Traceback" not in result.output and result.exception is None or \
        isinstance(result.exception, SystemExit)


@pytest.mark.parametrize("case", RUN_CASES.values(), ids=RUN_CASES.keys())
def test_run_refuses_bad_input_before_the_first_step(case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # runs/ of the default folder would appear here
    if case.setup is not None:
        case.setup(tmp_path)
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["run", *QUICK, "--quiet", "--out", str(out), *case.args],
                                env=CLEAN_ENV)
    _expect_one_error_line(result, case.needle)
    assert result.stdout == ""
    assert not out.exists() and not (tmp_path / "runs").exists()


BATCH_CASES: dict[str, Case] = {
    "stop_at above one": Case(["--set", "sim.stop_at=1.5"], "sim.stop_at = 1.5 is out of range"),
    "zero beams": Case(["--set", "lidar.beams=0"], "lidar.beams = 0 is out of range"),
    "strategy key out of range": Case(["--set", "nearest.min_cluster=0"],
                                      "nearest.min_cluster = 0 is out of range"),
    "unknown strategy key": Case(["--set", "nearest.goal_tolerance=1"],
                                 "did you mean 'nav.goal_tolerance'"),
    "rule between keys": Case(["--set", "lidar.range_min=70"], "need lidar.range_min < lidar.range_max"),
    "negative seed": Case(["--seed", "-2"], "seed = -2 is out of range"),
    "broken map": Case(["--worlds", "m.yaml"], "'origin' must be [x, y, yaw]",
                       _map("image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0]\n")),
    "missing plugin": Case(["--plugin", "gone.py"], "strategy plugin not found"),
    "experiment plugin missing": Case(["--config", "e.yaml"], "strategy plugin not found",
                                      _write("e.yaml", "plugins: [gone.py]\n")),
}


@pytest.mark.parametrize("case", BATCH_CASES.values(), ids=BATCH_CASES.keys())
def test_batch_refuses_bad_input_before_any_run(case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if case.setup is not None:
        case.setup(tmp_path)
    out = tmp_path / "batch"
    args = ["batch", "--out", str(out), "--worlds", "warehouse", "--strategies", "nearest",
            "--runs", "1", "--workers", "1", "--set", "sim.max_time=5", *case.args]
    result = CliRunner().invoke(app, args, env=CLEAN_ENV)
    _expect_one_error_line(result, case.needle)
    assert not out.exists()


OTHER_CASES: dict[str, Case] = {
    "params of an unknown strategy": Case(["params", "cfee"], "did you mean 'cfe'"),
    "params, two strategies": Case(["params", "cfe", "--strategy", "rrt"], "two strategies given"),
    "check a missing file": Case(["check", "gone.py"], "strategy plugin not found"),
    "check a file that raises": Case(["check", "bad.py"], "failed to import: NameError",
                                     _write("bad.py", "undefined_name\n")),
    "check a file without strategies": Case(["check", "none.py"], "registers no strategy",
                                            _write("none.py", "x = 1\n")),
    "world-stats of a bad map": Case(["world-stats", "m.yaml"], "is not a PGM/PNG image",
                                     _map(GOOD_YAML, b"GIF87a" + bytes(10))),
}


@pytest.mark.parametrize("case", OTHER_CASES.values(), ids=OTHER_CASES.keys())
def test_other_commands_refuse_bad_input_in_one_line(case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if case.setup is not None:
        case.setup(tmp_path)
    result = CliRunner().invoke(app, case.args, env=CLEAN_ENV)
    _expect_one_error_line(result, case.needle)


@pytest.mark.parametrize(("args", "needle"), [
    (["--seed", "-1"], "error: seed = -1 is out of range: must be an integer >= 0"),
    (["--set", "lidar.beams=-5"], "error: lidar.beams = -5 is out of range: must be an integer >= 1"),
])
def test_a_real_process_refuses_bad_input(args, needle, tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "mrexplore.cli", "run", *QUICK, "--quiet",
                           "--out", str(out), *args], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip() == needle and done.stdout == ""
    assert not out.exists() and not (tmp_path / "runs").exists()
