<!--
  Tape measure (YCB 040-like): 75 x 75 x 45 mm, 0.35 kg, lying flat.
  Frame: origin at the centre of the bottom face, x and y along the sides.
  Site "grasp": where the finger pads close (along its y axis), approached from
  above (-z).  The scene composer attaches the tool with a free joint.
  The case is one box, its own hull and shape (the clamp and the drill split theirs in two):
  contype 12 / conaffinity 11, so it touches the world (bit 1, the floor by 4), the arm (2)
  and other tools' shapes (8), but not their hulls (contype 4, conaffinity 1).
  Contacts: solref "0.04 1", twice the scenes' 20 ms step: MuJoCo raises any shorter time
  constant to 2 x timestep, so the "0.005 1" written here before ran as 0.04 (the same state
  bit for bit; benchmarks/RESULTS.md, "Physics twin speed, fifth pass").
-->
<mujoco model="tape_measure">
  <default>
    <default class="tool">
      <geom contype="12" conaffinity="11" condim="3" friction="1 0.005 0.0001" solref="0.04 1"/>
    </default>
  </default>
  <worldbody>
    <body name="tape_measure" childclass="tool">
      <geom name="case" type="box" size="0.0375 0.0375 0.0225" pos="0 0 0.0225" mass="0.35" rgba="0.95 0.8 0.1 1"/>
      <geom name="hook" type="box" size="0.004 0.012 0.006" pos="0.0395 0 0.006" mass="0.0" contype="0" conaffinity="0" rgba="0.6 0.6 0.6 1"/>
      <site name="grasp" pos="0 0 0.023" size="0.006" rgba="0 1 0 0.5"/>
    </body>
  </worldbody>
</mujoco>
