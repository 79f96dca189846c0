<!--
  pendsim · double_cartpole — double inverted pendulum on a cart, ../shared/spec/systems.md §2.

  State, MuJoCo order: qpos = [slider, hinge_1, hinge_2], qvel = [slider_dot, hinge_1_dot, hinge_2_dot].
    slider   cart position x in m; 0 at the rail centre, + to the right (+x).
             Travel ±1 m (a 2 m bench rail, our choice: the report gives none), hard end stops
             modelled as the joint's limited range.
    hinge_1  θ1 in rad, lower pole from the upward vertical, positive rotation about +y: its centre
             of mass is at (x + ½L1·sin θ1, ½L1·cos θ1).
    hinge_2  φ = θ2 − θ1 in rad, the upper pole relative to the lower one (what the middle encoder
             measures); the upper centre of mass is at (x + L1·sin θ1 + ½L2·sin θ2, L1·cos θ1 + ½L2·cos θ2).
  qpos = 0 is both poles upright. Report state order (x, θ1, θ2, ẋ, θ̇1, θ̇2), θ2 absolute, is mapped
  by pendsim.systems.double_cartpole.to_report.

  Actuator `force`: a horizontal force on the cart in newtons, ctrlrange ±20 N. The report gives
    no limit; 20 N (12.5 m/s² on the 1.6 kg rig) is what a small belt drive or linear motor gives.

  Sensors: slider_encoder, hinge_1_encoder, hinge_2_encoder (jointpos); the resolutions (our
    choice: 1024-line encoders decoded ×4, a 0.1 mm linear scale) are the custom numerics below.

  Inertias: cart m0 = 1 kg; the poles are uniform rods, centre of mass at mid-length and m·L²/12
    about it (1e-12 kg·m² about their own axis, MuJoCo's floor). No friction anywhere. Visual geoms
    are massless and contacts are off.
-->
<mujoco model="double_cartpole">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.8">
    <flag contact="disable"/>
  </option>

  <custom>
    <numeric name="slider_encoder_resolution" data="0.0001"/>
    <numeric name="hinge_1_encoder_resolution" data="0.0015339807878856412"/>
    <numeric name="hinge_2_encoder_resolution" data="0.0015339807878856412"/>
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
    <material name="pole_1" rgba="0.85 0.55 0.15 1" specular="0.5"/>
    <material name="pole_2" rgba="0.3 0.7 0.35 1" specular="0.5"/>
    <material name="joint" rgba="0.2 0.2 0.22 1"/>
  </asset>

  <default>
    <geom contype="0" conaffinity="0"/>
  </default>

  <worldbody>
    <light name="key" pos="0.5 -2.5 3" dir="-0.2 0.6 -1" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" material="floor"/>
    <geom name="rail" type="box" pos="0 0 0.3" size="1.08 0.015 0.01" material="rail"/>
    <geom name="stop_left" type="box" pos="-1.07 0 0.3" size="0.01 0.03 0.04" material="stop"/>
    <geom name="stop_right" type="box" pos="1.07 0 0.3" size="0.01 0.03 0.04" material="stop"/>
    <geom name="post_left" type="cylinder" fromto="-1.07 0.04 0 -1.07 0.04 0.3" size="0.012" material="rail"/>
    <geom name="post_right" type="cylinder" fromto="1.07 0.04 0 1.07 0.04 0.3" size="0.012" material="rail"/>
    <camera name="fixed" pos="0 -3.2 0.7" xyaxes="1 0 0 0 0 1"/>

    <body name="cart" pos="0 0 0.3">
      <joint name="slider" type="slide" axis="1 0 0" range="-1 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.001 0.001 0.001"/>
      <geom name="cart" type="box" size="0.07 0.04 0.03" material="cart"/>
      <camera name="track" mode="track" pos="0 -1.8 0.35" xyaxes="1 0 0 0 0 1"/>

      <body name="pole_1" pos="0 -0.05 0">
        <joint name="hinge_1" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0.1" mass="0.4" diaginertia="0.0013333333333333337 0.0013333333333333337 1e-12"/>
        <geom name="pole_1" type="capsule" fromto="0 0 0 0 0 0.2" size="0.012" material="pole_1"/>
        <geom name="hub_1" type="cylinder" fromto="0 -0.015 0 0 0.015 0" size="0.018" material="joint"/>

        <body name="pole_2" pos="0 -0.03 0.2">
          <joint name="hinge_2" type="hinge" axis="0 1 0"/>
          <inertial pos="0 0 0.2" mass="0.2" diaginertia="0.0026666666666666674 0.0026666666666666674 1e-12"/>
          <geom name="pole_2" type="capsule" fromto="0 0 0 0 0 0.4" size="0.009" material="pole_2"/>
          <geom name="hub_2" type="cylinder" fromto="0 -0.015 0 0 0.015 0" size="0.015" material="joint"/>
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
</mujoco>
