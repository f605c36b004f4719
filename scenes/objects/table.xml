<!--
  Work table: a top on four legs.  This file is the template; the scene composer
  sets the top's extent from the scenario ([table] size), moves the legs to the
  corners and adds the supply stacks and staging slots as sites on the top.
  Frame: origin on the floor under the centre of the top; the top surface is at
  z = 0.72 m.  Static (no joint).
-->
<mujoco model="table">
  <default>
    <default class="table">
      <geom contype="1" conaffinity="3" condim="3" friction="1 0.005 0.0001" rgba="0.55 0.4 0.25 1" mass="0"/>
    </default>
  </default>
  <worldbody>
    <body name="table" childclass="table">
      <geom name="top" type="box" size="0.3 0.625 0.02" pos="0 0 0.70"/>
      <geom name="leg_pp" type="box" size="0.025 0.025 0.34" pos="0.27 0.595 0.34" rgba="0.35 0.35 0.35 1"/>
      <geom name="leg_pn" type="box" size="0.025 0.025 0.34" pos="0.27 -0.595 0.34" rgba="0.35 0.35 0.35 1"/>
      <geom name="leg_np" type="box" size="0.025 0.025 0.34" pos="-0.27 0.595 0.34" rgba="0.35 0.35 0.35 1"/>
      <geom name="leg_nn" type="box" size="0.025 0.025 0.34" pos="-0.27 -0.595 0.34" rgba="0.35 0.35 0.35 1"/>
      <site name="top" pos="0 0 0.72" size="0.01"/>
    </body>
  </worldbody>
</mujoco>
