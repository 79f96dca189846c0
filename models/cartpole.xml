<!--
  pendsim · cartpole — belt-driven cart-pole (Arduino rig), ../shared/spec/systems.md §1.

  State, MuJoCo order: qpos = [slider, hinge], qvel = [slider_dot, hinge_dot].
    slider  cart position x in m; 0 at the rail centre, + to the right (+x).
            Travel ±0.16 m, hard end stops modelled as the joint's limited range.
    hinge   pendulum angle θ in rad; 0 = upright; positive rotation about +y, so the
            point mass sits at (x + l·sin θ, l·cos θ) exactly as the report writes it
            (seen by the cameras, which look along +y, positive θ leans the pole to +x).
  Report state order (x, ẋ, θ, θ̇) is mapped by pendsim.systems.cartpole.to_report.

  Actuator `motor`: input the motor voltage V in volts, ctrlrange ±12 V (the supply).
    The report's effective drive law F = c_u·V − c_v·ẋ (N) is represented exactly by a
    native dcmotor on the slider with one motor constant K = c_v/c_u and resistance
    R' = c_v/c_u², since dcmotor gives F = (K/R')·(V − K·ẋ). c_u and c_v come from Kp, Kb,
    R, B, J, r, M, m in pendsim.systems.cartpole.drive_constants(); the numbers below are
    what that code computes for the documented parameters (tests/test_models.py holds them).

  Sensors: slider_encoder and hinge_encoder (jointpos). MuJoCo does not quantise; the
    encoder resolutions (m/count, rad/count, ×4 decoding included) are the custom
    numerics below, for the closed-loop runner.

  Inertias: cart M = 0.1 kg; the pendulum is a point mass m = 0.5 kg at l = 0.4 m (rod mass
    neglected). MuJoCo refuses a principal inertia below mjMINVAL, so the point mass carries
    1e-12 kg·m² (1e-11 of m·l²). Visual geoms are massless (inertiafromgeom="false") and
    contacts are off: nothing in the rig touches anything.
-->
<mujoco model="cartpole">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <custom>
    <numeric name="slider_encoder_resolution" data="4.324324324324324e-05"/>
    <numeric name="hinge_encoder_resolution" data="0.002617993877991494"/>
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
    <material name="rail" rgba="0.55 0.57 0.6 1" specular="0.6"/>
    <material name="stop" rgba="0.75 0.2 0.15 1"/>
    <material name="cart" rgba="0.15 0.4 0.75 1" specular="0.4"/>
    <material name="pole" rgba="0.85 0.55 0.15 1" specular="0.5"/>
    <material name="bob" rgba="0.9 0.85 0.3 1" specular="0.6"/>
  </asset>

  <default>
    <geom contype="0" conaffinity="0"/>
  </default>

  <worldbody>
    <light name="key" pos="0.5 -1.5 2.5" dir="-0.2 0.5 -1" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <geom name="floor" type="plane" size="2 2 0.05" material="floor"/>
    <geom name="rail" type="box" pos="0 0 0.3" size="0.2 0.012 0.008" material="rail"/>
    <geom name="stop_left" type="box" pos="-0.19 0 0.3" size="0.006 0.02 0.025" material="stop"/>
    <geom name="stop_right" type="box" pos="0.19 0 0.3" size="0.006 0.02 0.025" material="stop"/>
    <geom name="post_left" type="cylinder" fromto="-0.19 0.03 0 -0.19 0.03 0.3" size="0.008" material="rail"/>
    <geom name="post_right" type="cylinder" fromto="0.19 0.03 0 0.19 0.03 0.3" size="0.008" material="rail"/>
    <camera name="fixed" pos="0 -1.5 0.5" xyaxes="1 0 0 0 0 1"/>

    <body name="cart" pos="0 0 0.3">
      <joint name="slider" type="slide" axis="1 0 0" range="-0.16 0.16"/>
      <inertial pos="0 0 0" mass="0.1" diaginertia="1e-05 1e-05 1e-05"/>
      <geom name="cart" type="box" size="0.03 0.02 0.015" material="cart"/>
      <camera name="track" mode="track" pos="0 -1.0 0.2" xyaxes="1 0 0 0 0 1"/>

      <body name="pole" pos="0 -0.03 0">
        <joint name="hinge" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0.4" mass="0.5" diaginertia="1e-12 1e-12 1e-12"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 0.4" size="0.005" material="pole"/>
        <geom name="bob" type="sphere" pos="0 0 0.4" size="0.02" material="bob"/>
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
</mujoco>
