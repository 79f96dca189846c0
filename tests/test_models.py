"""The MJCF of each rig against its parameter set and the spec's conventions."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from pendsim import systems
from pendsim.assets import model_path
from pendsim.systems._common import POINT_MASS_INERTIA
from tests.conftest import SYSTEM_NAMES, random_state

# The shipped XML prints numbers to 17 significant digits; parsing them back is exact to
# ~1 ulp, and a few compiled quantities (inertia frames, lengths) add a few ulps of arithmetic.
XML_RTOL = 1e-12
# Everything printed, cached or derived from the model but not from the parameters.
_SKIP_FIELDS = {"name_", "names", "text_data", "paths", "signature", "plugin", "buffer"}


def _model_arrays(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    arrays = {}
    for name in dir(model):
        if name.startswith("_") or any(name.startswith(s) for s in _SKIP_FIELDS):
            continue
        value = getattr(model, name)
        if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
            arrays[name] = value
    arrays["opt.gravity"] = model.opt.gravity
    arrays["opt.timestep"] = np.array([model.opt.timestep])
    arrays["opt.integrator"] = np.array([model.opt.integrator])
    return arrays


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_shipped_xml_is_the_default_parameter_set(system):
    module = systems.get(system)
    shipped = mujoco.MjModel.from_xml_path(str(model_path(module.MODEL_FILE)))
    built = module.build_model()
    shipped_arrays, built_arrays = _model_arrays(shipped), _model_arrays(built)
    assert shipped_arrays.keys() == built_arrays.keys()
    for name, value in shipped_arrays.items():
        np.testing.assert_allclose(
            built_arrays[name], value, rtol=XML_RTOL, atol=1e-15, err_msg=name
        )


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_names_the_rest_of_pendsim_relies_on(system):
    module = systems.get(system)
    model = module.build_model()
    expected_joints = {
        "cartpole": ("slider", "hinge"),
        "double_cartpole": ("slider", "hinge_1", "hinge_2"),
        "unam_double_pendulum": ("shoulder", "elbow"),
    }[system]
    joints = tuple(model.joint(i).name for i in range(model.njnt))
    assert joints == expected_joints == module.JOINTS
    assert model.nu == 1
    assert model.actuator(0).name == {"double_cartpole": "force"}.get(system, "motor")
    sensors = tuple(model.sensor(i).name for i in range(model.nsensor))
    assert sensors == module.SENSORS
    for sensor in sensors:
        assert model.sensor(sensor).type[0] == mujoco.mjtSensor.mjSENS_JOINTPOS
    cameras = {model.camera(i).name for i in range(model.ncam)}
    assert {"fixed", "track"} <= cameras
    for i in range(model.ncam):
        assert model.camera(i).name, "every camera is named"
    for obj, count in (
        (mujoco.mjtObj.mjOBJ_BODY, model.nbody),
        (mujoco.mjtObj.mjOBJ_GEOM, model.ngeom),
        (mujoco.mjtObj.mjOBJ_TENDON, model.ntendon),
    ):
        for i in range(1 if obj == mujoco.mjtObj.mjOBJ_BODY else 0, count):
            assert mujoco.mj_id2name(model, obj, i), f"{obj} {i} has no name"


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_ctrlrange_is_the_rigs_limit_and_physics_is_rk4_at_1ms(system):
    module = systems.get(system)
    params = module.Params()
    model = module.build_model(params)
    limit = params.u_max if system == "double_cartpole" else params.V_max
    np.testing.assert_array_equal(model.actuator(module.ACTUATOR).ctrlrange, [-limit, limit])
    assert bool(model.actuator(module.ACTUATOR).ctrllimited[0])
    assert model.opt.timestep == 1e-3
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


@pytest.mark.parametrize("system", ["cartpole", "double_cartpole"])
def test_cart_travel_is_a_limited_joint(system):
    module = systems.get(system)
    model = module.build_model()
    slider = model.joint("slider")
    assert bool(slider.limited[0])
    np.testing.assert_allclose(
        slider.range, [-module.Params().travel / 2, module.Params().travel / 2]
    )


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_visual_geoms_carry_no_mass(system):
    module = systems.get(system)
    params = module.Params()
    model = module.build_model(params)
    moving = model.body_mass[1:].sum()
    documented = {
        "cartpole": params.M + params.m if system == "cartpole" else 0,
        "double_cartpole": getattr(params, "m0", 0) + params.m1 + params.m2
        if system == "double_cartpole"
        else 0,
        "unam_double_pendulum": params.m1 + params.m2 if system == "unam_double_pendulum" else 0,
    }[system]
    assert moving == pytest.approx(documented, rel=1e-15)


def test_unam_links_are_point_masses():
    p = systems.unam_double_pendulum.Params()
    model = systems.unam_double_pendulum.build_model(p)
    for body, mass in (("link_1", p.m1), ("link_2", p.m2)):
        assert model.body(body).mass[0] == mass
        np.testing.assert_array_equal(model.body(body).inertia, [POINT_MASS_INERTIA] * 3)
    np.testing.assert_allclose(model.body("link_1").ipos, [0, 0, -p.lc1], rtol=1e-15)
    np.testing.assert_allclose(model.body("link_2").ipos, [0, 0, -p.l2], rtol=1e-15)
    assert model.body("link_2").pos[2] == pytest.approx(-p.l1, rel=1e-15)


def test_double_cartpole_poles_are_uniform_rods():
    p = systems.double_cartpole.Params()
    model = systems.double_cartpole.build_model(p)
    for body, mass, length in (("pole_1", p.m1, p.L1), ("pole_2", p.m2, p.L2)):
        # about the hinge axis (y): m·L²/12 about the centre of mass at L/2
        b = model.body(body)
        assert b.mass[0] == mass
        np.testing.assert_allclose(b.ipos, [0, 0, length / 2], rtol=1e-15)
        # the compiler may diagonalise into another axis order; the moments are what matter
        np.testing.assert_allclose(
            np.sort(b.inertia),
            np.sort([mass * length**2 / 12] * 2 + [POINT_MASS_INERTIA]),
            rtol=1e-12,
        )


# COM positions against the spec's formulas: exact up to the float arithmetic of the
# kinematic chain (a few ulps of O(1) numbers).
COM_ATOL = 1e-14


def _spec_centres(system: str, p, x_report: np.ndarray) -> dict[str, tuple[float, float]]:
    s, c = np.sin, np.cos
    if system == "cartpole":
        x, _, th, _ = x_report
        return {"pole": (x + p.l * s(th), p.l * c(th))}
    if system == "double_cartpole":
        x, t1, t2 = x_report[:3]
        return {
            "pole_1": (x + p.L1 / 2 * s(t1), p.L1 / 2 * c(t1)),
            "pole_2": (x + p.L1 * s(t1) + p.L2 / 2 * s(t2), p.L1 * c(t1) + p.L2 / 2 * c(t2)),
        }
    t1, _, t2, _ = x_report
    return {
        "link_1": (p.lc1 * s(t1), -p.lc1 * c(t1)),
        "link_2": (p.l1 * s(t1) + p.l2 * s(t2), -p.l1 * c(t1) - p.l2 * c(t2)),
    }


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_centres_of_mass_follow_the_spec_formulas(system):
    module = systems.get(system)
    p = module.Params()
    model = module.build_model(p)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(7)
    pivot = (
        model.body("cart").pos
        if "cart" in {model.body(i).name for i in range(model.nbody)}
        else model.body("link_1").pos
    )
    for _ in range(20):
        x = random_state(module, model, rng)
        n = len(module.JOINTS)
        for i, joint in enumerate(module.JOINTS):
            data.joint(joint).qpos[0] = x[i]
        mujoco.mj_kinematics(model, data)
        for body, (cx, cz) in _spec_centres(system, p, module.to_report(x)).items():
            xipos = data.body(body).xipos
            np.testing.assert_allclose(
                [xipos[0] - pivot[0], xipos[2] - pivot[2]], [cx, cz], atol=COM_ATOL, err_msg=body
            )
        assert n == len(x) // 2


def _actuator_force(module, model, qvel: float, ctrl: float) -> float:
    # The generalised force the actuator puts on its joint (gear included), N or N·m.
    data = mujoco.MjData(model)
    joint = model.joint(model.actuator(module.ACTUATOR).trnid[0]).name
    data.joint(joint).qvel[0] = qvel
    data.actuator(module.ACTUATOR).ctrl[0] = ctrl
    mujoco.mj_forward(model, data)
    return float(data.joint(joint).qfrc_actuator[0])


# The actuator force is a product and a sum of O(10) numbers: a few ulps.
DRIVE_RTOL = 1e-13


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_cartpole_drive_law_is_the_reports(seed):
    rng = np.random.default_rng(seed)
    p = systems.cartpole.Params().replace(
        Kb=0.0308 * rng.uniform(0.7, 1.3), B=3e-4 * rng.uniform(0.7, 1.3)
    )
    model = systems.cartpole.build_model(p)
    c_u = p.Kp * (p.M + p.m) * p.r / (p.J + p.r**2)
    c_v = (p.R * p.B + p.Kp * p.Kb) * (p.M + p.m) / (p.J + p.r**2)
    for _ in range(5):
        v, xdot = rng.uniform(-12, 12), rng.uniform(-1, 1)
        assert _actuator_force(systems.cartpole, model, xdot, v) == pytest.approx(
            c_u * v - c_v * xdot, rel=DRIVE_RTOL
        )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_unam_torque_law_keeps_ka_and_kb_apart(seed):
    rng = np.random.default_rng(seed)
    p = systems.unam_double_pendulum.Params()
    assert p.ka != p.kb
    model = systems.unam_double_pendulum.build_model(p)
    for _ in range(5):
        v, w = rng.uniform(-24, 24), rng.uniform(-20, 20)
        expected = (p.ka / p.R) * v - (p.ka * p.kb / p.R) * w
        assert _actuator_force(systems.unam_double_pendulum, model, w, v) == pytest.approx(
            expected, rel=DRIVE_RTOL
        )
    # MuJoCo's dcmotor would use sqrt(ka·kb) if handed both constants; the model does not.
    naive = np.sqrt(p.ka * p.kb) / p.R
    assert model.actuator("motor").gainprm[1] / model.actuator("motor").gainprm[0] != pytest.approx(
        naive
    )


@pytest.mark.parametrize("system", ["cartpole", "unam_double_pendulum"])
def test_without_back_emf_the_drive_is_a_pure_gain(system):
    module = systems.get(system)
    p = module.Params().replace(**({"Kb": 0.0, "B": 0.0} if system == "cartpole" else {"kb": 0.0}))
    model = module.build_model(p)
    gain = p.Kp * (p.M + p.m) * p.r / (p.J + p.r**2) if system == "cartpole" else p.ka / p.R
    assert _actuator_force(module, model, 0.7, 3.0) == pytest.approx(3.0 * gain, rel=DRIVE_RTOL)


def test_changed_parameters_reach_the_model_without_touching_files():
    p = systems.unam_double_pendulum.Params()
    changed = p.replace(m1=p.m1 * 1.1, g=9.81, encoder_cpr=4096)
    model = systems.unam_double_pendulum.build_model(changed)
    assert model.body("link_1").mass[0] == pytest.approx(p.m1 * 1.1, rel=1e-15)
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.81])
    assert model.numeric("shoulder_encoder_resolution").data[0] == pytest.approx(2 * np.pi / 4096)
    cart = systems.cartpole.build_model(systems.cartpole.Params(l=0.5))
    assert cart.body("pole").ipos[2] == pytest.approx(0.5)


def test_absolute_damping_moves_b2_onto_the_tendon():
    module = systems.unam_double_pendulum
    p = module.Params()
    relative = module.build_model(p)
    absolute = module.build_model(p.replace(damping_convention="absolute"))
    assert relative.dof_damping[relative.joint("elbow").dofadr[0]] == p.b2
    assert relative.tendon_damping[relative.tendon("link2_absolute").id] == 0.0
    assert absolute.dof_damping[absolute.joint("elbow").dofadr[0]] == 0.0
    assert absolute.tendon_damping[absolute.tendon("link2_absolute").id] == p.b2
    assert absolute.dof_damping[absolute.joint("shoulder").dofadr[0]] == p.b1


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_encoder_resolutions_are_in_the_model(system):
    module = systems.get(system)
    model = module.build_model()
    for sensor, step in module.encoder_resolutions(module.Params()).items():
        assert model.numeric(f"{sensor}_resolution").data[0] == pytest.approx(step, rel=1e-15)
    expected = {  # the documents' resolutions, ×4 decoding where the spec says so
        "cartpole": {"hinge_encoder": 2 * np.pi / 2400, "slider_encoder": 0.32 / 7400},
        "unam_double_pendulum": {
            "shoulder_encoder": np.radians(0.3),
            "elbow_encoder": np.radians(0.3),
        },
    }.get(system, {})
    for sensor, step in expected.items():
        assert module.encoder_resolutions(module.Params())[sensor] == pytest.approx(step, rel=1e-12)
