"""Videos, plots, the demo and the validation, headless (MUJOCO_GL=egl set here)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import re

import numpy as np
import pytest
from PIL import Image

from pendsim import output, plots, scenarios
from pendsim.cli import main
from pendsim.render import read_video
from tests.conftest import cli_error

pytestmark = pytest.mark.render


def _decode(path):
    return read_video(path)


@pytest.fixture(scope="module")
def unam_video(tmp_path_factory):
    directory = tmp_path_factory.mktemp("unam")
    status = main(
        [
            "run",
            "unam_double_pendulum",
            "--scenario",
            "balance",
            "--out",
            str(directory),
            "--duration",
            "1.0",
            "--fps",
            "20",
            "--size",
            "320x240",
        ]
    )
    assert status == 0
    return directory


def test_video_decodes_with_the_frames_and_size_asked_for(unam_video):
    meta, frames = _decode(unam_video / "video.mp4")
    assert meta["codec"] == "h264"
    assert meta["pix_fmt"] == "yuv420p"  # what browsers play
    assert abs(len(frames) - 1.0 * 20) <= 1  # duration × fps, ± 1
    assert frames.shape[1:] == (240, 320, 3)
    assert frames[0].std() > 10, "the first frame is not blank"
    # the pendulum moves during the catch: consecutive frames differ
    moving = [np.abs(frames[i + 1].astype(int) - frames[i]).mean() for i in range(5)]
    assert min(moving) > 0.05  # grey levels; identical frames give exactly 0


def test_plot_is_a_real_figure(unam_video):
    image = Image.open(unam_video / "plot.png")
    assert image.size == (
        int(plots.FIGURE_SIZE[0] * plots.DPI),
        int(plots.FIGURE_SIZE[1] * plots.DPI),
    )
    pixels = np.asarray(image.convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 10  # not a single colour


def test_run_without_video_or_plot_writes_only_the_csv(tmp_path):
    assert (
        main(
            [
                "run",
                "cartpole",
                "--scenario",
                "kalman",
                "--out",
                str(tmp_path),
                "--duration",
                "0.1",
                "--no-video",
                "--no-plot",
            ]
        )
        == 0
    )
    assert sorted(os.listdir(tmp_path)) == ["trajectory.csv"]


def test_fixed_camera_renders(tmp_path):
    result = scenarios.run_scenario("double_cartpole", "balance", duration=0.2)
    written = output.write_run(
        result, tmp_path, plot=False, fps=10, size=(160, 120), camera="fixed"
    )
    _, frames = _decode(written["video"])
    assert frames.shape[1:] == (120, 160, 3)


@pytest.mark.slow
def test_demo_on_a_short_duration_writes_every_file(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--duration", "0.3"]) == 0
    out = capsys.readouterr().out
    for system, name in (
        ("cartpole", "swingup"),
        ("unam_double_pendulum", "balance"),
        ("double_cartpole", "balance"),
    ):
        directory = tmp_path / system / name
        assert sorted(os.listdir(directory)) == ["plot.png", "trajectory.csv", "video.mp4"]
        assert system in out


def test_validate_prints_a_period_table(tmp_path, capsys):
    assert (
        main(["validate", "unam_double_pendulum", "--out", str(tmp_path), "--duration", "4"]) == 0
    )
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if "periods [" in line]
    assert len(rows) == 2  # θ1 and θ2
    periods = [float(v) for v in re.search(r"periods \[([^\]]*)\]", rows[0]).group(1).split(",")]
    # small swings of the coupled pendulum: about 2π·sqrt(l/g) for l ≈ 0.2 m, i.e. ~1 s
    assert all(0.5 < p < 2.0 for p in periods)
    assert (tmp_path / "free_response.png").is_file()


def test_validate_overlays_a_measured_recording(tmp_path, capsys):
    # A "recording" made from the model itself, rounded to the rig's 0.3° encoder counts:
    # the two period tables must then agree to about one sample.
    from pendsim.validation import simulated_free_response

    t, angles = simulated_free_response(duration=3.5)
    step = np.radians(0.3)
    recording = tmp_path / "rig.csv"
    table = np.column_stack(
        [t, step * np.round(angles["theta1"] / step), step * np.round(angles["theta2"] / step)]
    )
    np.savetxt(recording, table, delimiter=",", header="time,theta1,theta2", comments="")
    assert (
        main(
            [
                "validate",
                "unam_double_pendulum",
                "--measured",
                str(recording),
                "--out",
                str(tmp_path / "plots"),
                "--duration",
                "3.5",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    tables = {}
    for line in out.splitlines():
        match = re.match(
            r"\s+(MuJoCo|measured)\s+(theta\d)\s+crests at .* periods \[(.*)\] s", line
        )
        if match:
            tables[(match.group(1), match.group(2))] = [float(v) for v in match.group(3).split(",")]
    for name in ("theta1",):
        np.testing.assert_allclose(
            tables[("measured", name)], tables[("MuJoCo", name)], atol=0.011
        )  # two 5 ms samples


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "nope", "--scenario", "balance"], r"invalid choice: 'nope'"),
        (["run", "cartpole", "--scenario", "spin"], r"unknown scenario 'spin'"),
        (
            ["run", "cartpole", "--scenario", "kalman", "--camera", "drone"],
            r"unknown camera 'drone'; expected one of: fixed, track",
        ),
        (
            ["run", "cartpole", "--scenario", "kalman", "--param", "mass=1"],
            r"unknown parameter 'mass'",
        ),
        (
            ["run", "cartpole", "--scenario", "kalman", "--param", "m=-1"],
            r"parameter m must be > 0",
        ),
        (
            ["run", "cartpole", "--scenario", "kalman", "--duration", "-2"],
            r"--duration must be a positive number",
        ),
        (
            ["run", "cartpole", "--scenario", "kalman", "--size", "big"],
            r"--size must look like WIDTHxHEIGHT",
        ),
        (
            ["run", "cartpole", "--scenario", "kalman", "--size", "641x480"],
            r"size must be two positive even numbers",
        ),
        (["run", "cartpole", "--scenario", "kalman", "--fps", "0"], r"--fps must be a positive"),
        (["demo", "--duration", "-1"], r"--duration must be a positive number"),
        (["validate", "cartpole"], r"validate supports unam_double_pendulum only"),
        (["validate", "unam_double_pendulum", "--param", "b1=nan"], r"parameter b1 must be finite"),
        (
            ["validate", "unam_double_pendulum", "--measured", "/no/such.csv"],
            r"--measured '/no/such.csv' cannot be read",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    tmp_path, capsys, monkeypatch, argv, message
):
    monkeypatch.chdir(tmp_path)  # default --out directories would land here
    line = cli_error(capsys, argv)
    assert re.search(message, line), line
    assert not any(p.is_file() for p in tmp_path.rglob("*")), "nothing written"


def test_unwritable_out_is_refused_before_simulating(capsys):
    assert main(["run", "cartpole", "--scenario", "swingup", "--out", "/proc/pendsim"]) == 2
    assert "cannot be written" in capsys.readouterr().err


def test_an_interrupted_write_leaves_no_half_file(tmp_path):
    target = tmp_path / "video.mp4"

    class Interrupted(Exception):
        pass

    def interrupted_write():
        with output.atomic_path(target) as temporary:
            temporary.write_bytes(b"half a video")
            raise Interrupted

    with pytest.raises(Interrupted):
        interrupted_write()
    assert list(tmp_path.iterdir()) == []


def test_no_opengl_is_one_line_not_a_traceback(tmp_path, capsys, monkeypatch):
    from pendsim import render

    def unavailable(*_args, **_kwargs):
        raise render.RenderingError("offscreen rendering failed (test)")

    monkeypatch.setattr(render, "_renderer", unavailable)
    status = main(
        [
            "run",
            "cartpole",
            "--scenario",
            "kalman",
            "--out",
            str(tmp_path),
            "--duration",
            "0.05",
            "--no-plot",
        ]
    )
    assert status == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["pendsim run: error: offscreen rendering failed (test)"]
    assert not (tmp_path / "video.mp4").exists()
