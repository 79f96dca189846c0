<!-- pendsim · shared by every rig's MJCF: the key light and the floor (z = 0). -->
<mujoco>
  <worldbody>
    <light name="key" pos="0.5 -1.5 2.5" dir="-0.2 0.5 -1" diffuse="0.7 0.7 0.7" castshadow="true"/>
    <geom name="floor" type="plane" size="4 4 0.05" material="floor" contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
