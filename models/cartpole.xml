<!--
  pendsim · cartpole — belt-driven cart-pole (Arduino rig).
  Generated from pendsim.rigs.cartpole.Params by scripts/generate_models.py; do not edit.
  Where each number comes from: models/README.md; the rig itself: docs/rigs.md.

  State, MuJoCo order: qpos = [slider, hinge], qvel = [slider_dot, hinge_dot].
    slider  cart position x in m; 0 at the rail centre, + to the right (+x).
            Travel ±0.16 m, hard end stops modelled as the joint's limited range.
    hinge   pendulum angle θ in rad; 0 = upright; positive rotation about +y, so the
            point mass sits at (x + l·sin θ, l·cos θ), as the report writes it
            (the cameras look along +y: positive θ leans the pole to +x).
  Report state order (x, ẋ, θ, θ̇): pendsim.rigs.cartpole.RIG.to_report.

  Actuator `motor`: input the motor voltage V in volts, ctrlrange ±12 V (the supply).
    The report's drive law F = c_u·V − c_v·ẋ, with c_u = 3.7049999999999996 N/V and
    c_v = 53.60279999999999 N·s/m from pendsim.rigs.cartpole.model.drive_constants, is
    a native dcmotor with K = c_v/c_u = 14.467692307692307 and R' = c_v/c_u² = 3.904910204505346,
    since dcmotor gives F = (K/R')·(V − K·ẋ).

  Sensors: slider_encoder and hinge_encoder (jointpos). MuJoCo does not quantise; the
    encoder resolutions (4.324324324324324e-05 m and 0.002617993877991494 rad
    per count, ×4 decoding included) are the custom numerics, for the runner.

  Inertias: cart M = 0.1 kg; the pendulum is a point mass m = 0.5 kg at
    l = 0.4 m (rod mass neglected), carrying 1e-12 kg·m² because MuJoCo
    refuses a smaller principal inertia. Visual geoms are massless and contacts are off.
-->
<mujoco model="cartpole">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <include file="common/visual.xml"/>
  <include file="common/assets.xml"/>
  <include file="common/scene.xml"/>

  <custom>
    <numeric name="slider_encoder_resolution" data="4.324324324324324e-05"/>
    <numeric name="hinge_encoder_resolution" data="0.002617993877991494"/>
  </custom>

  <default>
    <geom contype="0" conaffinity="0"/>
    <site group="5" size="0.005"/>
    <default class="stop">
      <geom type="box" size="0.006 0.02 0.025" material="stop"/>
    </default>
    <default class="post">
      <geom type="cylinder" size="0.008" material="metal"/>
    </default>
  </default>

  <worldbody>
    <geom name="rail" type="box" pos="0 0 0.5700000000000001" size="0.20600000000000002 0.012 0.008"
          material="metal"/>
    <geom name="stop_left" class="stop" pos="-0.196 0 0.5700000000000001"/>
    <geom name="stop_right" class="stop" pos="0.196 0 0.5700000000000001"/>
    <geom name="post_left" class="post" fromto="-0.196 0.03 0 -0.196 0.03 0.5700000000000001"/>
    <geom name="post_right" class="post" fromto="0.196 0.03 0 0.196 0.03 0.5700000000000001"/>
    <camera name="fixed" pos="0 -1.207710334577141 0.5700000000000001" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="cart" pos="0 0 0.5700000000000001">
      <joint name="slider" type="slide" axis="1 0 0" range="-0.16 0.16" frictionloss="0" solreffriction="0 -5000"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-05 1e-05 1e-05"/>
      <geom name="cart" type="box" size="0.03 0.02 0.015" material="blue"/>
      <camera name="track" mode="track" pos="0 -1.166065150626205 0" xyaxes="1 0 0 0 0 1"
              fovy="45"/>

      <body name="pole" pos="0 -0.03 0">
        <joint name="hinge" type="hinge" axis="0 1 0" frictionloss="0" solreffriction="0 -5000"/>
        <inertial pos="0 0 0.4" mass="0.5" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 0.4" size="0.005" material="orange"/>
        <geom name="bob" type="sphere" pos="0 0 0.4" size="0.02" material="yellow"/>
        <site name="tip" pos="0 0 0.42000000000000004"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <dcmotor name="motor" joint="slider" motorconst="14.467692307692307"
             resistance="3.904910204505346" ctrlrange="-12 12"/>
  </actuator>

  <sensor>
    <jointpos name="slider_encoder" joint="slider"/>
    <jointpos name="hinge_encoder" joint="hinge"/>
  </sensor>

  <keyframe>
    <key name="up" qpos="0 0"/>
    <key name="down" qpos="0 3.141592653589793"/>
  </keyframe>
</mujoco>
