<!-- A box the size of Nao.proto's foot collision box, 1 kg, on a plane, at the reference
     world's 10 ms step (tests/model/test_model_reference.c drops it on ODE's contact rows). -->
<mujoco model="box_drop">
  <compiler angle="radian"/>
  <option timestep="0.01" integrator="Euler" cone="elliptic" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1" condim="3" friction="1 0.005 0.0001"/>
    <body name="box" pos="0 0 0.1">
      <freejoint/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.0007 0.0019 0.0025"/>
      <geom name="box" type="box" size="0.0735 0.0445 0.015" condim="3" friction="7 0.005 0.0001"/>
    </body>
  </worldbody>
</mujoco>
