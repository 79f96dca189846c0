<!--
  pendsim · double_cartpole — double inverted pendulum on a cart.
  Generated from pendsim.rigs.double_cartpole.Params by scripts/generate_models.py; do not
  edit. Where each number comes from: models/README.md; the rig itself: docs/rigs.md.

  State, MuJoCo order: qpos = [slider, hinge_1, hinge_2], qvel = [slider_dot, hinge_1_dot,
  hinge_2_dot].
    slider   cart position x in m; 0 at the rail centre, + to the right (+x). Travel ±1 m
             (pendsim's choice; the report gives no rail), end stops as the joint's range.
    hinge_1  lower pole θ1 in rad from the upward vertical, positive about +y (leaning to +x).
    hinge_2  φ = θ2 − θ1 in rad: the upper pole relative to the lower (what the middle
             encoder measures); θ2, the report's absolute angle, is θ1 + φ.
  Report state order (x, θ1, θ2, ẋ, θ̇1, θ̇2): pendsim.rigs.double_cartpole.RIG.to_report.

  Actuator `force`: a horizontal force u on the cart in N (gear 1), ctrlrange ±20 N
    (pendsim's choice, a bench belt drive; the report gives no limit). No friction anywhere.

  Sensors: slider_encoder (0.0001 m steps), hinge_1_encoder and
    hinge_2_encoder (0.0015339807878856412 rad per count, 1024 lines ×4),
    jointpos; the resolutions are the custom numerics, for the runner.

  Inertias: cart m0 = 1 kg; each pole a uniform rod, centre of mass at mid-length and
    m·L²/12 about it (m1 = 0.4 kg, L1 = 0.2 m; m2 = 0.2 kg, L2 = 0.4 m), with
    1e-12 kg·m² about its own axis (MuJoCo's floor). Visual geoms are massless
    and contacts are off.
-->
<mujoco model="double_cartpole">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.8">
    <flag contact="disable"/>
  </option>
  <include file="common/visual.xml"/>
  <include file="common/assets.xml"/>
  <include file="common/scene.xml"/>

  <custom>
    <numeric name="slider_encoder_resolution" data="0.0001"/>
    <numeric name="hinge_1_encoder_resolution" data="0.0015339807878856412"/>
    <numeric name="hinge_2_encoder_resolution" data="0.0015339807878856412"/>
  </custom>

  <default>
    <geom contype="0" conaffinity="0"/>
    <site group="5" size="0.005"/>
    <default class="stop">
      <geom type="box" size="0.01 0.03 0.04" material="stop"/>
    </default>
    <default class="post">
      <geom type="cylinder" size="0.012" material="metal"/>
    </default>
    <default class="hub">
      <geom type="cylinder" fromto="0 -0.015 0 0 0.015 0" material="dark"/>
    </default>
  </default>

  <worldbody>
    <geom name="rail" type="box" pos="0 0 0.7590000000000001" size="1.08 0.015 0.01"
          material="metal"/>
    <geom name="stop_left" class="stop" pos="-1.07 0 0.7590000000000001"/>
    <geom name="stop_right" class="stop" pos="1.07 0 0.7590000000000001"/>
    <geom name="post_left" class="post" fromto="-1.07 0.04 0 -1.07 0.04 0.7590000000000001"/>
    <geom name="post_right" class="post" fromto="1.07 0.04 0 1.07 0.04 0.7590000000000001"/>
    <camera name="fixed" pos="0 -3.3503550488527925 0.7590000000000001" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="cart" pos="0 0 0.7590000000000001">
      <joint name="slider" type="slide" axis="1 0 0" range="-1 1" frictionloss="0" solreffriction="0 -300"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.001 0.001 0.001"/>
      <geom name="cart" type="box" size="0.07 0.04 0.03" material="blue"/>
      <camera name="track" mode="track" pos="0 -1.6907944684079972 0" xyaxes="1 0 0 0 0 1"
              fovy="45"/>

      <body name="pole_1" pos="0 -0.05 0">
        <joint name="hinge_1" type="hinge" axis="0 1 0" frictionloss="0" solreffriction="0 -300"/>
        <inertial pos="0 0 0.1" mass="0.4"
                  diaginertia="0.0013333333333333337 0.0013333333333333337 1e-12"/>
        <geom name="pole_1" type="capsule" fromto="0 0 0 0 0 0.2" size="0.012"
              material="orange"/>
        <geom name="hub_1" class="hub" size="0.018"/>
        <site name="elbow" pos="0 0 0.2"/>

        <body name="pole_2" pos="0 -0.03 0.2">
          <joint name="hinge_2" type="hinge" axis="0 1 0" frictionloss="0" solreffriction="0 -300"/>
          <inertial pos="0 0 0.2" mass="0.2"
                    diaginertia="0.0026666666666666674 0.0026666666666666674 1e-12"/>
          <geom name="pole_2" type="capsule" fromto="0 0 0 0 0 0.4" size="0.009"
                material="green"/>
          <geom name="hub_2" class="hub" size="0.015"/>
          <site name="tip" pos="0 0 0.40900000000000003"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="force" joint="slider" gear="1" ctrlrange="-20 20"/>
  </actuator>

  <sensor>
    <jointpos name="slider_encoder" joint="slider"/>
    <jointpos name="hinge_1_encoder" joint="hinge_1"/>
    <jointpos name="hinge_2_encoder" joint="hinge_2"/>
  </sensor>

  <keyframe>
    <key name="up" qpos="0 0 0"/>
    <key name="down" qpos="0 3.141592653589793 0"/>
  </keyframe>
</mujoco>
