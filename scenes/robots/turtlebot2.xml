<!--
  TurtleBot 2: a Kobuki base with the TurtleBot 2 plate stack and a tool basket,
  from primitive geoms.  Kobuki facts: diameter 0.352 m, wheel radius 0.035 m,
  track (wheel separation) 0.23 m, maximum speed 0.7 m/s, base mass 2.35 kg.

  Differential drive: two hinge wheels with velocity actuators (gear-motor torque
  limit 1.2 N m), two frictionless casters (condim 1) front and back.  The wheel
  speed servo's gain (kv 0.3 N m s/rad, the firmware's loop, not a fact of the motor)
  keeps it out of its torque limit for speed errors below 4 rad/s: MuJoCo integrates an
  unsaturated servo implicitly, so it stays stable at the scenes' 16 and 20 ms steps, while a
  saturated one is explicit and, with kv 1.5, chattered around a zero command
  (benchmarks/RESULTS.md, "Physics twin speed: 16 ms steps").  The wheels'
  collision geoms are spheres of the wheel radius: a point contact, as a tyre's, and
  cheaper than a cylinder's rim contacts.  The root
  body has no joint: the scene composer attaches the robot with a free joint.

  The basket on the top plate carries tools physically; the site "basket" marks
  the centre of its floor, its inner half extents are 0.125 x 0.125 m.  The top plate under
  it is visual only: the basket floor covers it, and its collisions with every carried tool
  cost ~6 % of a step.
  Geoms have contype 1 / conaffinity 3 (the world class of the scenes).
-->
<mujoco model="turtlebot2">
  <compiler angle="radian" autolimits="true"/>
  <option cone="elliptic" integrator="implicitfast"/>

  <default>
    <default class="tb2">
      <geom contype="1" conaffinity="3" density="0" condim="3" friction="1 0.005 0.0001" rgba="0.25 0.25 0.25 1"/>
      <default class="tb2_visual">
        <geom contype="0" conaffinity="0" group="1"/>
      </default>
      <default class="tb2_wheel">
        <geom type="sphere" size="0.035" mass="0.1" contype="5"
              friction="1.2 0.005 0.0001" rgba="0.1 0.1 0.1 1"/>
        <joint type="hinge" axis="0 1 0" damping="0.01" armature="0.002"/>
      </default>
      <default class="tb2_caster">
        <geom type="sphere" size="0.0175" contype="5" priority="1" condim="1" friction="0 0 0" mass="0.02" rgba="0.6 0.6 0.6 1"/>
      </default>
      <default class="tb2_basket">
        <geom type="box" mass="0.06" rgba="0.85 0.55 0.15 1" friction="1 0.005 0.0001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="tb2">
      <site name="base" pos="0 0 0" size="0.01"/>
      <geom name="kobuki" type="cylinder" size="0.176 0.045" pos="0 0 0.062" mass="2.15"/>
      <geom name="caster_front" class="tb2_caster" pos="0.115 0 0.0175"/>
      <geom name="caster_back" class="tb2_caster" pos="-0.135 0 0.0175"/>
      <geom name="plate_bottom" class="tb2_visual" type="cylinder" size="0.17 0.005" pos="0 0 0.13" mass="0.3" rgba="0.15 0.15 0.15 1"/>
      <geom name="plate_middle" class="tb2_visual" type="cylinder" size="0.17 0.005" pos="0 0 0.27" mass="0.3" rgba="0.15 0.15 0.15 1"/>
      <geom name="plate_top" class="tb2_visual" type="cylinder" size="0.17 0.005" pos="0 0 0.40" mass="0.3" rgba="0.15 0.15 0.15 1"/>
      <geom class="tb2_visual" type="cylinder" size="0.006 0.135" pos="0.1 0.1 0.27" mass="0.05" rgba="0.7 0.7 0.7 1"/>
      <geom class="tb2_visual" type="cylinder" size="0.006 0.135" pos="0.1 -0.1 0.27" mass="0.05" rgba="0.7 0.7 0.7 1"/>
      <geom class="tb2_visual" type="cylinder" size="0.006 0.135" pos="-0.1 0.1 0.27" mass="0.05" rgba="0.7 0.7 0.7 1"/>
      <geom class="tb2_visual" type="cylinder" size="0.006 0.135" pos="-0.1 -0.1 0.27" mass="0.05" rgba="0.7 0.7 0.7 1"/>
      <geom name="stack" type="cylinder" size="0.13 0.14" pos="0 0 0.26" mass="0.0" contype="1" conaffinity="3" rgba="0 0 0 0"/>
      <!-- the basket: floor and four walls on the top plate -->
      <geom name="basket_floor" class="tb2_basket" size="0.131 0.131 0.004" pos="0 0 0.409"/>
      <geom name="basket_wall_px" class="tb2_basket" size="0.003 0.131 0.035" pos="0.128 0 0.448"/>
      <geom name="basket_wall_nx" class="tb2_basket" size="0.003 0.131 0.035" pos="-0.128 0 0.448"/>
      <geom name="basket_wall_py" class="tb2_basket" size="0.125 0.003 0.035" pos="0 0.128 0.448"/>
      <geom name="basket_wall_ny" class="tb2_basket" size="0.125 0.003 0.035" pos="0 -0.128 0.448"/>
      <site name="basket" pos="0 0 0.413" size="0.125 0.125 0.002" type="box" rgba="1 0.6 0.1 0.2"/>
      <body name="wheel_left_link" pos="0 0.115 0.035">
        <joint name="wheel_left_joint" class="tb2_wheel"/>
        <geom name="wheel_left" class="tb2_wheel"/>
      </body>
      <body name="wheel_right_link" pos="0 -0.115 0.035">
        <joint name="wheel_right_joint" class="tb2_wheel"/>
        <geom name="wheel_right" class="tb2_wheel"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="wheel_left" joint="wheel_left_joint" kv="0.3" forcerange="-1.2 1.2" ctrlrange="-20 20"/>
    <velocity name="wheel_right" joint="wheel_right_joint" kv="0.3" forcerange="-1.2 1.2" ctrlrange="-20 20"/>
  </actuator>
</mujoco>
