<!--
  Extra-large clamp (YCB 052-like): 210 x 164 x 36 mm, 0.202 kg, lying flat.
  An F-shaped bar clamp from boxes: a bar along x, a fixed jaw and a sliding jaw
  with its grip along y.  Frame: origin at the centre of the bounding box's bottom
  face.  Site "grasp": on the bar between the jaws, pads close along its y axis
  (across the 30 mm bar), approached from above.

  Collision geometry in two parts (benchmarks/RESULTS.md, "Physics twin speed, fourth pass"):
  the shaped boxes ("tool_shape": contype 8, conaffinity 10) touch only the arm (contype 2)
  and other tools' shapes (bit 8), so the pads close on the bar, the hand passes the jaws and
  tools nest in a basket or stack as the real ones do; to the world (basket, table, floor:
  contype 1 or 4) the clamp is one box, its bounding box ("tool_hull": contype 4,
  conaffinity 1, massless, hidden), which touches neither the arm nor other tools: lying flat
  on a surface it rests on the same plane with the same friction, 4 contact points instead of 12.
  Contacts: solref "0.04 1", twice the scenes' 20 ms step: MuJoCo raises any shorter time
  constant to 2 x timestep, so the "0.005 1" written here before ran as 0.04 (the same state
  bit for bit; benchmarks/RESULTS.md, "Physics twin speed, fifth pass").
-->
<mujoco model="clamp">
  <default>
    <default class="tool">
      <geom contype="5" conaffinity="3" condim="3" friction="1 0.005 0.0001" solref="0.04 1" rgba="0.9 0.2 0.15 1"/>
      <default class="tool_shape">
        <geom contype="8" conaffinity="10"/>
      </default>
      <default class="tool_hull">
        <geom contype="4" conaffinity="1" mass="0" group="3" rgba="0.9 0.2 0.15 0"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="clamp" childclass="tool">
      <geom name="hull" class="tool_hull" type="box" size="0.105 0.082 0.018" pos="0 0 0.018"/>
      <geom name="bar" class="tool_shape" type="box" size="0.105 0.015 0.018" pos="0 -0.067 0.018" mass="0.07" rgba="0.2 0.2 0.2 1"/>
      <geom name="fixed_jaw" class="tool_shape" type="box" size="0.015 0.067 0.018" pos="-0.09 0.015 0.018" mass="0.045"/>
      <geom name="sliding_jaw" class="tool_shape" type="box" size="0.02 0.067 0.018" pos="0.05 0.015 0.018" mass="0.087"/>
      <site name="grasp" pos="-0.0225 -0.067 0.023" size="0.006" rgba="0 1 0 0.5"/>
    </body>
  </worldbody>
</mujoco>
