<!--
  pendsim · unam_double_pendulum — UNAM's arm-driven double pendulum, ../shared/spec/systems.md §3.

  State, MuJoCo order: qpos = [shoulder, elbow], qvel = [shoulder_dot, elbow_dot].
    shoulder  θ1 in rad, link 1 from the downward vertical, counter-clockwise positive as seen by the
              cameras (they look along +y, so the hinge axis is −y): link 1's centre of mass is at
              (lc1·sin θ1, −lc1·cos θ1).
    elbow     γ = θ2 − θ1 in rad, link 2 relative to link 1 (what the elbow encoder measures); link 2's
              centre of mass is at (l1·sin θ1 + l2·sin θ2, −l1·cos θ1 − l2·cos θ2).
  qpos = 0 is both links hanging straight down. Thesis state order (θ1, θ̇1, θ2, θ̇2), θ2 absolute,
  is mapped by pendsim.systems.unam_double_pendulum.to_report.

  Actuator `motor`: input the motor voltage V in volts, ctrlrange ±24 V (the power stage).
    The thesis's law τ = (ka/R)·V − (ka·kb/R)·θ̇1 has ka ≠ kb; a native dcmotor gives
    τ = (K/R')·(V − K·θ̇1) with one constant, so it is given K = kb and R' = R·kb/ka, which
    reproduces both coefficients exactly. pendsim.systems.unam_double_pendulum.dcmotor_constants()
    computes them; the numbers below are its output for the documented ka, kb, R
    (tests/test_models.py holds them).

  Friction: viscous, as joint damping: b1 on the shoulder, b2 on the elbow (relative velocity, what
    a bearing does). The fixed tendon `link2_absolute` (shoulder + elbow = θ2) carries no damping
    here; the parameter set's damping_convention="absolute" moves b2 onto it (and zeroes the
    elbow's), which is the thesis's Rayleigh function ½·b1·θ̇1² + ½·b2·θ̇2².

  Sensors: shoulder_encoder and elbow_encoder (jointpos), 1200 counts/rev (0.3°) each, the
    resolutions being the custom numerics below.

  Inertias: both links are point masses at their centres of mass, as in the thesis. MuJoCo refuses
    a principal inertia below mjMINVAL, so each carries 1e-12 kg·m² (about 1e-9 of m·l²). Visual
    geoms are massless and contacts are off.
-->
<mujoco model="unam_double_pendulum">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.78">
    <flag contact="disable"/>
  </option>

  <custom>
    <numeric name="shoulder_encoder_resolution" data="0.005235987755982988"/>
    <numeric name="elbow_encoder_resolution" data="0.005235987755982988"/>
  </custom>

  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <quality shadowsize="1024"/>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.1 0.12 0.18"
             width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.22 0.25 0.3" rgb2="0.28 0.31 0.36"
             width="300" height="300" mark="edge" markrgb="0.4 0.43 0.48"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0.15"/>
    <material name="frame" rgba="0.55 0.57 0.6 1" specular="0.6"/>
    <material name="motor" rgba="0.2 0.2 0.22 1" specular="0.5"/>
    <material name="link_1" rgba="0.15 0.4 0.75 1" specular="0.5"/>
    <material name="link_2" rgba="0.85 0.55 0.15 1" specular="0.5"/>
    <material name="mass" rgba="0.9 0.85 0.3 1"/>
  </asset>

  <default>
    <geom contype="0" conaffinity="0"/>
  </default>

  <worldbody>
    <light name="key" pos="0.5 -1.5 2.5" dir="-0.2 0.5 -1" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <geom name="floor" type="plane" size="2 2 0.05" material="floor"/>
    <geom name="stand" type="box" pos="0 0.06 0.3" size="0.02 0.01 0.3" material="frame"/>
    <geom name="motor" type="cylinder" fromto="0 0.045 0.6 0 0.01 0.6" size="0.025" material="motor"/>
    <camera name="fixed" pos="0 -1.6 0.6" xyaxes="1 0 0 0 0 1"/>
    <camera name="track" mode="targetbodycom" target="link_1" pos="0.12 -0.85 0.62"/>

    <body name="link_1" pos="0 0 0.6">
      <joint name="shoulder" type="hinge" axis="0 -1 0" damping="0.002"/>
      <inertial pos="0 0 -0.113" mass="0.065" diaginertia="1e-12 1e-12 1e-12"/>
      <geom name="link_1" type="capsule" fromto="0 0 0 0 0 -0.15" size="0.008" material="link_1"/>
      <geom name="link_1_mass" type="sphere" pos="0 0 -0.113" size="0.012" material="mass"/>

      <body name="link_2" pos="0 -0.02 -0.15">
        <joint name="elbow" type="hinge" axis="0 -1 0" damping="0.0002"/>
        <inertial pos="0 0 -0.173" mass="0.025" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="bearing" type="cylinder" fromto="0 0.012 0 0 -0.012 0" size="0.012" material="motor"/>
        <geom name="link_2" type="capsule" fromto="0 0 0 0 0 -0.235" size="0.006" material="link_2"/>
        <geom name="link_2_mass" type="sphere" pos="0 0 -0.173" size="0.01" material="mass"/>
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
    <dcmotor name="motor" joint="shoulder" motorconst="0.0567" resistance="12.086432302129369"
             ctrlrange="-24 24"/>
  </actuator>

  <sensor>
    <jointpos name="shoulder_encoder" joint="shoulder"/>
    <jointpos name="elbow_encoder" joint="elbow"/>
  </sensor>
</mujoco>
