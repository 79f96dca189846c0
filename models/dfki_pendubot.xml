<!--
  pendsim · dfki_pendubot — DFKI's pendubot (the RealAIGym double pendulum, driven at the shoulder).
  Generated from pendsim.rigs.dfki_pendubot.Params by scripts/generate_models.py;
  do not edit. Where each number comes from: models/README.md; the rig itself: docs/rigs.md.

  State, MuJoCo order: qpos = [shoulder, elbow], qvel = [shoulder_dot, elbow_dot], which is
  DFKI's own x = (q1, q2, q̇1, q̇2).
    shoulder  q1 in rad, link 1 from hanging, counter-clockwise positive as seen by the
              cameras (they look along +y, so the hinge axis is −y).
    elbow     q2 in rad, link 2 relative to link 1.
  qpos = 0 is both links hanging; upright is q = (π, 0).

  Actuator `motor`: the shoulder torque in N·m, ctrlrange ±6 N·m; the elbow is passive.

  Friction: viscous b1 = 0, b2 = 0 N·m·s/rad as the joints' damping; dry
    cf·atan(100·q̇) with cf1 = 0, cf2 = 0 N·m in the numerics
    <joint>_atan_friction, applied by pendsim's runner (not by MuJoCo alone).

  Sensors: shoulder_encoder, elbow_encoder (jointpos; read exactly) and shoulder_rate, elbow_rate
    (jointvel, exact): the leaderboard's controllers see the whole state.

  Inertias: each link is its mass at its centre of mass (m1 = 0.5234602302310271 kg at r1 = 0.2 m,
    m2 = 0.6255677234174437 kg at r2 = 0.25569305436052964 m past the elbow at l1 = 0.2 m) with I − m·r²
    about that centre (0.010948790382272026 and 0.009970894693799519 kg·m²; DFKI's I1, I2 are about the joints).
    Rotor inertia Ir = 0 kg·m² through the gear gr = 6: the shoulder's armature
    gr²·Ir and the tendon rotor_2 (shoulder − gr·elbow) with armature Ir. A link inertia below
    m·r² goes onto the armatures (link2_deficit; models/README.md). Contacts are off.
-->
<mujoco model="dfki_pendubot">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.002" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <include file="common/visual.xml"/>
  <include file="common/assets.xml"/>
  <include file="common/scene.xml"/>

  <custom>
    <numeric name="shoulder_encoder_resolution" data="0"/>
    <numeric name="elbow_encoder_resolution" data="0"/>
    <numeric name="shoulder_rate_resolution" data="0"/>
    <numeric name="elbow_rate_resolution" data="0"/>
  </custom>

  <default>
    <geom contype="0" conaffinity="0"/>
    <site group="5" size="0.005"/>
    <default class="link">
      <joint type="hinge" axis="0 -1 0"/>
      <geom type="capsule"/>
    </default>
    <default class="mass">
      <geom type="sphere" material="yellow"/>
    </default>
  </default>

  <custom>
    <numeric name="shoulder_atan_friction" data="0 100"/>
    <numeric name="elbow_atan_friction" data="0 100"/>
  </custom>

  <worldbody>
    <geom name="stand" type="box" pos="0 0.08 0.33" size="0.03 0.015 0.33"
          material="metal"/>
    <geom name="motor" type="cylinder" fromto="0 0.065 0.66 0 0.015 0.66" size="0.04"
          material="dark"/>
    <camera name="fixed" pos="0 -1.8323880938411792 0.66" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <camera name="track" pos="0 -1.4159362543318201 0.66" xyaxes="1 0 0 0 0 1" fovy="45"/>

    <body name="link_1" pos="0 0 0.66" childclass="link">
      <joint name="shoulder" damping="0" armature="0"/>
      <inertial pos="0 0 -0.2" mass="0.5234602302310271" diaginertia="0.010948790382272026 0.010948790382272026 1e-12"/>
      <geom name="link_1" fromto="0 0 0 0 0 -0.2" size="0.012" material="blue"/>
      <geom name="link_1_mass" class="mass" pos="0 0 -0.2" size="0.03"/>
      <site name="elbow" pos="0 0 -0.2"/>

      <body name="link_2" pos="0 -0.04 -0.2">
        <joint name="elbow" damping="0" armature="0"/>
        <inertial pos="0 0 -0.25569305436052964" mass="0.6255677234174437" diaginertia="0.009970894693799519 0.009970894693799519 1e-12"/>
        <geom name="elbow_motor" type="cylinder" fromto="0 0.03 0 0 -0.01 0" size="0.035" material="dark"/>
        <geom name="link_2" fromto="0 0 0 0 0 -0.3" size="0.01" material="orange"/>
        <geom name="link_2_mass" class="mass" pos="0 0 -0.25569305436052964" size="0.025"/>
        <site name="tip" pos="0 0 -0.3"/>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="rotor_2" armature="0">
      <joint joint="shoulder" coef="1"/>
      <joint joint="elbow" coef="-6"/>
    </fixed>
    <fixed name="link2_deficit" armature="0">
      <joint joint="shoulder" coef="1"/>
      <joint joint="elbow" coef="-1"/>
    </fixed>
  </tendon>

  <actuator>
    <motor name="motor" joint="shoulder" gear="1" ctrlrange="-6 6"/>
  </actuator>

  <sensor>
    <jointpos name="shoulder_encoder" joint="shoulder"/>
    <jointpos name="elbow_encoder" joint="elbow"/>
    <jointvel name="shoulder_rate" joint="shoulder"/>
    <jointvel name="elbow_rate" joint="elbow"/>
  </sensor>

  <keyframe>
    <key name="hanging" qpos="0 0"/>
    <key name="upright" qpos="3.141592653589793 0"/>
  </keyframe>
</mujoco>
