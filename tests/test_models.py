"""Every rig's MJCF: generated from Params, shipped as generated, named, framed by its cameras."""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from pendsim import rigs
from pendsim.assets import COMMON_FILES, common_includes, model_path, models_dir
from pendsim.mjcf import ASPECT
from pendsim.mjstate import get_state, set_state
from tests.conftest import SYSTEM_NAMES, param_cases, random_state

# The generated XML prints every number as the shortest text that reads back as the same
# double, so a model compiled from the shipped file and one built from Params are equal up to
# the compiler's own arithmetic on them (inertia frames, lengths): a few ulps.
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
def test_shipped_xml_is_what_the_generator_writes(system):
    # Params is the one source: the shipped file is the generator's text for the defaults.
    # If this fails, run `python scripts/generate_models.py`.
    module = rigs.get(system)
    shipped = model_path(f"{system}.xml").read_text(encoding="utf-8")
    assert shipped == module.mjcf(module.Params())


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_shipped_file_compiles_to_the_model_pendsim_builds(system):
    module = rigs.get(system)
    shipped = mujoco.MjModel.from_xml_path(str(model_path(f"{system}.xml")))
    built = module.build_model()
    shipped_arrays, built_arrays = _model_arrays(shipped), _model_arrays(built)
    assert shipped_arrays.keys() == built_arrays.keys()
    for name, value in shipped_arrays.items():
        np.testing.assert_allclose(
            built_arrays[name], value, rtol=XML_RTOL, atol=1e-15, err_msg=name
        )


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_shared_parts_are_included_not_copied(system):
    text = model_path(f"{system}.xml").read_text(encoding="utf-8")
    for name in COMMON_FILES:
        assert f'<include file="{name}"/>' in text
    for element in ("<visual>", "<texture", 'name="floor"', "<light"):
        assert element not in text, f"{element} belongs in models/common/"
    assert set(common_includes()) == set(COMMON_FILES)
    assert sorted(p.name for p in (models_dir() / "common").glob("*.xml")) == sorted(
        n.split("/")[1] for n in COMMON_FILES
    )


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_default_classes_carry_the_repeated_attributes(system):
    text = model_path(f"{system}.xml").read_text(encoding="utf-8")
    classes = set(re.findall(r'<default class="(\w+)">', text))
    used = set(re.findall(r'<(?!default)\w+[^>]*?\b(?:child)?class="(\w+)"', text))
    assert classes, "the rig declares default classes"
    assert classes == used, f"declared {sorted(classes)}, used {sorted(used)}"


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_keyframes_are_the_declared_equilibria_and_are_at_rest(system):
    module = rigs.get(system)
    model = module.build_model()
    rig = module
    assert [model.key(i).name for i in range(model.nkey)] == list(rig.equilibria)
    data = mujoco.MjData(model)
    for name, pose in rig.equilibria.items():
        x = module.equilibrium_state(name)
        np.testing.assert_array_equal(x[: len(pose)], [pose[j] for j in rig.joint_names])
        mujoco.mj_resetDataKeyframe(model, data, model.key(name).id)
        mujoco.mj_forward(model, data)
        # at rest with zero input: sin(π) in floating point leaves ~1e-16·g/l of acceleration
        assert np.max(np.abs(data.qacc)) < 1e-12, name


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_changed_parameters_change_the_generated_model(system):
    module = rigs.get(system)
    _, params = param_cases(module)[1]  # a ±30 % draw of every real parameter
    nominal, drawn = module.build_model(), module.build_model(params)
    changed = [
        name
        for name, value in _model_arrays(nominal).items()
        if not np.allclose(_model_arrays(drawn)[name], value)
    ]
    for field in ("body_mass", "opt.gravity"):
        assert field in changed, field


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_names_the_rest_of_pendsim_relies_on(system):
    module = rigs.get(system)
    rig = module
    model = module.build_model()
    joints = tuple(model.joint(i).name for i in range(model.njnt))
    assert joints == rig.joint_names
    assert tuple(model.actuator(i).name for i in range(model.nu)) == (rig.actuator,)
    assert model.joint(model.actuator(rig.actuator).trnid[0]).name == rig.actuated
    sensors = tuple(model.sensor(i).name for i in range(model.nsensor))
    assert sensors == rig.sensors
    for joint in rig.joints:
        sensor = model.sensor(joint.sensor)
        assert sensor.type[0] == mujoco.mjtSensor.mjSENS_JOINTPOS
        assert model.joint(sensor.objid[0]).name == joint.name
        kind = mujoco.mjtJoint.mjJNT_SLIDE if joint.kind == "slide" else mujoco.mjtJoint.mjJNT_HINGE
        assert model.joint(joint.name).type[0] == kind
    assert {"fixed", "track"} == {model.camera(i).name for i in range(model.ncam)}
    for site in rig.tips:
        model.site(site)  # KeyError if the declared tip is missing
    for obj, count in (
        (mujoco.mjtObj.mjOBJ_BODY, model.nbody),
        (mujoco.mjtObj.mjOBJ_GEOM, model.ngeom),
        (mujoco.mjtObj.mjOBJ_SITE, model.nsite),
        (mujoco.mjtObj.mjOBJ_TENDON, model.ntendon),
        (mujoco.mjtObj.mjOBJ_CAMERA, model.ncam),
    ):
        for i in range(1 if obj == mujoco.mjtObj.mjOBJ_BODY else 0, count):
            assert mujoco.mj_id2name(model, obj, i), f"{obj} {i} has no name"


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_ctrlrange_is_the_rigs_limit_and_physics_is_rk4_at_1ms(system):
    # every rig at 1 ms, but one whose benchmark steps RK4 once per control period
    module = rigs.get(system)
    params = module.Params()
    model = module.build_model(params)
    actuator = model.actuator(module.actuator)
    np.testing.assert_array_equal(actuator.ctrlrange, [-params.u_max, params.u_max])
    assert bool(actuator.ctrllimited[0])
    assert model.opt.timestep in (1e-3, module.control_period)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


@pytest.mark.parametrize("system", ["cartpole", "double_cartpole"])
def test_cart_travel_is_a_limited_joint(system):
    module = rigs.get(system)
    model = module.build_model()
    slider = model.joint(module.cart.name)
    assert bool(slider.limited[0])
    half = module.Params().travel / 2
    np.testing.assert_allclose(slider.range, [-half, half])


@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_encoder_resolutions_are_in_the_model(system):
    module = rigs.get(system)
    model = module.build_model()
    for sensor, step in module.encoder_resolutions(module.Params()).items():
        assert model.numeric(f"{sensor}_resolution").data[0] == pytest.approx(step, rel=1e-15)


# --- cameras: every state a rig can reach stays in the frame -------------------------------

FRAME_EDGE = 1.0  # normalised image coordinates run from −1 to 1 across the frame


def project(model: mujoco.MjModel, data: mujoco.MjData, camera: str, point: np.ndarray):
    """``point`` (world) in the camera's normalised image coordinates ``(x, y)`` in [−1, 1]
    inside the frame, for the default 4:3 video, and its depth in front of the camera. A
    MuJoCo camera looks along its frame's −z with +y up; ``cam_xmat`` holds its axes."""
    cam = data.camera(camera)
    local = cam.xmat.reshape(3, 3).T @ (point - cam.xpos)
    depth = -local[2]
    half_height = np.tan(np.radians(model.camera(camera).fovy[0]) / 2)
    return local[0] / depth / (half_height * ASPECT), local[1] / depth / half_height, depth


def reachable_states(module, model, rng: np.random.Generator, count: int) -> np.ndarray:
    """States over the whole reach: every angle, the cart anywhere including its end stops."""
    states = [random_state(module, model, rng) for _ in range(count)]
    if module.cart is not None:
        half = model.joint(module.cart.name).range[1]
        for x in (-half, half):
            for angle in np.linspace(-np.pi, np.pi, 13):
                state = np.zeros(2 * len(module.joints))
                state[0] = x
                state[1 : len(module.joints)] = angle
                states.append(state)
    return np.array(states)


def tips_in_frame(module, model, states: np.ndarray, camera: str) -> float:
    """The largest |normalised image coordinate| of any tip over ``states``."""
    from pendsim.mjstate import StateMap

    data = mujoco.MjData(model)
    names = StateMap.of(model)
    worst = 0.0
    for state in states:
        names.set(data, state)
        mujoco.mj_forward(model, data)
        for site in module.tips:
            x, y, depth = project(model, data, camera, data.site(site).xpos)
            assert depth > 0, "behind the camera"
            worst = max(worst, abs(x), abs(y))
    return worst


@pytest.mark.parametrize("camera", ["track", "fixed"])
@pytest.mark.parametrize("system", SYSTEM_NAMES)
def test_cameras_frame_the_whole_pendulum_in_every_reachable_state(system, camera):
    module = rigs.get(system)
    model = module.build_model()
    states = reachable_states(module, model, np.random.default_rng(5), 200)
    # the generator frames the reach circle with a 15 % margin: tips stay inside 1/1.15 of
    # the half-frame (the cart rigs' pendulums swing 3–5 cm in front of the rail, nearer the
    # camera, which adds a few per cent)
    assert tips_in_frame(module, model, states, camera) < FRAME_EDGE


@pytest.mark.slow
def test_the_swingup_video_keeps_the_pendulum_in_frame():
    # The run the camera fix was for: the cart-pole swinging up from hanging, every sample.
    from pendsim.scenarios import run_scenario

    module = rigs.get("cartpole")
    result = run_scenario("cartpole", "swingup_energy", duration=25.0)
    model = module.build_model()
    assert tips_in_frame(module, model, result.trajectory.states[::20], "track") < FRAME_EDGE


@pytest.mark.parametrize("name", SYSTEM_NAMES)
def test_the_physics_model_steps_as_the_rig_does_without_its_textures(name):
    # physics_model drops the sky and floor textures (drawing only): no texture left, and
    # 200 steps from one random state and input are the full model's bit for bit.
    module = rigs.get(name)
    full, bare = module.build_model(), module.physics_model()
    assert full.ntex > 0
    assert bare.ntex == 0
    x = random_state(module, full, np.random.default_rng(2))
    runs = []
    for model in (full, bare):
        data = mujoco.MjData(model)
        set_state(model, data, x, [0.3])
        mujoco.mj_step(model, data, 200)
        runs.append(get_state(model, data))
    np.testing.assert_array_equal(*runs)
