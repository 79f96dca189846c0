"""Plans and swing-ups: the shipped plans meet their constraints and agree with an
independent stiff integration of the twin; the MuJoCo closed loops of the swing-ups catch in
time and stay; the tracking gains come from a linearisation the twin confirms; pendsim plan
answers bad requests in one line and solves one small plan to the shipped numbers."""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from controllers.angles import wrap_angle
from pendsim import rigs, scenarios
from pendsim.declarations import PlannedSwingup
from pendsim.designs import designs_for
from pendsim.errors import InputError
from pendsim.planning import PLAN_TOLERANCE, plan, read_plan
from tests.conftest import cli_error, require_tool

SHIPPED = [
    pytest.param(name, spec, id=f"{name}-{spec.name}")
    for name in rigs.RIGS
    for spec in rigs.get(name).plans
]
# IPOPT relaxes every bound by 1e-8 of its size (bound_relax_factor) and a minimum-effort
# solution rides its input limit: twice that, and the 1e-9 of its tolerance on equalities.
BOUND_RTOL, EQUALITY_TOL = 2e-8, 1e-9
# Between its collocation points a degree-5 Radau polynomial is accurate to its stage order:
# the cart's samples may pass the allowance by ~1e-6 m where the plan rides it.
BETWEEN_POINTS = 1e-5  # m
# An independent stiff integration (scipy's Radau at 1e-11) of the twin from each sample to
# the next, the input held, lands on the next sample within this share of each state's range
# over the plan. Between its points a degree-5 collocation polynomial is good to its stage
# order: ~1e-5 of motions of up to 25 rad/s over 5–25 ms intervals. The cart-pole's belt
# drive is the exception: after each input step its −536 /s transient is followed to ~2e-3
# of the cart's speed range across a 10 ms interval (λ·h ≈ −5.4), and to ~1e-2 across the
# gentle plan's 20 ms (λ·h ≈ −10.7).
# Keyed by (rig, the input's hold in s); every other rig: no pole beyond the plan's resolution.
RESIMULATION_RTOL = {("cartpole", 0.01): 3e-3, ("cartpole", 0.02): 1e-2}
NONSTIFF_RTOL = 1e-4


def test_every_rig_ships_its_swingup_plans():
    # every rig swings up along a plan, and ships the file of every plan it declares
    # (docs/swingups.md names them: tests/test_docs.py)
    for name in rigs.RIGS:
        rig = rigs.get(name)
        followed = {d.plan for d in rig.designs if isinstance(d, PlannedSwingup)}
        assert followed, name
        assert followed <= {s.name for s in rig.plans}
        for spec in rig.plans:
            assert (rig.plans_dir / f"{spec.name}.csv").is_file(), spec.name


def _meets_its_constraints(system: str, route, params=None) -> None:
    # starts at its start, ends at its goal (angles modulo whole turns), inside the input
    # limit and the cart's allowance, every collocation equation met
    rig = rigs.get(system)
    params = rig.Params() if params is None else params
    spec = route.spec
    assert route.stats["status"] == "Solve_Succeeded"
    assert route.dt == pytest.approx(rig.control_period, abs=1e-15)
    assert len(route.time) == round(spec.horizon / rig.control_period) + 1
    np.testing.assert_allclose(
        route.states[0], rig.equilibrium_state(spec.start), atol=EQUALITY_TOL
    )
    gap = route.states[-1] - rig.equilibrium_state(spec.goal)
    for i, joint in enumerate(rig.joints):
        if joint.kind == "hinge":
            gap[i] = wrap_angle(gap[i])
    assert np.max(np.abs(gap)) <= EQUALITY_TOL
    assert np.max(np.abs(route.inputs)) <= params.u_max * (1 + BOUND_RTOL)
    if spec.x_max is not None:
        assert np.max(np.abs(route.states[:, 0])) <= spec.x_max + BETWEEN_POINTS
        assert spec.x_max < rig.rail_half_length(params)  # a margin inside the rail
    assert route.stats["constraint_violation"] <= BOUND_RTOL * params.u_max


def _resimulation_gaps(system: str, route, params=None) -> np.ndarray:
    # The cart-pole's belt drive (a pole near −536 /s) is what explicit schemes get wrong:
    # scipy's Radau (L-stable, implicit) on the numpy twin, not the casadi graph the planner
    # solved on, re-integrates every seventh sample of the plan with its input held. The
    # largest gap at the next sample of each state, as a share of that state's range.
    rig = rigs.get(system)
    twin = rig.analytic_model(params)
    report = np.array([rig.to_report(x) for x in route.states])
    worst = np.zeros(report.shape[1])
    for k in range(0, len(report) - 1, 7):
        run = solve_ivp(
            lambda _t, x, v=route.inputs[k]: twin.f(x, v),
            (0.0, route.dt),
            report[k],
            method="Radau",
            rtol=1e-11,
            atol=1e-11,
        )
        worst = np.maximum(worst, np.abs(run.y[:, -1] - report[k + 1]))
    return worst / np.max(np.abs(report), axis=0)


@pytest.mark.parametrize(("system", "spec"), SHIPPED)
def test_shipped_plans_meet_their_constraints(system, spec):
    route = read_plan(rigs.get(system), spec.name)
    assert route.spec == spec  # the file is the solution of the declared problem
    _meets_its_constraints(system, route)


@pytest.mark.parametrize(("system", "spec"), SHIPPED)
def test_shipped_plans_hold_under_an_independent_stiff_integration(system, spec):
    gaps = _resimulation_gaps(system, read_plan(rigs.get(system), spec.name))
    names = rigs.get(system).report_map.state_names
    tolerance = RESIMULATION_RTOL.get((system, spec.interval), NONSTIFF_RTOL)
    assert np.all(gaps <= tolerance), dict(zip(names, gaps, strict=True))


# Each swing-up: the scenario (real sensing: quantised encoders), its catch deadline (the
# issue's targets) and, on a cart rig, the cart's allowance while swinging (the plan's, plus
# 1 mm of tracking error at the plan's edge).
SWINGUPS = {
    ("cartpole", "swingup"): (4.0, 0.14 + 1e-3),
    ("double_cartpole", "swingup"): (2.5, 0.8 + 1e-3),
    ("unam_double_pendulum", "swingup"): (5.0, None),
    ("unam_double_pendulum", "swingup_down_up"): (5.0, None),
    ("unam_double_pendulum", "swingup_up_down"): (5.0, None),
}
HOLD = 2.0  # s: inside the goal band at least this long, to the end of the run


@pytest.mark.slow
@pytest.mark.parametrize(("system", "name"), list(SWINGUPS), ids=[f"{s}-{n}" for s, n in SWINGUPS])
def test_swingups_catch_in_time_and_stay(system, name):
    deadline, allowance = SWINGUPS[(system, name)]
    module = rigs.get(system)
    result = scenarios.run_scenario(system, name)
    run = result.trajectory
    # settling: every pendulum joint inside the scenario's band from then to the end
    assert result.settling_time is not None
    assert result.settling_time <= deadline
    assert run["time"][-1] - result.settling_time >= HOLD
    # the plan carries the swing and the tracker only corrects it: the applied input stays
    # near the planned one (RMS gap measured 1.3–8.8 % of the limit over the plan, against
    # 22–65 % for the planned input itself: a law that dropped the feedforward, or whose
    # feedback fought the plan, is far off; the clip at the limit cannot make this pass)
    tracker = designs_for(system)[module.scenario(name).design].law.first
    planned = tracker.inputs[:, 0]
    gap = run["u"][: len(planned)] - planned
    u_max = module.Params().u_max
    assert np.sqrt(np.mean(gap**2)) <= 0.12 * u_max
    assert np.sqrt(np.mean(planned**2)) >= 0.2 * u_max
    if allowance is not None:
        assert np.max(np.abs(run[module.cart.name])) <= allowance


def _rk4_map(f, x, u, h, steps):
    for _ in range(steps):
        k1 = f(x, u)
        k2 = f(x + h / 2 * k1, u)
        k3 = f(x + h / 2 * k2, u)
        k4 = f(x + h * k3, u)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


# MuJoCo's sampled model along a plan against central differences (1e-6) of the twin's own
# RK4 map at MuJoCo's 1 ms step: differencing (~1e-8 relative) and the UNAM rig's 1e-12 kg·m²
# point-mass floor separate them, measured at ≤ 3e-7 of the largest entry.
ALONG_RTOL = 1e-6


@pytest.mark.parametrize("system", list(rigs.RIGS))
def test_tracking_gains_come_from_a_linearisation_the_twin_confirms(system):
    module = rigs.get(system)
    law = designs_for(system)["swingup"].law.first  # the tracker inside the switch
    twin = module.analytic_model()
    t = module.report_map.matrix
    h = module.build_model().opt.timestep
    steps = round(module.control_period / h)
    count = law.samples
    for k in (count // 4, count // 2, 3 * count // 4):
        x, u = module.to_report(law.states[k]), float(law.inputs[k, 0])
        eps = 1e-6
        columns = [
            (
                _rk4_map(twin.f, x + eps * e, u, h, steps)
                - _rk4_map(twin.f, x - eps * e, u, h, steps)
            )
            / (2 * eps)
            for e in np.eye(len(x))
        ]
        a_twin = np.column_stack(columns)
        b_twin = (
            _rk4_map(twin.f, x, u + eps, h, steps) - _rk4_map(twin.f, x, u - eps, h, steps)
        ) / (2 * eps)
        a_mujoco = t @ law.A[k] @ np.linalg.inv(t)
        b_mujoco = t @ law.B[k][:, 0]
        assert np.max(np.abs(a_mujoco - a_twin)) <= ALONG_RTOL * np.max(np.abs(a_twin))
        assert np.max(np.abs(b_mujoco - b_twin)) <= ALONG_RTOL * np.max(np.abs(b_twin))


UNAM_UP = ["plan", "unam_double_pendulum", "--from", "down_down", "--to", "up_up"]


def test_plan_requests_that_cannot_be_met_get_one_line(capsys, tmp_path):
    out = ["--out", str(tmp_path / "deep" / "plan")]
    line = cli_error(capsys, ["plan", "unam_double_pendulum", "--from", "down_down", "--to", "up"])
    assert "unknown equilibrium 'up'" in line
    assert "down_down, up_up, down_up, up_down" in line
    line = cli_error(capsys, ["plan", "cartpole", "--from", "down", "--to", "up", "--x-max", "0.2"])
    assert "inside the rail's ±0.16 m" in line
    line = cli_error(capsys, [*UNAM_UP, "--interval", "0.007"])
    assert "whole number of 0.005 s periods" in line
    line = cli_error(capsys, [*UNAM_UP, "--label", "fast"])  # the pendubot's label, not UNAM's
    assert "label must name a shipped plan from down_down to up_up; got 'fast'" in line
    assert "(labelled: none)" in line
    pendubot = ["plan", "dfki_pendubot", "--from", "hanging", "--to", "upright"]
    assert "(labelled: fast)" in cli_error(capsys, [*pendubot, "--label", "slow"])
    for flag in ("--interval", "--horizon"):
        line = cli_error(capsys, [*UNAM_UP, flag, "inf"])
        assert f"{flag.removeprefix('--')} must be a positive number of seconds; got inf" in line
    # a horizon the ±24 V cannot meet: the solver's verdict, in one line (a solve of ~2 s);
    # the output folder, made before the solve, is gone again with the folder above it
    line = cli_error(capsys, [*UNAM_UP, "--horizon", "0.3", *out])
    assert line.startswith("pendsim plan: error: no plan from down_down to up_up in 0.3 s")
    assert "IPOPT Infeasible_Problem_Detected" in line
    assert list(tmp_path.iterdir()) == []


def _plan_cli(
    capsys, tmp_path, system: str, start: str, goal: str, *extra: str, name: str = ""
) -> dict:
    from pendsim.cli import main

    argv = ["plan", system, "--from", start, "--to", goal, *extra, "--out", str(tmp_path)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "reached the goal" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        f"{name or f'{start}-{goal}'}.csv",
        "plan.png",
        "stats.json",
    ]
    return json.loads((tmp_path / "stats.json").read_text())


# Each rig's swing-up solved from scratch (a straight-line guess, through its declared easier
# problems on the coarse grid) as `pendsim plan` solves it, in 5–10 s each: the cart-pole's
# in casadi's virtual machine, the others compiled where there is a C compiler.
FRESH = {  # the swing-up plans: (rig, start, goal, label)
    "cartpole": ("cartpole", "down", "up", ""),
    "double_cartpole": ("double_cartpole", "down", "up", ""),
    "unam_double_pendulum": ("unam_double_pendulum", "down_down", "up_up", ""),
    "dfki_pendubot": ("dfki_pendubot", "hanging", "upright", ""),
    "dfki_pendubot-fast": ("dfki_pendubot", "hanging", "upright", "fast"),  # the nmpc's
    "double_cartpole-gentle": ("double_cartpole", "down", "up", "gentle"),  # the nmpc's
    "cartpole-gentle": ("cartpole", "down", "up", "gentle"),  # the nmpc's
}


def test_a_compiled_problem_solves_as_the_virtual_machine_does_and_leaves_nothing_behind(
    tmp_path, monkeypatch
):
    # The same small problem (the UNAM arm from hanging to a point 0.3 rad on, at rest, in
    # 0.5 s) compiled to machine code and in casadi's virtual machine: the same arithmetic in a
    # different order, so the optimum agrees to IPOPT's tolerance scaled by the problem's
    # conditioning (1e-6 on the states and inputs, as PLAN_TOLERANCE), and the compile writes
    # nothing into the working directory (its files live in the process's own directory).
    from pendsim import collocation

    require_tool("cc")
    assert collocation.compiled_options()["jit"] is True
    monkeypatch.chdir(tmp_path)
    rig = rigs.get("unam_double_pendulum")
    twin, _ = collocation.casadi_dynamics(rig, rig.Params())
    assert twin.function.n_instructions() > collocation.COMPILE_ABOVE  # so it compiles
    x0 = rig.to_report(rig.equilibrium_state("down_down"))
    goal = x0 + np.array([0.3, 0.0, 0.0, 0.0])
    directory = collocation.compiled_options()["jit_options"]["directory"]
    assert directory.startswith(tempfile.gettempdir())

    def libraries() -> int:
        return sum(1 for p in Path(directory).iterdir() if p.suffix == ".so")

    collocation._point.cache_clear()  # this process may have compiled the twin's point already
    collocation._problem.cache_clear()
    found, built = [], []
    for compiled in (True, False):
        before = libraries()
        found.append(
            collocation.solve(twin, x0, goal, 20, 0.025, 24.0, None, None, compiled=compiled)
        )
        built.append(libraries() - before)
    assert built[0] > 0  # machine code for the point and its derivatives
    assert built[1] == 0
    assert all(f["ok"] for f in found)
    for key in ("knots", "inner", "u"):
        assert np.max(np.abs(found[0][key] - found[1][key])) <= PLAN_TOLERANCE
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
@pytest.mark.parametrize("which", list(FRESH))
def test_each_rig_plans_its_swingup_from_scratch_to_the_shipped_numbers(which, tmp_path, capsys):
    # The shipped file is what the planner finds today (the same local optimum, to the plan
    # tolerance), and the fresh solution passes the independent checks on its own: its
    # constraints, scipy's stiff re-integration of the numpy twin, and MuJoCo with tracking.
    system, start, goal, label = FRESH[which]
    name = f"{start}-{goal}" + (f"-{label}" if label else "")
    extra = ("--label", label) if label else ()
    stats = _plan_cli(capsys, tmp_path, system, start, goal, *extra, name=name)
    solved = read_plan(rigs.get(system), name, tmp_path)
    shipped = read_plan(rigs.get(system), name)
    assert solved.spec == shipped.spec
    assert np.max(np.abs(solved.states - shipped.states)) <= PLAN_TOLERANCE
    assert np.max(np.abs(solved.inputs - shipped.inputs)) <= PLAN_TOLERANCE
    _meets_its_constraints(system, solved)
    tolerance = RESIMULATION_RTOL.get((system, solved.spec.interval), NONSTIFF_RTOL)
    assert np.all(_resimulation_gaps(system, solved) <= tolerance)
    # the planner's own check (CVODES on its casadi graph) agrees with scipy's to its scale
    assert stats["solve"]["defect"] <= tolerance * np.max(np.abs(solved.states))
    assert stats["solve"]["iterations"] > 0
    assert stats["mujoco"]["reached"] is True
    assert stats["mujoco"]["final_error"] <= 0.05


@pytest.mark.slow
def test_plan_param_plans_for_the_changed_rig(tmp_path, capsys):
    # --param reaches the planner and the MuJoCo check: a UNAM motor 20 % stronger (ka) asks
    # for less voltage on the same swing; the plan re-integrates on the stronger twin as
    # closely as a shipped plan does on the documented one, and misses on the documented
    # twin by far more (the same volts move the weaker motor 20 % less).
    rig = rigs.get("unam_double_pendulum")
    stronger = rig.Params().replace(ka=1.2 * rig.Params().ka)
    param = ["--param", f"ka={stronger.ka!r}"]
    stats = _plan_cli(capsys, tmp_path, rig.name, "down_down", "down_up", *param)
    solved = read_plan(rig, "down_down-down_up", tmp_path)
    shipped = read_plan(rig, "down_down-down_up")
    _meets_its_constraints(rig.name, solved, stronger)
    assert np.max(np.abs(solved.inputs)) < np.max(np.abs(shipped.inputs))
    assert stats["solve"]["objective"] < shipped.stats["objective"]
    tolerance = RESIMULATION_RTOL.get((rig.name, solved.spec.interval), NONSTIFF_RTOL)
    assert np.all(_resimulation_gaps(rig.name, solved, stronger) <= tolerance)
    assert np.max(_resimulation_gaps(rig.name, solved)) > 10 * tolerance
    assert stats["mujoco"]["reached"] is True
    # it started from the shipped plan, and found the optimum a cold solve of the changed
    # rig finds: the same problem's solution, to the planner's reproducibility tolerance
    assert stats["solve"]["warm_start"] is True
    cold = plan(rig, "down_down", "down_up", params=stronger)
    assert np.max(np.abs(cold.states - solved.states)) <= 10 * PLAN_TOLERANCE
    assert np.max(np.abs(cold.inputs - solved.inputs)) <= 10 * PLAN_TOLERANCE
    assert stats["solve"]["iterations"] < cold.stats["iterations"]


def test_a_warm_start_from_another_problem_is_refused_in_one_line():
    rig = rigs.get("unam_double_pendulum")
    other = read_plan(rig, "down_down-up_up")
    with pytest.raises(InputError, match=r"same transition, horizon and interval"):
        plan(rig, "down_down", "down_up", warm=other)


def test_a_family_problem_compiles_once_and_a_later_process_loads_it(tmp_path, monkeypatch):
    # The problem on the rig's family (its parameters an input), compiled, is kept in the cache
    # (pendsim.problem_cache); after the process's own copy is gone (a later process), it is
    # loaded, not compiled: the same machine code on the same numbers, so the same solution to
    # the last bit. Another shape is another entry; an entry that cannot be loaded (cut
    # short) is compiled again and replaced, and nothing is left half-written.
    from pendsim import collocation, problem_cache

    require_tool("cc")
    cache = tmp_path / "cache"
    monkeypatch.setenv(problem_cache.CACHE_ENV, str(cache))
    rig = rigs.get("unam_double_pendulum")
    params = rig.Params().replace(ka=1.1 * rig.Params().ka)
    twin, _ = collocation.casadi_dynamics(rig, params)
    x0 = rig.to_report(rig.equilibrium_state("down_down"))
    goal = x0 + np.array([0.3, 0.0, 0.0, 0.0])

    def solved(count: int = 20) -> dict:
        collocation._problem.cache_clear()  # as a fresh process finds it
        found = collocation.solve(twin, x0, goal, count, 0.5 / count, 24.0, None, None, shared=True)
        assert found["ok"]
        return found

    def entries() -> list[Path]:
        return sorted(cache.glob(f"*{problem_cache.SUFFIX}"))

    built = solved()
    assert built["problem"] == "compiled"
    assert len(entries()) == 1
    loaded = solved()
    assert loaded["problem"] == "compiled, from the cache"
    for key in ("knots", "inner", "u"):
        assert np.array_equal(loaded[key], built[key])
    assert solved(21)["problem"] == "compiled"  # another shape, another entry
    assert len(entries()) == 2
    # what a build prunes: an entry unused for longer than UNUSED_DAYS (and an older
    # pendsim's serialised one with its machine code), and the files of a build killed
    # half-way an hour ago; not a build under way
    old = time.time() - (problem_cache.UNUSED_DAYS + 1) * 86400.0
    first, entry = entries()
    gone = ["0123abcd.so", "4567cdef.casadi", "4567cdef-xyz", f".{first.stem}-killed"]
    for name in gone[:2]:
        (cache / name).write_bytes(b"from an older pendsim")
    for name in gone[2:]:
        (cache / name).mkdir()
    for name in gone:
        os.utime(cache / name, (old, old) if "-killed" not in name else (time.time() - 7200,) * 2)
    building = cache / f".{entry.stem}-building"
    building.mkdir()
    kept = {p.name for p in cache.iterdir()} - set(gone)
    assert problem_cache.whole(entry)
    cut = cache / "cut"  # cut short (a new file: this process maps the old one)
    cut.write_bytes(entry.read_bytes()[:1000])
    os.replace(cut, entry)
    assert not problem_cache.whole(entry)  # (mapped, it would kill the process: SIGBUS)
    assert {solved()["problem"], solved(21)["problem"]} == {"compiled", "compiled, from the cache"}
    assert {solved()["problem"], solved(21)["problem"]} == {"compiled, from the cache"}
    assert {p.name for p in cache.iterdir()} == kept  # the same entries, the stale ones gone
    building.rmdir()
    assert not list(cache.glob(".*"))  # no half-written entry
    # a cache that cannot be written (here its parent a file): built, loaded, not kept, and
    # this build's files gone
    blocked = tmp_path / "a-file"
    blocked.write_text("not a directory")
    monkeypatch.setenv(problem_cache.CACHE_ENV, str(blocked / "cache"))
    temporary = tmp_path / "temporary"
    temporary.mkdir()
    with monkeypatch.context() as inside:
        inside.setattr(tempfile, "tempdir", str(temporary))
        assert [solved()["problem"] for _ in range(2)] == ["compiled", "compiled"]
    assert not [p for p in temporary.iterdir() if p.name.startswith("pendsim-build-")]
    monkeypatch.setenv(problem_cache.CACHE_ENV, "off")
    assert problem_cache.directory() is None
    assert solved()["problem"] == "compiled"
    collocation._problem.cache_clear()


def test_the_cache_of_compiled_problems_is_found_where_the_environment_says():
    from pendsim import problem_cache

    environment = {"HOME": "/home/someone"}
    with pytest.MonkeyPatch.context() as patch:
        patch.delenv(problem_cache.CACHE_ENV, raising=False)
        patch.delenv("XDG_CACHE_HOME", raising=False)
        patch.setenv("HOME", environment["HOME"])
        assert problem_cache.directory() == Path("/home/someone/.cache/pendsim")
        patch.setenv("XDG_CACHE_HOME", "/var/cache/me")
        assert problem_cache.directory() == Path("/var/cache/me/pendsim")
        patch.setenv(problem_cache.CACHE_ENV, "~/elsewhere")
        assert problem_cache.directory() == Path("/home/someone/elsewhere")
        patch.setenv(problem_cache.CACHE_ENV, " OFF ")
        assert problem_cache.directory() is None
        patch.setenv(problem_cache.CACHE_ENV, "")  # as if unset: never the working directory
        assert problem_cache.directory() == Path("/var/cache/me/pendsim")
    # the docs say where it is and when it prunes as the code does
    docs = (Path(__file__).resolve().parent.parent / "docs" / "swingups.md").read_text()
    assert f"`${problem_cache.CACHE_ENV}`" in docs
    assert f"`{problem_cache.CACHE_ENV}={problem_cache.OFF}`" in docs
    assert f"not loaded for {problem_cache.UNUSED_DAYS} days" in docs
    # a name is a hash of every part: any part changed, another name
    assert problem_cache.key("a", 1.0, (2,)) == problem_cache.key("a", 1.0, (2,))
    assert problem_cache.key("a", 1.0, (2,)) != problem_cache.key("a", 1.0 + 1e-15, (2,))
    assert problem_cache.key("ab", "c") != problem_cache.key("a", "bc")
