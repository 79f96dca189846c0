<!-- pendsim · shared by every rig's MJCF: lighting and offscreen buffer. -->
<mujoco>
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <quality shadowsize="1024"/>
    <global offwidth="1280" offheight="960"/>
  </visual>
</mujoco>
