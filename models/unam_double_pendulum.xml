<!--
  pendsim · unam_double_pendulum — UNAM's arm-driven double pendulum.
  Generated from pendsim.rigs.unam_double_pendulum.Params by scripts/generate_models.py;
  do not edit. Where each number comes from: models/README.md; the rig itself: docs/rigs.md.

  State, MuJoCo order: qpos = [shoulder, elbow], qvel = [shoulder_dot, elbow_dot].
    shoulder  θ1 in rad, link 1 from the downward vertical, counter-clockwise positive as seen
              by the cameras (they look along +y, so the hinge axis is −y): link 1's centre of
              mass is at (lc1·sin θ1, −lc1·cos θ1).
    elbow     γ = θ2 − θ1 in rad, link 2 relative to link 1 (what the elbow encoder measures);
              link 2's centre of mass is at (l1·sin θ1 + l2·sin θ2, −l1·cos θ1 − l2·cos θ2).
  qpos = 0 is both links hanging straight down. Thesis state order (θ1, θ̇1, θ2, θ̇2), θ2
  absolute: pendsim.rigs.unam_double_pendulum.RIG.to_report.

  Actuator `motor`: input the motor voltage V in volts, ctrlrange ±24 V (the power
    stage). The thesis's law τ = (ka/R)·V − (ka·kb/R)·θ̇1, with ka/R = 0.004691210655274235 N·m/V and
    ka·kb/R = 0.00026599164415404915 N·m·s/rad, has ka ≠ kb; it is
    a native dcmotor with K = kb = 0.0567 and R' = R·kb/ka = 12.086432302129369,
    since dcmotor gives τ = (K/R')·(V − K·θ̇1) with one constant.

  Friction (relative convention): b1 = 0.002 N·m·s/rad on the shoulder. Relative:
    b2 = 0.0002 on the elbow (a bearing's). Absolute (the thesis's Rayleigh function
    ½·b1·θ̇1² + ½·b2·θ̇2²): b2 on the fixed tendon link2_absolute (shoulder + elbow = θ2)
    instead, the elbow's own damping zero.

  Sensors: shoulder_encoder and elbow_encoder (jointpos), 1200 counts/rev
    (0.005235987755982988 rad) each: the custom numerics, for the runner.

  Inertias: both links are point masses at their centres of mass, as in the thesis
    (m1 = 0.065 kg at lc1 = 0.113 m, m2 = 0.025 kg at l2 = 0.173 m past the
    elbow at l1 = 0.15 m), each carrying 1e-12 kg·m² because MuJoCo refuses
    a smaller principal inertia. Visual geoms are massless and contacts are off.
-->
<mujoco model="unam_double_pendulum">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.78">
    <flag contact="disable"/>
  </option>
  <include file="common/visual.xml"/>
  <include file="common/assets.xml"/>
  <include file="common/scene.xml"/>

  <custom>
    <numeric name="shoulder_encoder_resolution" data="0.005235987755982988"/>
    <numeric name="elbow_encoder_resolution" data="0.005235987755982988"/>
  </custom>

  <default>
    <geom contype="0" conaffinity="0"/>
    <site group="5" size="0.005"/>
    <default class="link">
      <joint type="hinge" axis="0 -1 0"/>
      <geom type="capsule"/>
    </default>
    <default class="point_mass">
      <geom type="sphere" material="yellow"/>
    </default>
  </default>

  <worldbody>
    <geom name="stand" type="box" pos="0 0.06 0.2955" size="0.02 0.01 0.2955"
          material="metal"/>
    <geom name="motor" type="cylinder" fromto="0 0.045 0.591 0 0.01 0.591" size="0.025"
          material="dark"/>
    <camera name="fixed" pos="0 -1.6408202476668738 0.591" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <camera name="track" pos="0 -1.0855511283210622 0.591" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="link_1" pos="0 0 0.591" childclass="link">
      <joint name="shoulder" damping="0.002" frictionloss="0" solreffriction="0 -300"/>
      <inertial pos="0 0 -0.113" mass="0.065" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="link_1" fromto="0 0 0 0 0 -0.15" size="0.008" material="blue"/>
      <geom name="link_1_mass" class="point_mass" pos="0 0 -0.113" size="0.012"/>
      <site name="elbow" pos="0 0 -0.15"/>

      <body name="link_2" pos="0 -0.02 -0.15">
        <joint name="elbow" damping="0.0002" frictionloss="0" solreffriction="0 -300"/>
        <inertial pos="0 0 -0.173" mass="0.025" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="bearing" type="cylinder" fromto="0 0.012 0 0 -0.012 0" size="0.012" material="dark"/>
        <geom name="link_2" fromto="0 0 0 0 0 -0.235" size="0.006" material="orange"/>
        <geom name="link_2_mass" class="point_mass" pos="0 0 -0.173" size="0.01"/>
        <site name="tip" pos="0 0 -0.24100000000000002"/>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="link2_absolute" damping="0">
      <joint joint="shoulder" coef="1"/>
      <joint joint="elbow" coef="1"/>
    </fixed>
  </tendon>

  <actuator>
    <dcmotor name="motor" joint="shoulder" motorconst="0.0567"
             resistance="12.086432302129369" ctrlrange="-24 24"/>
  </actuator>

  <sensor>
    <jointpos name="shoulder_encoder" joint="shoulder"/>
    <jointpos name="elbow_encoder" joint="elbow"/>
  </sensor>

  <keyframe>
    <key name="down_down" qpos="0 0"/>
    <key name="up_up" qpos="3.141592653589793 0"/>
    <key name="down_up" qpos="0 3.141592653589793"/>
    <key name="up_down" qpos="3.141592653589793 -3.141592653589793"/>
  </keyframe>
</mujoco>
