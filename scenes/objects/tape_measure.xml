<!--
  Tape measure (YCB 040-like): 75 x 75 x 45 mm, 0.35 kg, lying flat.
  Frame: origin at the centre of the bottom face, x and y along the sides.
  Site "grasp": where the finger pads close (along its y axis), approached from
  above (-z).  The scene composer attaches the tool with a free joint.
  Collision geometry in two parts, as the clamp's and the drill's, but the same box twice:
  the case ("case": contype 4 / conaffinity 3) touches the world (bit 1, the floor by 4) and
  the arm (2); its copy as a convex mesh ("stack": contype 8 / conaffinity 8, massless, hidden)
  touches only other tools' shapes (8).  Between two boxes MuJoCo's primitive box-box test
  takes the separating axis of least depth; for two stacked, near-aligned, slightly tilted
  cases that is often the cross product of two perpendicular bottom edges (vertical too, and
  a hair shallower than the face normal), whose manifold can hold a single point: the upper
  case, on one corner, sank 2 cm into the lower one within a tick and slid off its stack at
  20 ms steps.  The mesh pair goes through the convex (GJK/EPA, multi-contact) collider,
  which gives the face-face contact its four corners (benchmarks/RESULTS.md, "sixth pass").
  Contacts: solref "0.04 1", twice the scenes' 20 ms step: MuJoCo raises any shorter time
  constant to 2 x timestep, so the "0.005 1" written here before ran as 0.04 (the same state
  bit for bit; benchmarks/RESULTS.md, "Physics twin speed, fifth pass").
-->
<mujoco model="tape_measure">
  <asset>
    <mesh name="case" vertex="-0.0375 -0.0375 0  0.0375 -0.0375 0  -0.0375 0.0375 0  0.0375 0.0375 0
                              -0.0375 -0.0375 0.045  0.0375 -0.0375 0.045  -0.0375 0.0375 0.045  0.0375 0.0375 0.045"/>
  </asset>
  <default>
    <default class="tool">
      <geom contype="4" conaffinity="3" condim="3" friction="1 0.005 0.0001" solref="0.04 1"/>
      <default class="tool_stack">
        <geom contype="8" conaffinity="8" mass="0" group="3" rgba="0.95 0.8 0.1 0"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="tape_measure" childclass="tool">
      <geom name="case" type="box" size="0.0375 0.0375 0.0225" pos="0 0 0.0225" mass="0.35" rgba="0.95 0.8 0.1 1"/>
      <geom name="stack" class="tool_stack" type="mesh" mesh="case"/>
      <geom name="hook" type="box" size="0.004 0.012 0.006" pos="0.0395 0 0.006" mass="0.0" contype="0" conaffinity="0" rgba="0.6 0.6 0.6 1"/>
      <site name="grasp" pos="0 0 0.023" size="0.006" rgba="0 1 0 0.5"/>
    </body>
  </worldbody>
</mujoco>
