"""Recording a run: the animation (GIF, MP4), the live view's refusal, and the ROS 2 MCAP log."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image, ImageSequence

from mrexplore.cli import app
from mrexplore.config import Scenario
from mrexplore.evaluation.record import MACHINE_DEPENDENT
from mrexplore.experiments.settings import apply_settings, check_scenario
from mrexplore.io.animation import (
    HEADER_PX,
    MIN_WIDTH,
    Animator,
    GifStream,
    display_problem,
    frame_size,
    open_video,
)
from mrexplore.io.mcaplog import McapLog, topics
from mrexplore.io.outfile import PendingFile
from mrexplore.sim.loop import Simulation

QUICK = ["--world", "warehouse", "--strategy", "nearest", "--max-time", "30"]
runner = CliRunner()


def quick_scenario() -> Scenario:
    # exact timing: the test counts map publications every 2 s from t = 0
    return check_scenario(apply_settings(Scenario(strategy="nearest"),
                                         {"world": "warehouse", "sim.max_time": 30,
                                          "timing.vary": False}))


def expected_frames(end: float, fps: float, speedup: float) -> int:
    """Frames at every multiple of speedup / fps up to ``end``, plus the final state."""
    period = speedup / fps
    on_frame = abs(end / period - round(end / period)) < 1e-9
    return math.floor(end / period + 1e-9) + 1 + (0 if on_frame else 1)


def test_animate_writes_a_gif_whose_frame_count_and_size_follow_the_options(tmp_path):
    gif = tmp_path / "run.gif"
    result = runner.invoke(app, ["run", *QUICK, "--json", "--out", str(tmp_path / "r"),
                                 "--animate", str(gif), "--fps", "4", "--speedup", "3",
                                 "--frame-scale", "1"])
    assert result.exit_code == 0, result.output
    end = json.loads(result.stdout)["sim_time_s"]
    spec = Simulation(quick_scenario()).spec
    with Image.open(gif) as image:
        width = max(spec.cols, MIN_WIDTH)
        height = HEADER_PX + spec.rows
        assert image.size == (width + width % 2, height + height % 2)
        assert image.n_frames == expected_frames(end, 4.0, 3.0)
        assert image.info["duration"] == 250  # [ms] 1 / fps
        frames = [frame.convert("RGB") for frame in ImageSequence.all_frames(image)]
        first, last = frames[0], frames[-1]
    assert first.tobytes() != last.tobytes()  # the map grew
    assert not list(tmp_path.glob(".run.gif.tmp-*"))


def _comparable(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k not in MACHINE_DEPENDENT and k != "wall_time_s"}


def test_recording_leaves_the_run_unchanged_and_the_mcap_log_reads_back(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    plain = Simulation(quick_scenario()).run()
    sim = Simulation(quick_scenario())
    files = [PendingFile(tmp_path / "run.gif"), PendingFile(tmp_path / "run.mp4")]
    size = frame_size(sim.spec, 1)
    animator = Animator(sim, 5.0, 10.0, 1, [open_video(f.path, f.temp, 5.0, size) for f in files], files)
    log = McapLog(sim, PendingFile(tmp_path / "run.mcap"))
    sim.observers += [animator, log]
    recorded = sim.run()
    animator.finish(sim)
    log.finish()
    assert _comparable(recorded.metrics) == _comparable(plain.metrics)

    end, dt = recorded.metrics["sim_time_s"], sim.dt
    steps = round(end / dt) + 1
    with open(tmp_path / "run.mcap", "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        types = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        counts = {summary.channels[k].topic: v for k, v in summary.statistics.channel_message_counts.items()}
        last = {}
        for _, channel, message, decoded in reader.iter_decoded_messages(
                topics=["/merged_map", "/robot_1/map"]):
            last[channel.topic] = (message.log_time, decoded)
    for i in (1, 2, 3):
        names = topics(i)
        assert types[names["map"]] == "nav_msgs/OccupancyGrid"
        assert types[names["scan"]] == "sensor_msgs/LaserScan"
        assert types[names["plan"]] == "nav_msgs/Path"
        assert types[names["goal"]] == "geometry_msgs/PoseStamped"
        assert types[names["status"]] == "actionlib_msgs/GoalStatusArray"
        assert counts[names["map"]] == math.floor(end / 2.0 + 1e-9) + 1  # every 2 s, from 0
        assert 0 < counts[names["scan"]] <= steps
    assert types["/tf"] == "tf2_msgs/TFMessage" and counts["/tf"] == steps
    assert types["/merged_map"] == "nav_msgs/OccupancyGrid"
    assert counts["/merged_map"] == math.floor(end * 2.0 + 1e-9) + 1  # 2 Hz, from 0
    stamp, grid = last["/merged_map"]
    assert stamp == round(math.floor(end * 2.0 + 1e-9) / 2.0 * 1e9)  # the last merge, in sim time
    merged = np.asarray(grid.data, dtype=np.int8).reshape(grid.info.height, grid.info.width)
    assert np.array_equal(merged, recorded.merged)
    assert (grid.info.origin.position.x, grid.info.origin.position.y) == pytest.approx(
        (recorded.merged_spec.origin_x, recorded.merged_spec.origin_y))
    robot_1 = last["/robot_1/map"][1]
    assert np.array_equal(np.asarray(robot_1.data, dtype=np.int8).reshape(robot_1.info.height, -1),
                          recorded.robot_maps[0])

    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(tmp_path / "run.mp4"))
    meta = next(reader)
    reader.close()  # its pipes are closed only when closed before the end
    assert tuple(meta["size"]) == size
    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(tmp_path / "run.mp4"))
    assert frames == animator.frames == expected_frames(end, 5.0, 10.0)


def test_gif_stream_keeps_the_drawn_colours(tmp_path):
    colours = [(255, 255, 255), (0, 0, 0), (214, 39, 40), (255, 196, 0)]
    gif = GifStream(tmp_path / "c.gif", 10.0)
    for colour in colours:
        gif.write(Image.new("RGB", (8, 6), colour))
    gif.close()
    with Image.open(tmp_path / "c.gif") as image:
        seen = [frame.convert("RGB").getpixel((3, 3)) for frame in ImageSequence.all_frames(image)]
    assert seen == colours


def test_an_aborted_recording_leaves_no_file_and_keeps_the_old_one(tmp_path):
    target = tmp_path / "old.gif"
    target.write_bytes(b"mine")
    sim = Simulation(quick_scenario())
    file = PendingFile(target)
    animator = Animator(sim, 10.0, 10.0, 1, [open_video(target, file.temp, 10.0, frame_size(sim.spec, 1))],
                        [file])
    animator(sim, 0.0)
    animator.abort()
    assert target.read_bytes() == b"mine"
    assert [p.name for p in tmp_path.iterdir()] == ["old.gif"]


@pytest.mark.parametrize(("args", "needle"), [
    (["--view"], "--view needs a display"),
    (["--fps", "5"], "--fps sets the animation"),
    (["--animate", "{tmp}/a.avi"], "must end in .gif or .mp4"),
    (["--animate", "{tmp}/a.gif", "--fps", "0"], "--fps must be > 0"),
    (["--animate", "{tmp}/a.gif", "--speedup", "-1"], "--speedup must be > 0"),
    (["--animate", "{tmp}/nowhere/a.gif"], "does not exist"),
    (["--animate", "{tmp}/taken.gif"], "exists; pass --replace"),
    (["--mcap", "{tmp}/a.bag"], "must end in .mcap"),
])
def test_bad_recording_options_are_one_line_before_the_run(tmp_path, args, needle):
    (tmp_path / "taken.gif").write_bytes(b"mine")
    args = [a.format(tmp=tmp_path) for a in args]
    result = runner.invoke(app, ["run", *QUICK, "--quiet", "--out", str(tmp_path / "r"), *args],
                           env={"DISPLAY": None, "WAYLAND_DISPLAY": None})
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and needle in lines[0], result.output
    assert not (tmp_path / "r").exists()
    assert (tmp_path / "taken.gif").read_bytes() == b"mine"


def test_mp4_without_imageio_ffmpeg_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "imageio_ffmpeg", None)
    result = runner.invoke(app, ["run", *QUICK, "--quiet", "--out", str(tmp_path / "r"),
                                 "--animate", str(tmp_path / "a.mp4")])
    assert result.exit_code == 2
    assert "pip install 'mrexplore[viz]'" in result.output


def test_display_problem_sees_no_display():
    if __import__("sys").platform in ("darwin", "win32"):
        pytest.skip("no DISPLAY variable there")
    assert "DISPLAY" in (display_problem({}) or "")
