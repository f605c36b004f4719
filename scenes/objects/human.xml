<!--
  A standing worker (1.75 m) at a workbench, from primitive geoms.  Static: the
  scripted human does not walk; its hand is the only thing that may take a tool
  from a TurtleBot's basket without contact forces (the twin logs it).
  Frame: origin on the floor between the feet, facing +x.  Site "hand".
-->
<mujoco model="human">
  <default>
    <default class="human">
      <geom contype="1" conaffinity="3" condim="3" rgba="0.35 0.45 0.6 1" mass="0"/>
    </default>
  </default>
  <worldbody>
    <body name="human" childclass="human">
      <geom name="legs" type="capsule" size="0.09" fromto="0 0 0.09 0 0 0.85" rgba="0.2 0.25 0.4 1"/>
      <geom name="torso" type="capsule" size="0.16" fromto="0 0 0.95 0 0 1.35"/>
      <geom name="head" type="sphere" size="0.11" pos="0 0 1.63" rgba="0.9 0.75 0.6 1"/>
      <geom name="arm_left" type="capsule" size="0.045" fromto="0 0.2 1.42 0.3 0.18 1.05" contype="0" conaffinity="0"/>
      <geom name="arm_right" type="capsule" size="0.045" fromto="0 -0.2 1.42 0.3 -0.18 1.05" contype="0" conaffinity="0"/>
      <site name="hand" pos="0.32 0 1.02" size="0.03" rgba="0.9 0.75 0.6 0.6"/>
    </body>
  </worldbody>
</mujoco>
