<!-- pendsim · shared by every rig's MJCF: sky, floor texture and the palette the rigs use. -->
<mujoco>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.1 0.12 0.18"
             width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.22 0.25 0.3" rgb2="0.28 0.31 0.36"
             width="300" height="300" mark="edge" markrgb="0.4 0.43 0.48"/>
    <material name="floor" texture="grid" texrepeat="8 8" reflectance="0.15"/>
    <material name="metal" rgba="0.55 0.57 0.6 1" specular="0.6"/>
    <material name="stop" rgba="0.75 0.2 0.15 1"/>
    <material name="dark" rgba="0.2 0.2 0.22 1" specular="0.5"/>
    <material name="blue" rgba="0.15 0.4 0.75 1" specular="0.4"/>
    <material name="orange" rgba="0.85 0.55 0.15 1" specular="0.5"/>
    <material name="yellow" rgba="0.9 0.85 0.3 1" specular="0.6"/>
    <material name="green" rgba="0.3 0.7 0.35 1" specular="0.5"/>
  </asset>
</mujoco>
