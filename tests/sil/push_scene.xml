<!-- Test scene for sil/bench/push.c: one free block in zero gravity, nothing to touch, so a push's
     effect has a closed form (linear and angular impulse). -->
<mujoco model="push_test">
  <compiler angle="radian"/>
  <option timestep="0.002" gravity="0 0 0" integrator="Euler"/>
  <worldbody>
    <body name="block" pos="0 0 1">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.5 0.5 0.5"/>
      <geom type="box" size="0.05 0.1 0.1" contype="0" conaffinity="0"/>
      <site name="center" pos="0 0 0"/>
      <site name="edge" pos="0 0.1 0"/>
    </body>
  </worldbody>
</mujoco>
