"""Videos, plots, the demo and the validation, headless (pendsim sets MUJOCO_GL=egl)."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
from PIL import Image

from pendsim import output, plots, rigs, scenarios
from pendsim.cli import main
from pendsim.files import atomic_path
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


@pytest.mark.slow  # the module's video is rendered for it (about 1.5 s)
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
    # every rig's headline is its swing-up from hanging
    assert {s: m.demo for s, m in rigs.RIGS.items()} == dict.fromkeys(rigs.RIGS, "swingup")
    for system, module in rigs.RIGS.items():
        name = module.demo
        directory = tmp_path / system / name
        assert sorted(os.listdir(directory)) == ["plot.png", "trajectory.csv", "video.mp4"]
        assert system in out


def _period_tables(out: str) -> dict[tuple[str, str], list[float]]:
    tables = {}
    for line in out.splitlines():
        match = re.match(
            r"\s+(MuJoCo|measured)\s+(theta\d?)\s+crests at .* periods \[(.*)\] s", line
        )
        if match:
            tables[(match.group(1), match.group(2))] = [float(v) for v in match.group(3).split(",")]
    return tables


SAMPLE = 0.005  # s: the recording's and the model's sample period


def test_validate_reads_a_recording_of_another_rig_right(tmp_path, capsys):
    # A "rig" that is not the model: link 2 10 % longer and 50 % more friction on link 1,
    # recorded through 0.3° encoders with 0.3 mrad of noise. validate must report that rig's
    # periods (both links) as its own clean simulation has them, and the model's as an
    # independent integration of the analytic twin has them.
    from scipy.integrate import solve_ivp

    from pendsim import rigs
    from pendsim.validation import crests, simulated_free_response

    rig = rigs.get("unam_double_pendulum")
    other = rig.Params().replace(l2=0.173 * 1.1, b1=0.003)
    t, clean = simulated_free_response(rig, other, duration=3.5)
    rng = np.random.default_rng(0)
    step = np.radians(0.3)
    recorded = {
        k: step * np.round(v / step) + 3e-4 * rng.standard_normal(v.shape) for k, v in clean.items()
    }
    recording = tmp_path / "rig.csv"
    table = np.column_stack([t, recorded["theta1"], recorded["theta2"]])
    np.savetxt(recording, table, delimiter=",", header="time,theta1,theta2", comments="")
    argv = ["validate", "unam_double_pendulum", "--measured", str(recording)]
    assert main([*argv, "--out", str(tmp_path / "plots"), "--duration", "3.5"]) == 0
    tables = _period_tables(capsys.readouterr().out)

    analytic = rig.analytic_model()
    reference = solve_ivp(
        lambda _t, x: analytic.f(x, 0.0),
        (0.0, 3.5),
        [np.radians(30.0), 0.0, 0.0, 0.0],
        method="DOP853",
        rtol=1e-10,
        atol=1e-10,
        t_eval=t,
    )
    for index, name in ((0, "theta1"), (2, "theta2")):
        truth = crests(t, clean[name])
        # Rounded to counts, a crest is flat for ±√(step/|θ̈|) (19–36 ms here); the parabola
        # fit must find it well inside that: half of it, per crest, or the print's 1 ms.
        curvature = np.abs(np.gradient(np.gradient(clean[name], t), t))
        plateau = np.sqrt(step / curvature[np.searchsorted(t, truth.times)])
        tolerance = (plateau[1:] + plateau[:-1]) / 2 + 1e-3
        measured = np.array(tables[("measured", name)])
        assert np.all(np.abs(measured - truth.periods) <= tolerance), (measured, truth.periods)
        model = crests(t, reference.y[index]).periods
        np.testing.assert_allclose(tables[("MuJoCo", name)], model, atol=SAMPLE)
    # and the two rigs differ by more than that: the overlay is not the model twice
    gap = np.abs(np.subtract(tables[("measured", "theta1")][:3], tables[("MuJoCo", "theta1")][:3]))
    assert gap.max() > 4 * SAMPLE
    assert (tmp_path / "plots" / "free_response.png").is_file()


def test_a_cart_rigs_free_response_is_its_pendulum_swinging_with_the_cart_held(tmp_path, capsys):
    # The cart-pole's pendulum released 30° from hanging with the cart clamped is a simple
    # point-mass pendulum: its exact period is 4·√(l/g)·K(sin²(θ0/2)) (the complete elliptic
    # integral). Crest to crest on 1 ms samples refined by a parabola, MuJoCo's periods must
    # be that within a sample; the cart must not move (held by a 2 ms constraint: < 0.1 mm).
    from scipy.special import ellipk

    from pendsim import rigs
    from pendsim.validation import crests, simulated_free_response

    rig = rigs.get("cartpole")
    p = rig.Params()
    exact = 4 * np.sqrt(p.l / p.g) * ellipk(np.sin(np.radians(30.0) / 2) ** 2)
    t, angles = simulated_free_response(rig, duration=4.0)
    found = crests(t, angles["theta"])
    assert len(found.periods) >= 1
    np.testing.assert_allclose(found.periods, exact, atol=rig.control_period)
    assert main(["validate", "cartpole", "--out", str(tmp_path), "--duration", "4"]) == 0
    printed = capsys.readouterr().out
    assert "the pendulum released from rest 30° from hanging, the cart held" in printed
    tables = _period_tables(printed)
    np.testing.assert_allclose(tables[("MuJoCo", "theta")], found.periods, atol=1e-3)
    # a recording of the encoders (the hinge's, relative = absolute on this rig) reads back
    recording = tmp_path / "rig.csv"
    np.savetxt(
        recording,
        np.column_stack([t, angles["theta"]]),
        delimiter=",",
        header="time,hinge_encoder",
        comments="",
    )
    from pendsim.validation import read_measured

    _, back = read_measured(rig, recording)
    np.testing.assert_allclose(back["theta"], angles["theta"], rtol=1e-12)


def test_a_rig_with_no_free_response_is_refused_naming_those_with_one():
    import dataclasses

    from pendsim import rigs
    from pendsim.errors import InputError
    from pendsim.validation import free_response

    bare = dataclasses.replace(rigs.get("cartpole"), free_response=None)
    with pytest.raises(InputError, match=r"declares no free response; validate runs on: cartpole"):
        free_response(bare)


def test_crests_of_two_tones_are_found_where_they_are():
    # a clean signal whose crests are known: a 1 s tone plus a small 0.25 s one
    from pendsim.validation import crests

    t = np.arange(0.0, 3.0, 0.001)
    found = crests(t, np.cos(2 * np.pi * t) + 0.02 * np.cos(8 * np.pi * t), window=3.0)
    np.testing.assert_allclose(found.times, [1.0, 2.0], atol=2e-3)
    np.testing.assert_allclose(found.periods, [1.0], atol=2e-3)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "nope", "--scenario", "balance"], r"invalid choice: 'nope'"),
        (["run", "cartpole", "--scenario", "spin"], r"unknown scenario 'spin'"),
        (
            ["run", "cartpole", "--scenario", "kalman", "--camera", "drone"],
            r"unknown --camera 'drone'; expected one of: fixed, track",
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
        (["validate", "cartpole", "--duration", "-1"], r"--duration must be a positive number"),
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
        with atomic_path(target) as temporary:
            temporary.write_bytes(b"half a video")
            raise Interrupted

    with pytest.raises(Interrupted):
        interrupted_write()
    assert list(tmp_path.iterdir()) == []


def test_a_writer_failing_midway_keeps_the_old_file(tmp_path, monkeypatch):
    # A plot that fails while being saved must leave the previous plot.png as it was, and
    # no temporary beside it.
    import matplotlib.figure

    from pendsim.simulate import Trajectory

    target = tmp_path / "plot.png"
    target.write_bytes(b"the previous plot")

    def fails(self, path, **_kwargs):
        with open(path, "wb") as handle:
            handle.write(b"\x89PNG half")
        raise OSError("disk full")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", fails)
    run = Trajectory(
        columns=("time", "q", "q_dot", "r", "u_cmd", "u"),
        data=np.zeros((3, 6)),
        state_names=("q", "q_dot"),
    )
    with pytest.raises(OSError, match="disk full"):
        plots.plot_run(run, target, title="t", units={"q": "rad"}, input_unit="V", input_limit=1)
    assert target.read_bytes() == b"the previous plot"
    assert [p.name for p in tmp_path.iterdir()] == ["plot.png"]


def test_the_camera_projection_used_by_the_framing_test_matches_the_render(tmp_path):
    # tests/test_models.py holds every tip inside the frame by projecting it with the camera's
    # pose and fovy; here the projection is checked against a rendered image: the cart-pole's
    # yellow bob must be drawn where the projection puts it (within 3 % of the frame).
    import mujoco

    from pendsim import rigs
    from pendsim.mjstate import StateMap
    from pendsim.render import _renderer
    from tests.test_models import project

    model = rigs.get("cartpole").build_model()
    data = mujoco.MjData(model)
    StateMap.of(model).set(data, [0.1, 2.3, 0.0, 0.0])
    mujoco.mj_forward(model, data)
    width, height = 320, 240
    renderer = _renderer(model, width, height)
    try:
        renderer.update_scene(data, camera="track")
        image = renderer.render().astype(int)
    finally:
        renderer.close()
    red, green, blue = image[..., 0], image[..., 1], image[..., 2]
    yellow = (red > 150) & (green > 0.85 * red) & (blue < 0.6 * red)  # not the orange pole
    rows, cols = np.nonzero(yellow)
    assert rows.size > 10, "the bob is drawn"
    x, y, _ = project(model, data, "track", data.geom("bob").xpos)
    expected = ((x + 1) / 2 * width, (1 - y) / 2 * height)
    assert abs(cols.mean() - expected[0]) < 0.03 * width
    assert abs(rows.mean() - expected[1]) < 0.03 * height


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
