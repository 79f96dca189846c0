"""Monte Carlo studies: their runs, their figures, Dask giving the local outcomes (a lost
worker included), ``pendsim sweep`` and ``pendsim bench``."""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys
import time

import numpy as np
import pytest

from controllers.angles import wrap_angle
from pendsim import rigs, studies
from pendsim.cli import main
from pendsim.simulate import Criteria, Disturbance, Runs, simulate_batch
from tests.conftest import cli_error, coloured_fraction

UNAM, DESIGN = "unam_double_pendulum", "pole_placement_digital"


def _same(a, b) -> None:
    # outcomes hold NaN (no stop time): compare them as their exact text
    assert json.dumps(list(a)) == json.dumps(list(b))


def test_roa_grid_is_an_odd_square_centred_on_the_target():
    for n, side in ((9, 3), (10, 5), (441, 21)):
        plan = studies.plan_study(UNAM, DESIGN, "roa", n=n)
        assert len(plan.runs) == side * side
        axes = list(plan.axes.values())
        assert [len(a) for a in axes] == [side, side]
        np.testing.assert_allclose(axes[0], -np.array(axes[0])[::-1], atol=1e-15)  # symmetric
    centre = plan.runs[len(plan.runs) // 2].start
    target = rigs.get("unam_double_pendulum").to_report(
        rigs.get("unam_double_pendulum").equilibrium_state()
    )
    np.testing.assert_allclose(centre, target, atol=1e-15)


@pytest.mark.slow
def test_unam_roa_map_is_as_symmetric_as_the_rig():
    # The rig is mirror-symmetric about the upright: a start (δ1, δ2) and its mirror
    # (−δ1, −δ2) are one motion, mirrored; the encoders round symmetrically (half to even) and
    # the observer starts at the operating point, so the map is symmetric under the half turn.
    result = studies.run_study(studies.plan_study(UNAM, DESIGN, "roa", n=81), progress=False)
    success = np.array(studies.summarize(result)["map"]["success"])
    assert success.any(), "the design catches something"
    assert not success.all(), "and fails somewhere: the map has an edge"
    np.testing.assert_array_equal(success, success[::-1, ::-1])


def test_the_linear_estimate_is_inside_what_the_design_catches():
    # The largest unsaturated level set of the linear loop is an under-estimate: every start
    # inside it must be caught. A 31 × 31 map over ±0.05 rad puts several points inside.
    plan = studies.plan_study(UNAM, DESIGN, "roa", n=961, span=(0.05, 0.05))
    estimate = studies.linear_estimate(plan)
    names = list(plan.axes)
    a, b = np.meshgrid(plan.axes[names[0]], plan.axes[names[1]])
    inside = np.flatnonzero(estimate(a, b) <= 1)
    assert 1 < inside.size < len(plan.runs)
    caught = studies.run_study(
        dataclasses.replace(plan, runs=tuple(plan.runs[i] for i in inside)), progress=False
    )
    assert caught.success.all()


def test_robustness_varies_one_factor_at_a_time_over_21_values():
    module = rigs.get("unam_double_pendulum")
    plan = studies.plan_study(UNAM, DESIGN, "robustness")
    setup = rigs.get(UNAM).study
    factors = studies.robustness_factors(setup)
    assert set(plan.axes) == {*setup.model_factors} | {
        "measurement_noise",
        "input_noise",
        "input_delay",
        "encoder_resolution",
        "impulses",
    }
    assert all(len(v) == 21 for v in plan.axes.values())
    assert len(plan.runs) == 21 * len(factors)
    nominal = module.Params()
    for run in plan.runs:
        label = dict(run.label)
        if label["factor"] in setup.model_factors:
            ((name, value),) = run.params  # only that parameter changes
            assert name == label["factor"]
            assert value == pytest.approx(getattr(nominal, name) * label["value"], rel=1e-15)
        elif label["factor"] == "encoder_resolution":
            ((name, counts),) = run.params
            assert counts == max(1, round(nominal.encoder_cpr / label["value"]))
        else:
            assert run.params == ()
        if label["factor"] == "impulses":  # three kicks of the labelled size, random sign
            assert len(run.kicks) == studies.plan.KICKS_PER_RUN
            for joint, at, value, length in run.kicks:
                assert joint in {j.name for j in module.pendulum_joints}
                assert 0.0 < at < plan.duration - plan.hold  # before the window it is judged on
                assert abs(value) == label["value"]
                assert length == studies.plan.KICK_DURATION
        else:
            assert run.kicks == ()
    sizes = [dict(r.label)["value"] for r in plan.runs if dict(r.label)["factor"] == "impulses"]
    assert max(sizes) > 0  # kicks that are there, up to the largest the setup names
    assert max(sizes) == pytest.approx(setup.impulse, rel=1e-12)


def _loop_with_reading_delay(design: str, delay: int) -> np.ndarray:
    # The law's linear loop (its own controller on the model it was designed on) with the
    # readings ``delay`` samples late: state [x; z; y(k−1) … y(k−d)].
    linear = studies.chunk_law(UNAM, design).linear()
    plant, ctrl = linear.design_model(), linear.linear_controller()
    n, p, m = plant.A.shape[0], plant.C.shape[0], ctrl.A.shape[0]
    size = n + m + p * delay
    seen = np.zeros((p, size))  # what the law reads: C·x now, or the oldest held reading
    if delay == 0:
        seen[:, :n] = plant.C
    else:
        seen[:, size - p :] = np.eye(p)
    u = ctrl.D[:, :p] @ seen
    u[:, n : n + m] += ctrl.C
    loop = np.zeros((size, size))
    loop[:n, :n] = plant.A
    loop[:n] += plant.B @ u
    loop[n : n + m, n : n + m] = ctrl.A
    loop[n : n + m] += ctrl.B[:, :p] @ seen
    if delay:
        loop[n + m : n + m + p, :n] = plant.C
        for j in range(1, delay):
            rows, cols = n + m + p * j, n + m + p * (j - 1)
            loop[rows : rows + p, cols : cols + p] = np.eye(p)
    return loop


@pytest.mark.slow
def test_a_robustness_study_breaks_where_the_linear_loop_does(tmp_path):
    # All 315 runs (21 values of 15 factors, ~18 s). What can fail here: a study that marks
    # every run a success (or every one a failure), or a summary that is not its runs.
    plan = studies.plan_study(UNAM, DESIGN, "robustness")
    assert len({run.start for run in plan.runs}) == 1  # all from the design's documented start
    result = studies.run_study(plan, progress=False)
    written = studies.write_study(result, tmp_path)
    summary = written["summary"]
    outcome = {
        (dict(run.label)["factor"], dict(run.label)["value"]): o["success"]
        for run, o in zip(plan.runs, result.outcomes, strict=True)
    }
    nominal = {"measurement_noise": 0.0, "input_noise": 0.0, "input_delay": 0.0}
    nominal |= {"encoder_resolution": 1.0, "impulses": 0.0}
    for factor, curve in summary["factors"].items():
        values = [float(v) for v in curve["values"]]
        assert curve["success_fraction"] == [float(outcome[(factor, v)]) for v in values]
        assert outcome[(factor, nominal.get(factor, 1.0))], factor  # the documented rig holds
    fractions = [f for c in summary["factors"].values() for f in c["success_fraction"]]
    assert summary["score"] == pytest.approx(np.mean(fractions), abs=1e-15)
    # Late readings: the MuJoCo runs (quantised, saturating, from 0.05 rad off) hold exactly
    # as long as the linear loop with that many samples of delay is stable — its spectral
    # radius below 1 (0–4 samples here; from 5 it grows by ≥ 0.4 % a sample, 5 s is ≥ 1000
    # samples: no run that starts off target settles).
    delays = [int(v) for v in summary["factors"]["input_delay"]["values"]]
    stable = [max(abs(np.linalg.eigvals(_loop_with_reading_delay(DESIGN, d)))) < 1 for d in delays]
    assert any(stable)
    assert not all(stable)
    assert [outcome[("input_delay", float(d))] for d in delays] == stable
    # the table and the picture hold the same runs
    rows = (tmp_path / "runs.csv").read_text().splitlines()
    assert len(rows) == 1 + len(plan.runs)
    column = rows[0].split(",").index("success")
    assert sum(r.split(",")[column] == "True" for r in rows[1:]) == sum(outcome.values())
    assert coloured_fraction(tmp_path / "study.png") > 0.01  # 15 coloured curves


def test_each_run_of_a_chunk_keeps_its_own_perturbation():
    # One chunk: the documented run and one run per kind of perturbation a run carries
    # (parameters, reading noise, input noise, late readings, kicks). Each outcome is the run
    # built by hand from what its spec says, through the runner on its own, and none is the
    # documented run's: a chunk that dropped any of them is caught.
    rig = rigs.get(UNAM)
    plan = studies.plan_study(UNAM, DESIGN, "robustness")
    start = plan.runs[0].start  # the design's documented start, 0.05 rad off
    runs = (
        studies.RunSpec(start=start, seed=1),
        studies.RunSpec(start=start, params=(("ka", 0.06),), seed=1),
        studies.RunSpec(start=start, noise_counts=2.0, seed=1),
        studies.RunSpec(start=start, input_noise=1.0, seed=1),
        studies.RunSpec(start=start, delay=3, seed=1),
        studies.RunSpec(start=start, kicks=(("elbow", 0.5, 0.02, 0.01),), seed=1),
    )
    chunk = dataclasses.replace(plan.chunks(len(plan.runs))[0], runs=runs)
    outcomes = studies.run_chunk(chunk)
    law = studies.chunk_law(UNAM, DESIGN)
    criteria = Criteria(
        target=rig.equilibrium_state(chunk.equilibrium),
        joints=("shoulder", "elbow"),
        settle_band=chunk.settle_band,
        fail_band=chunk.fail_band,
    )
    for spec, got in zip(runs, outcomes, strict=True):
        params = rig.Params().replace(**dict(spec.params))
        steps = rig.encoder_resolutions(params)
        alone = Runs.of(
            rig.build_model(params),
            [rig.from_report(spec.start)],
            noise_std=[[spec.noise_counts * steps[s] for s in rig.sensors]],
            delay_samples=[spec.delay],
            input_noise_std=[spec.input_noise],
            seeds=[spec.seed],
            disturbances=[tuple(Disturbance(*kick) for kick in spec.kicks)],
        )
        expected = simulate_batch(alone, law, duration=chunk.duration, criteria=criteria)
        assert got["final_error"] == expected.final_error[0]
        assert got["peak_input"] == expected.peak_input[0]
        assert got["status"] == expected.status[0]
    documented = outcomes[0]
    for got in outcomes[1:]:
        assert (got["peak_input"], got["final_error"]) != (
            documented["peak_input"],
            documented["final_error"],
        )


def test_a_run_that_settles_after_the_deadline_fails():
    # A run succeeds only if it has settled by duration − hold. The documented run's settling
    # time, read off its recorded trajectory; the same run judged with the deadline 50 ms
    # before it fails, 50 ms after it succeeds.
    rig = rigs.get(UNAM)
    chunk = studies.plan_study(UNAM, DESIGN, "robustness").chunks(1)[0]  # from 0.05 rad off
    chunk = dataclasses.replace(chunk, runs=(studies.RunSpec(start=chunk.runs[0].start),))
    criteria = Criteria(
        target=rig.equilibrium_state(chunk.equilibrium),
        joints=("shoulder", "elbow"),
        settle_band=chunk.settle_band,
    )
    record = simulate_batch(
        Runs.of(rig.build_model(), [rig.from_report(chunk.runs[0].start)]),
        studies.chunk_law(UNAM, DESIGN),
        duration=chunk.duration,
        criteria=criteria,
        record=1,
    ).trajectory(0)
    target = rig.equilibrium_state(chunk.equilibrium)
    deviation = np.maximum(
        np.abs(wrap_angle(record["shoulder"] - target[0])), np.abs(record["elbow"] - target[1])
    )
    settled = record["time"][np.flatnonzero(deviation > chunk.settle_band)[-1] + 1]
    assert 0.1 < settled < chunk.duration - 0.1  # off target at first, settled well inside
    late = dataclasses.replace(chunk, hold=chunk.duration - (settled - 0.05))
    early = dataclasses.replace(chunk, hold=chunk.duration - (settled + 0.05))
    ((judged_late,),) = [studies.run_chunk(late)]
    ((judged_early,),) = [studies.run_chunk(early)]
    assert judged_late["settling_time"] == pytest.approx(settled, abs=1e-12)
    assert judged_late["status"] == "ran"
    assert not judged_late["success"]
    assert judged_early["success"]


def test_perturbed_draws_every_factor_at_once_within_ten_percent():
    plan = studies.plan_study(UNAM, "swingup", "perturbed", n=50, seed=3)
    nominal = rigs.get(UNAM).Params()
    factors = rigs.get(UNAM).study.model_factors
    scales = np.array(
        [[dict(run.params)[f] / getattr(nominal, f) for f in factors] for run in plan.runs]
    )
    assert scales.shape == (50, len(factors))  # every factor in every run
    assert np.all(np.abs(scales - 1) <= studies.PERTURBED_SPREAD)
    assert np.min(scales) < 0.92  # and the whole range is drawn
    assert np.max(scales) > 1.08
    assert {(r.noise_counts, r.delay) for r in plan.runs} == {(0.5, 1)}
    assert len({r.seed for r in plan.runs}) == 50
    # a swing-up is judged at its goal, from hanging, for as long as its scenario
    assert plan.equilibrium == "up_up"
    assert plan.fail_band is None
    assert plan.duration == 8.0
    assert {r.start for r in plan.runs} == {(0.0, 0.0, 0.0, 0.0)}
    again = studies.plan_study(UNAM, "swingup", "perturbed", n=50, seed=3)
    assert again.runs == plan.runs  # from the seed alone


def test_the_swingup_with_noise_and_delay_alone_always_succeeds(monkeypatch):
    # Noise (0.5 count) and the late input alone never break the UNAM swing-up: what the
    # perturbed study's failures measure is the ±10 % on the model.
    monkeypatch.setattr(studies.plan, "PERTURBED_SPREAD", 0.0)
    plan = studies.plan_study(UNAM, "swingup", "perturbed", n=6)
    result = studies.run_study(plan, progress=False)
    assert result.success.all()
    # six runs of one rig, each with its own noise (its seed): six different motions
    assert len({o["peak_input"] for o in result.outcomes}) == 6
    summary = studies.summarize(result)
    assert summary["ci95"][0] > 0.5  # Wilson's lower bound for 6 of 6
    assert "up_up" in summary["criterion"]["text"]


def test_a_swingup_has_no_region_of_attraction_to_map(capsys):
    line = cli_error(capsys, ["sweep", UNAM, "--design", "swingup", "--study", "roa"])
    assert "swingup swings up from" in line
    assert "use robustness or perturbed" in line


def test_wilson_interval_closed_form_and_edges():
    # 7 of 10 at 95 %: the textbook Wilson interval is [0.3968, 0.8922] (4 decimals)
    low, high = studies.wilson_interval(7, 10)
    assert low == pytest.approx(0.3968, abs=5e-5)
    assert high == pytest.approx(0.8922, abs=5e-5)
    assert studies.wilson_interval(0, 20)[0] == 0.0
    assert studies.wilson_interval(20, 20)[1] == 1.0
    assert studies.wilson_interval(20, 20)[0] == pytest.approx(20 / (20 + studies.Z95**2))


def test_crossing_interpolates_where_the_curve_falls_through_the_level():
    curve = [
        {"size": 0.1, "success_fraction": 1.0},
        {"size": 0.2, "success_fraction": 0.8},
        {"size": 0.3, "success_fraction": 0.4},
    ]
    assert studies.crossing(curve, 0.7) == pytest.approx(0.225)
    assert studies.crossing(curve, 0.2) is None


def test_trials_draw_every_size_from_the_seed():
    a = studies.plan_study("double_cartpole", "lqr", "trials", n=5, seed=1)
    b = studies.plan_study("double_cartpole", "lqr", "trials", n=5, seed=1)
    c = studies.plan_study("double_cartpole", "lqr", "trials", n=5, seed=2)
    assert a.runs == b.runs
    assert a.runs != c.runs
    assert len(a.runs) == 5 * studies.TRIAL_SIZES
    target = np.array(
        rigs.get("double_cartpole").to_report(rigs.get("double_cartpole").equilibrium_state())
    )
    for run in a.runs:
        size = dict(run.label)["size"]
        offset = np.abs(np.array(run.start) - target)
        assert np.all(offset[[1, 2]] <= size)  # θ1 and θ2 within ±size
        assert np.all(offset[[0, 3, 4, 5]] == 0.0)  # the rest at the target


def test_a_chunk_is_a_pure_function_of_its_inputs():
    plan = studies.plan_study(UNAM, DESIGN, "trials", n=2, seed=3)
    chunk = plan.chunks(7)[1]
    _same(studies.run_chunk(chunk), studies.run_chunk(chunk))
    # and cutting the runs differently changes nothing
    whole = [o for c in plan.chunks(len(plan.runs)) for o in studies.run_chunk(c)]
    pieces = [o for c in plan.chunks(5) for o in studies.run_chunk(c)]
    _same(whole, pieces)


def _sweep(out, *extra: str) -> subprocess.Popen:
    # ``pendsim sweep`` as a user runs it: a process of its own
    argv = ["sweep", UNAM, "--design", DESIGN, "--study", "roa", "--n", "25", "--duration", "2"]
    return subprocess.Popen(
        [sys.executable, "-m", "pendsim.cli", *argv, "--chunk", "1", "--out", str(out), *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _finished(process: subprocess.Popen) -> str:
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    return out


@pytest.mark.slow
def test_sweep_on_a_scheduler_gives_the_local_outcomes_even_when_a_worker_is_lost(tmp_path):
    # The CLI against a real scheduler (a LocalCluster of two worker processes): the same
    # runs.csv as the local sweep, byte for byte; then a worker killed while it computes a
    # chunk: the scheduler computes that chunk again, the sweep says how many it recomputed,
    # and every outcome is still there and the same.
    from distributed import Client, LocalCluster

    _finished(_sweep(tmp_path / "local"))
    local = (tmp_path / "local" / "runs.csv").read_text()
    # the scheduler's HTTP server (served even with no dashboard) on a free port: on 8787 a
    # second cluster at once (a parallel test run) collides, and its retry leaks a socket
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as watcher,
    ):
        address = cluster.scheduler_address
        calm = _finished(_sweep(tmp_path / "calm", "--scheduler", address))
        assert f"25 runs on {address}" in calm
        assert (tmp_path / "calm" / "runs.csv").read_text() == local
        summary = json.loads((tmp_path / "calm" / "summary.json").read_text())
        assert (summary["where"], summary["recomputed_chunks"]) == (address, 0)

        lossy = _sweep(tmp_path / "lossy", "--scheduler", address)
        deadline = time.monotonic() + 120
        victim = None
        while victim is None and time.monotonic() < deadline:
            busy = {w for w, keys in watcher.processing().items() if keys}
            victim = next((w for w in cluster.workers.values() if w.worker_address in busy), None)
            time.sleep(0.05)
        assert victim is not None, "no worker ever computed a chunk"
        victim.process.process.kill()
        printed = _finished(lossy)
    summary = json.loads((tmp_path / "lossy" / "summary.json").read_text())
    assert summary["recomputed_chunks"] >= 1
    assert f"recomputed    {summary['recomputed_chunks']} chunk(s)" in printed
    assert (tmp_path / "lossy" / "runs.csv").read_text() == local


def test_sweep_writes_its_table_summary_and_picture(tmp_path, capsys):
    out = tmp_path / "roa"
    argv = ["sweep", UNAM, "--design", DESIGN, "--study", "roa", "--n", "9", "--out", str(out)]
    assert main([*argv, "--duration", "2"]) == 0
    printed = capsys.readouterr().out
    assert "success" in printed
    assert "runs.csv" in printed
    rows = (out / "runs.csv").read_text().splitlines()
    assert rows[0].split(",")[:3] == ["run", "theta1", "theta2"]
    assert len(rows) == 1 + 9
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 9
    assert summary["criterion"]["duration"] == 2.0
    assert np.array(summary["map"]["success"]).shape == (3, 3)
    assert coloured_fraction(out / "study.png") > 0.1  # the map is drawn in colour: 65 %
    assert sorted(p.name for p in out.iterdir()) == ["runs.csv", "study.png", "summary.json"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            ["--study", "walk"],
            r"unknown study 'walk'; expected one of: roa, robustness, trials, perturbed",
        ),
        (["--study", "roa", "--n", "0"], r"n must be a whole number of runs >= 1; got 0"),
        (["--study", "roa", "--chunk", "0"], r"chunk size must be a whole number of runs >= 1"),
        (["--study", "roa", "--duration", "0.5"], r"longer than the 1 s hold"),
        (["--study", "roa", "--band", "-1"], r"settle_band must be a finite number > 0"),
        (["--study", "roa", "--band", "inf"], r"settle_band must be a finite number > 0"),
        (["--study", "roa", "--duration", "inf"], r"duration must be a finite number of"),
    ],
)
def test_sweep_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, extra, message):
    out = tmp_path / "out"
    line = cli_error(capsys, ["sweep", UNAM, "--design", DESIGN, *extra, "--out", str(out)])
    assert re.search(message, line), line
    assert not out.exists()


def test_sweep_unknown_design_names_the_runnable_ones(capsys):
    line = cli_error(capsys, ["sweep", UNAM, "--design", "mpc", "--study", "roa"])
    assert "unknown design 'mpc' for unam_double_pendulum; expected one of: " in line


@pytest.mark.slow
def test_sweep_unreachable_scheduler_is_one_line(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["sweep", UNAM, "--design", DESIGN, "--study", "roa", "--n", "9", "--out", str(out)]
    line = cli_error(capsys, [*argv, "--scheduler", "tcp://127.0.0.1:9"])
    assert "scheduler 'tcp://127.0.0.1:9' cannot be reached" in line
    assert not out.exists()  # refused before anything is written


def test_sweep_scheduler_without_a_port_is_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["sweep", UNAM, "--design", DESIGN, "--study", "roa", "--n", "9", "--out", str(out)]
    line = cli_error(capsys, [*argv, "--scheduler", "localhost"])
    assert "scheduler 'localhost' is not an address (missing port number" in line
    assert "expected tcp://HOST:PORT" in line
    assert not out.exists()


@pytest.mark.slow
def test_bench_judges_each_target_on_the_median_of_alternated_repeats_and_says_so(capsys):
    # A tiny bench (--quick): no time is asserted (the machine is shared; the figures are
    # for people to read). What is: at least five repeats of every figure, min ≤ median ≤
    # max, each target judged on its median, and the printed report saying exactly that.
    from pendsim import bench

    assert main(["bench", "--quick", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    for name, (sense, target) in bench.TARGETS.items():
        spread = bench.headline(figures, name)
        assert len(spread["values"]) >= 5
        assert spread["min"] == min(spread["values"])
        assert spread["max"] == max(spread["values"])
        assert spread["median"] == float(np.median(spread["values"]))
        met = spread["median"] >= target if sense == ">=" else spread["median"] <= target
        assert figures[name]["meets_target"] is met
        assert figures[name]["target"] == f"{sense} {target:g}"
    assert figures["sweep"]["same_outcomes"] is True
    assert figures["sweep"]["dask_workers"] == 2
    lines = bench.report(figures).splitlines()
    assert lines[0].startswith("pendsim bench (quick")
    assert "medians of 5 alternated repeats (min, max)" in lines[0]
    single = figures["single_closed_loop"]["ratio"]
    shown = f"{single['median']:.2f} (min {single['min']:.2f}, max {single['max']:.2f})"
    assert shown in lines[1]
    for line, name in zip(lines[1:], ["single_closed_loop", "batch_closed_loop"], strict=False):
        word = "meets" if figures[name]["meets_target"] else "misses"
        assert line.endswith(f"{figures[name]['target']}: {word})"), line
    assert "same outcomes: yes" in lines[3]
    # the plans: each cold command's solve inside it, the worst judged; the warm first and rest
    cold, warm = figures["plan_cold"], figures["plan_warm"]
    assert set(cold["plans"]) == {"unam_double_pendulum down_down-up_up"}
    for plan in cold["plans"].values():
        assert 0 < plan["solve_s"] < plan["command_s"]
    assert cold["worst_command_s"] == max(p["command_s"] for p in cold["plans"].values())
    assert cold["meets_target"] is (cold["worst_command_s"] <= bench.PLAN_COLD_S)
    assert warm["rigs"]["unam_double_pendulum"]["plants"] == 3
    worst = max(max(r["lone_s"], r["median_s"]) for r in warm["rigs"].values())
    assert not np.isnan(worst)  # (the UNAM rig's plants all have a plan)
    assert warm["worst_s"] == worst
    assert warm["meets_target"] is (worst <= bench.PLAN_WARM_S)
    assert any(line.startswith("  plan, cold           slowest") for line in lines)
    assert any(line.startswith("  plan, warm           slowest") for line in lines)
    # every rig's swing-up law timed per sample, ordered and against its own period
    from pendsim import rigs

    for figure, design in (
        ("law_step", "swingup"),
        ("mpc_step", "nmpc"),
        ("sampling_step", "mppi"),
    ):
        having = {n for n, r in rigs.RIGS.items() if design in {d.name for d in r.designs}}
        assert set(figures[figure]) == having
        for name, step in figures[figure].items():
            assert step["design"] == design
            assert 0 < step["median_us"] <= step["p99_us"] <= step["worst_us"]
            period = 1e6 * rigs.get(name).control_period
            assert step["median_share"] == pytest.approx(step["median_us"] / period)
            assert any(
                line.startswith(f"  law per sample       {name} {design}:") for line in lines
            )
            if design != "swingup":  # and its solves against its own MPC step
                spec = rigs.get(name).design(design)
                assert step["step_us"] == pytest.approx(1e6 * spec.step)
                assert step["solve_median_us"] <= step["solve_worst_us"]
                assert step["solve_median_share"] == pytest.approx(
                    step["solve_median_us"] / step["step_us"]
                )
