"""Output folders and exit codes: a catalogue of bad outputs, each refused before the run with one
line and exit 2, nothing on disk lost; replacement and leftovers of killed writers; exit 3 and 4."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from mrexplore.cli import app
from mrexplore.config import Scenario, SimConfig
from mrexplore.io import atomic
from mrexplore.io.atomic import MARK_FILE, TEMP_MARK, atomic_dir, remove_stale_temps
from mrexplore.io.runfolder import is_run_folder, run_folder_name

QUICK = ["--world", "warehouse", "--strategy", "nearest", "--max-time", "20"]
RAISING_PLUGIN = (
    "import dataclasses\n"
    "from mrexplore.params import param\n"
    "from mrexplore.strategies import StrategySpec, register\n"
    "@dataclasses.dataclass(frozen=True)\n"
    "class P:\n"
    "    rate_hz: float = param(1.0, 'rate')\n"
    "class Boom:\n"
    "    def __init__(self, params):\n"
    "        self.rate_hz = params.rate_hz\n"
    "    def reset(self, team, rng):\n"
    "        pass\n"
    "    def decide(self, obs):\n"
    "        raise RuntimeError('kaboom')\n"
    "register(StrategySpec('boom', 'raises at once', P, Boom))\n")


def invoke(*args: str | Path):
    return CliRunner().invoke(app, [str(a) for a in args])


def tree(root: Path) -> dict[str, bytes | None]:
    """Everything under ``root``: relative path -> bytes (None for a folder)."""
    return {str(p.relative_to(root)): (None if p.is_dir() else p.read_bytes())
            for p in sorted(root.rglob("*"))}


def assert_one_error_line(result, needle: str) -> None:
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), result.output
    assert needle in lines[0] and "Traceback" not in result.output


@pytest.fixture
def no_run(monkeypatch):
    """The refusals come before the first step: a simulation that starts fails the test."""
    from mrexplore.sim.loop import Simulation

    def refuse(self, *args, **kwargs):
        raise AssertionError("the run started although its output was refused")

    monkeypatch.setattr(Simulation, "run", refuse)


@pytest.fixture
def thesis(tmp_path) -> Path:
    """A folder of the user's: thesis.tex and data/ (the issue's wiped folder)."""
    folder = tmp_path / "thesis"
    (folder / "data").mkdir(parents=True)
    (folder / "thesis.tex").write_text("\\documentclass{book}\n")
    (folder / "data" / "table.csv").write_text("a,b\n1,2\n")
    return folder


@pytest.fixture
def read_only(tmp_path):
    """A read-only folder (given back its write bit afterwards, so that pytest can clean up)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    yield folder
    folder.chmod(0o755)


# --------------------------------------------------------------------------------------------------
# The catalogue: refused before the first step, exit 2, one line, nothing lost


def test_an_existing_folder_that_is_not_ours_is_refused_untouched(thesis, no_run):
    before = tree(thesis)
    for extra in ([], ["--replace"]):
        result = invoke("run", *QUICK, "--quiet", "--out", thesis, *extra)
        assert_one_error_line(result, "not a run folder of mrexplore")
        assert tree(thesis) == before


def test_an_earlier_run_needs_replace(tmp_path, monkeypatch):
    from mrexplore.sim.loop import Simulation

    out = tmp_path / "r"
    assert invoke("run", *QUICK, "--quiet", "--out", out).exit_code == 0
    before = tree(out)
    monkeypatch.setattr(Simulation, "run", None)  # refused before the run
    result = invoke("run", *QUICK, "--quiet", "--max-time", "10", "--out", out)
    assert_one_error_line(result, "pass --replace")
    assert "choose another --out" in result.output
    assert tree(out) == before


@pytest.mark.parametrize("case", ["file", "below a file", "dot", "dotdot", "cwd absolute",
                                  "ancestor of cwd"])
def test_impossible_output_paths(case, tmp_path, monkeypatch, no_run):
    here = tmp_path / "a" / "b"
    here.mkdir(parents=True)
    monkeypatch.chdir(here)
    paper = here / "paper.txt"
    paper.write_text("mine")
    out, needle = {
        "file": (paper, "is a file"),
        "below a file": (paper / "run", "which is a file"),
        "dot": (Path("."), "current folder or one of its parents"),
        "dotdot": (Path(".."), "current folder or one of its parents"),
        "cwd absolute": (here, "current folder or one of its parents"),
        "ancestor of cwd": (tmp_path, "current folder or one of its parents"),
    }[case]
    before = tree(tmp_path)
    assert_one_error_line(invoke("run", *QUICK, "--quiet", "--out", out), needle)
    assert tree(tmp_path) == before


def test_a_read_only_folder_is_refused(read_only, no_run):
    assert_one_error_line(invoke("run", *QUICK, "--quiet", "--out", read_only), "read-only")
    assert_one_error_line(invoke("run", *QUICK, "--quiet", "--out", read_only / "run"),
                          "read-only")
    assert list(read_only.iterdir()) == []


def test_a_folder_where_nothing_can_be_made_is_refused(tmp_path, monkeypatch, no_run):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(atomic.tempfile, "mkdtemp", refuse)
    result = invoke("run", *QUICK, "--quiet", "--out", tmp_path / "r")
    assert_one_error_line(result, "Permission denied")
    assert list(tmp_path.iterdir()) == []


def test_a_real_folder_where_even_root_cannot_write_is_refused(no_run):
    """/sys refuses mkdir even to root: the probe, not a permission bit, finds it."""
    if not Path("/sys").is_dir():
        pytest.skip("no /sys folder on this machine (Linux has one): the folder even root cannot write")
    result = invoke("run", *QUICK, "--quiet", "--out", "/sys/mrexplore-test-run")
    assert_one_error_line(result, "/sys")


def test_the_debug_folder_is_checked_too(tmp_path, no_run):
    paper = tmp_path / "paper.txt"
    paper.write_text("mine")
    result = invoke("run", *QUICK, "--quiet", "--out", tmp_path / "r", "--debug", paper)
    assert_one_error_line(result, "--debug")
    assert paper.read_text() == "mine" and not (tmp_path / "r").exists()


@pytest.mark.parametrize(("args", "needle"), [
    (["--workers", "0"], "--workers must be at least 1, got 0"),
    (["--workers", "-2"], "--workers must be at least 1, got -2"),
])
def test_batch_worker_count_is_checked(args, needle, tmp_path):
    result = invoke("batch", "--worlds", "warehouse", "--strategies", "nearest", "--runs", "1",
                    "--out", tmp_path / "b", *args)
    assert_one_error_line(result, needle)
    assert not (tmp_path / "b").exists()


@pytest.mark.parametrize("case", ["file", "below a file", "dot", "not a batch folder", "read-only"])
def test_batch_output_is_checked_before_any_run(case, tmp_path, monkeypatch, read_only):
    monkeypatch.chdir(tmp_path)
    paper = tmp_path / "paper.txt"
    paper.write_text("mine")
    mine = tmp_path / "mine"
    (mine / "runs").mkdir(parents=True)
    (mine / "results.csv").write_text("my,own\n")
    out, needle = {
        "file": (paper, "is a file"),
        "below a file": (paper / "b", "which is a file"),
        "dot": (Path("."), "current folder"),
        "not a batch folder": (mine, "no batch folder of mrexplore"),
        "read-only": (read_only, "read-only"),
    }[case]
    before = tree(tmp_path)
    result = invoke("batch", "--worlds", "warehouse", "--strategies", "nearest", "--runs", "1",
                    "--workers", "1", "--set", "sim.max_time=5", "--out", out)
    assert_one_error_line(result, needle)
    assert tree(tmp_path) == before


# --------------------------------------------------------------------------------------------------
# Names, replacement, leftovers


def test_default_names_carry_a_digest_of_what_differs():
    plain = Scenario(world="office", start="near", strategy="cfe", seed=1)
    assert run_folder_name(plain) == "office_near_cfe_1"
    assert run_folder_name(Scenario(strategy="cfe", seed=4, world="maze")) == "maze_near_cfe_4"
    changed = Scenario(strategy="cfe", sim=SimConfig(max_time=20.0))
    other = Scenario(strategy="cfe", sim=SimConfig(max_time=30.0))
    name = run_folder_name(changed)
    assert name.startswith("office_near_cfe_1_") and len(name) == len("office_near_cfe_1_") + 6
    assert run_folder_name(Scenario(strategy="cfe", sim=SimConfig(max_time=20.0))) == name
    assert run_folder_name(other) != name
    assert run_folder_name(Scenario(strategy="cfe", robots=4)) != "office_near_cfe_1"
    # the digest ignores what the name shows: seed and world change only their own part
    assert run_folder_name(Scenario(strategy="cfe", seed=2, sim=SimConfig(max_time=20.0))) == \
        name.replace("_1_", "_2_")
    starts = ("0,0,0;0,-1,0;0,1,0", "0,0,0;0,-1,0;0,1.5,0")
    custom = {run_folder_name(Scenario(strategy="cfe", start=s)) for s in starts}
    assert len(custom) == 2 and all(n.startswith("office_custom_cfe_1_") for n in custom)
    assert run_folder_name(Scenario(run_name="mine", sim=SimConfig(max_time=5.0))) == "mine"


def test_set_and_option_give_the_same_name_and_plain_runs_the_plain_one(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    base = ["--world", "warehouse", "--strategy", "nearest", "--quiet"]
    assert invoke("run", *base, "--max-time", "20").exit_code == 0
    assert invoke("run", *base, "--set", "sim.max_time=20").exit_code == 2  # same run: exists
    assert invoke("run", *base, "--set", "sim.max_time=10").exit_code == 0
    names = sorted(p.name for p in (tmp_path / "runs").iterdir())
    assert len(names) == 2 and all(n.startswith("warehouse_near_nearest_1_") for n in names)
    for name in names:
        assert is_run_folder(tmp_path / "runs" / name)
        assert (tmp_path / "runs" / name / MARK_FILE).read_text().startswith("mrexplore ")


def test_replace_writes_the_new_run_and_leaves_no_temporary_folder(tmp_path):
    out = tmp_path / "r"
    assert invoke("run", *QUICK, "--quiet", "--out", out).exit_code == 0
    result = invoke("run", *QUICK, "--quiet", "--max-time", "10", "--replace", "--out", out)
    assert result.exit_code == 0, result.output
    assert json.loads((out / "metrics.json").read_text())["sim_time_s"] == pytest.approx(10.0)
    assert [p.name for p in tmp_path.iterdir()] == ["r"]


@pytest.mark.parametrize("exchange", [True, False], ids=["exchange", "rename-aside"])
def test_atomic_replacement_keeps_one_complete_folder(exchange, tmp_path, monkeypatch):
    if not exchange:
        monkeypatch.setattr(atomic, "_exchange", lambda a, b: False)
    final = tmp_path / "run"
    with atomic_dir(final, mark=True) as temp:
        (temp / "metrics.json").write_text("old")
    with pytest.raises(RuntimeError), atomic_dir(final, replace=True, mark=True) as temp:
        (temp / "metrics.json").write_text("half")
        raise RuntimeError("killed while writing")
    assert (final / "metrics.json").read_text() == "old"
    with atomic_dir(final, replace=True, mark=True) as temp:
        (temp / "metrics.json").write_text("new")
    assert (final / "metrics.json").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def _leftover(parent: Path, target: str, pid: int, *, marked: bool, old: bool = False) -> Path:
    folder = parent / f".{target}{TEMP_MARK}{pid}-0123abcd{'.old' if old else ''}"
    folder.mkdir(parents=True)
    (folder / "trace.csv").write_text("t\n")
    if marked:
        (folder / MARK_FILE).write_text("mrexplore 0\n")
    return folder


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_leftovers_of_killed_writers_are_removed_and_reported(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runs = tmp_path / "runs"
    dead = _dead_pid()
    stale = _leftover(runs, "warehouse_near_nearest_1", dead, marked=True)
    foreign = _leftover(runs, "notes", dead, marked=False)  # not ours: kept
    live = _leftover(runs, "other", os.getpid(), marked=True)  # its writer runs: kept
    result = CliRunner().invoke(app, ["run", *QUICK, "--out", str(runs / "r")],
                                env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert f"removed 1 leftover temporary folder(s) in {runs}" in result.stderr
    assert not stale.exists() and foreign.exists() and live.exists()


def test_an_old_folder_renamed_aside_is_restored(tmp_path):
    dead = _dead_pid()
    aside = _leftover(tmp_path, "run", dead, marked=True, old=True)
    newer = _leftover(tmp_path, "run", dead, marked=True)
    assert remove_stale_temps(tmp_path) == 1  # the half-installed new one
    assert (tmp_path / "run" / "trace.csv").is_file() and not aside.exists()
    assert not newer.exists()


# --------------------------------------------------------------------------------------------------
# Exit codes


def test_a_run_that_ends_in_error_exits_3_and_still_writes_its_folder(tmp_path):
    plugin = tmp_path / "boom.py"
    plugin.write_text(RAISING_PLUGIN)
    out = tmp_path / "r"
    result = invoke("run", "--plugin", plugin, "--strategy", "boom", "--world", "warehouse",
                    "--max-time", "20", "--quiet", "--out", out)
    assert result.exit_code == 3, result.output
    assert result.output.strip() == ("error: run ended in error: strategy 'boom' raised "
                                     "RuntimeError: kaboom")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["stop_reason"] == "error" and "kaboom" in metrics["error"]
    assert "kaboom" in (out / "error.txt").read_text()


def test_a_batch_whose_runs_all_fail_exits_4_and_says_how_many(tmp_path):
    plugin = tmp_path / "boom.py"
    plugin.write_text(RAISING_PLUGIN)
    cmd = [sys.executable, "-m", "mrexplore.cli", "batch", "--worlds", "warehouse",
           "--strategies", "boom", "--runs", "2", "--workers", "2", "--set", "sim.max_time=5",
           "--out", str(tmp_path / "b")]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "MREXPLORE_PLUGINS": str(plugin)})
    assert done.returncode == 4, done.stderr
    assert "error: 2 of 2 runs failed; see" in done.stderr and "error.txt" in done.stderr
    assert "Traceback" not in done.stderr
    for run in (1, 2):
        assert "kaboom" in (tmp_path / f"b/runs/n3/warehouse_near_boom_{run}/error.txt").read_text()


# --------------------------------------------------------------------------------------------------
# The batch library


def test_run_batch_refuses_a_worker_count_below_one(tmp_path):
    from mrexplore.errors import InputError
    from mrexplore.experiments import ExperimentPlan, run_batch

    plan = ExperimentPlan(worlds=("warehouse",), strategies=("nearest",), runs=1)
    with pytest.raises(InputError, match="--workers must be at least 1, got 0"):
        run_batch(plan, tmp_path / "b", workers=0)
    assert not (tmp_path / "b").exists()


def test_a_foreign_folder_in_a_runs_place_is_left_untouched(tmp_path, thesis):
    from mrexplore.experiments import ExperimentPlan, run_batch
    from mrexplore.io.records import read_results_csv

    plan = ExperimentPlan(worlds=("warehouse",), strategies=("nearest",), runs=2,
                          settings={"sim.max_time": 5})
    run_batch(plan, tmp_path / "b")
    place = tmp_path / "b/runs/n3/warehouse_near_nearest_1"
    shutil.rmtree(place)
    thesis.rename(place)
    before = tree(place)
    summary = run_batch(plan, tmp_path / "b")
    assert (summary.skipped, summary.ran, summary.failed) == (1, 1, 1)
    assert tree(place) == before
    rows = read_results_csv(tmp_path / "b/results.csv")
    assert [row["seed"] for row in rows] == [2]  # the foreign folder is no result
