<!--
  Power drill (YCB 035-like): 184 x 188 x 57 mm, 0.895 kg, lying on its side.
  Barrel with chuck along x, handle along y, battery pack at the handle's end,
  all 57 mm thick.  Frame: origin at the centre of the bounding box's bottom
  face.  Site "grasp": on the handle, pads close along its x axis (across the
  45 mm handle), i.e. the site is turned so that its y axis is the tool's x axis.

  Collision geometry in two parts, as the clamp's: the shaped geoms ("tool_shape") touch only
  the arm, whose pads close on the handle, and other tools' shapes; to the world (basket, table,
  floor) the drill is its bounding box ("tool_hull", massless, hidden): 4 contact points lying
  flat instead of 12-16.
  Contacts: solref "0.04 1", twice the scenes' 20 ms step: MuJoCo raises any shorter time
  constant to 2 x timestep, so the "0.005 1" written here before ran as 0.04 (the same state
  bit for bit; benchmarks/RESULTS.md, "Physics twin speed, fifth pass").
-->
<mujoco model="power_drill">
  <default>
    <default class="tool">
      <geom contype="5" conaffinity="3" condim="3" friction="1 0.005 0.0001" solref="0.04 1" rgba="0.15 0.45 0.85 1"/>
      <default class="tool_shape">
        <geom contype="8" conaffinity="10"/>
      </default>
      <default class="tool_hull">
        <geom contype="4" conaffinity="1" mass="0" group="3" rgba="0.15 0.45 0.85 0"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="power_drill" childclass="tool">
      <geom name="hull" class="tool_hull" type="box" size="0.092 0.094 0.0285" pos="0 0 0.0285"/>
      <geom name="barrel" class="tool_shape" type="box" size="0.08 0.03 0.0285" pos="-0.012 0.064 0.0285" mass="0.42"/>
      <geom name="chuck" class="tool_shape" type="cylinder" size="0.02 0.012" pos="0.08 0.064 0.0285" quat="0.7071068 0 0.7071068 0" mass="0.03" rgba="0.3 0.3 0.3 1"/>
      <geom name="handle" class="tool_shape" type="box" size="0.0225 0.042 0.0285" pos="-0.0225 -0.008 0.0285" mass="0.15" rgba="0.1 0.1 0.1 1"/>
      <geom name="battery" class="tool_shape" type="box" size="0.05 0.022 0.0285" pos="-0.03 -0.072 0.0285" mass="0.295" rgba="0.2 0.2 0.2 1"/>
      <site name="grasp" pos="-0.0225 -0.008 0.027" quat="0.7071068 0 0 0.7071068" size="0.006" rgba="0 1 0 0.5"/>
    </body>
  </worldbody>
</mujoco>
