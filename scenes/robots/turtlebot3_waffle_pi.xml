<!--
  TurtleBot3 Waffle Pi with a raised tool basket, from primitive geoms.  Facts
  (ROBOTIS e-manual / turtlebot3_description): footprint 0.281 x 0.306 m,
  height 0.141 m, mass 1.8 kg, wheel radius 0.033 m, track 0.287 m, maximum
  speed 0.26 m/s, maximum turn rate 1.82 rad/s; the chassis sits behind the wheel
  axle with two ball casters at the back.

  Departure: a tray basket on four posts (0.3 kg) raises the hand-over height to
  0.40 m so that the same Fetch hand-over works as for the TurtleBot 2.
  Wheels collide as spheres of the wheel radius (a point contact).
  The root body has no joint: the scene composer attaches it with a free joint.
-->
<mujoco model="turtlebot3_waffle_pi">
  <compiler angle="radian" autolimits="true"/>
  <option cone="elliptic" integrator="implicitfast"/>

  <default>
    <default class="tb3">
      <geom contype="1" conaffinity="3" density="0" condim="3" friction="1 0.005 0.0001" rgba="0.3 0.3 0.32 1"/>
      <default class="tb3_visual">
        <geom contype="0" conaffinity="0" group="1"/>
      </default>
      <default class="tb3_wheel">
        <geom type="sphere" size="0.033" mass="0.03" contype="5"
              friction="1.2 0.005 0.0001" rgba="0.1 0.1 0.1 1"/>
        <joint type="hinge" axis="0 1 0" damping="0.005" armature="0.001"/>
      </default>
      <default class="tb3_caster">
        <geom type="sphere" size="0.01" contype="5" priority="1" condim="1" friction="0 0 0" mass="0.01" rgba="0.6 0.6 0.6 1"/>
      </default>
      <default class="tb3_basket">
        <geom type="box" mass="0.04" rgba="0.85 0.55 0.15 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="tb3">
      <site name="base" pos="0 0 0" size="0.01"/>
      <geom name="chassis" type="box" size="0.1405 0.134 0.0525" pos="-0.064 0 0.0725" mass="1.5"/>
      <geom name="caster_left" class="tb3_caster" pos="-0.177 0.064 0.01"/>
      <geom name="caster_right" class="tb3_caster" pos="-0.177 -0.064 0.01"/>
      <geom class="tb3_visual" type="box" size="0.1405 0.153 0.003" pos="-0.064 0 0.138" mass="0.1"/>
      <geom class="tb3_visual" type="cylinder" size="0.006 0.13" pos="0.0 0.11 0.27" mass="0.02" rgba="0.7 0.7 0.7 1"/>
      <geom class="tb3_visual" type="cylinder" size="0.006 0.13" pos="0.0 -0.11 0.27" mass="0.02" rgba="0.7 0.7 0.7 1"/>
      <geom class="tb3_visual" type="cylinder" size="0.006 0.13" pos="-0.128 0.11 0.27" mass="0.02" rgba="0.7 0.7 0.7 1"/>
      <geom class="tb3_visual" type="cylinder" size="0.006 0.13" pos="-0.128 -0.11 0.27" mass="0.02" rgba="0.7 0.7 0.7 1"/>
      <geom name="mast" type="box" size="0.08 0.1 0.13" pos="-0.064 0 0.27" mass="0.0" rgba="0 0 0 0"/>
      <geom name="basket_floor" class="tb3_basket" size="0.14 0.15 0.004" pos="-0.064 0 0.396"/>
      <geom name="basket_wall_px" class="tb3_basket" size="0.003 0.15 0.03" pos="0.073 0 0.43"/>
      <geom name="basket_wall_nx" class="tb3_basket" size="0.003 0.15 0.03" pos="-0.201 0 0.43"/>
      <geom name="basket_wall_py" class="tb3_basket" size="0.134 0.003 0.03" pos="-0.064 0.147 0.43"/>
      <geom name="basket_wall_ny" class="tb3_basket" size="0.134 0.003 0.03" pos="-0.064 -0.147 0.43"/>
      <site name="basket" pos="-0.064 0 0.40" size="0.134 0.144 0.002" type="box" rgba="1 0.6 0.1 0.2"/>
      <body name="wheel_left_link" pos="0 0.1435 0.033">
        <joint name="wheel_left_joint" class="tb3_wheel"/>
        <geom name="wheel_left" class="tb3_wheel"/>
      </body>
      <body name="wheel_right_link" pos="0 -0.1435 0.033">
        <joint name="wheel_right_joint" class="tb3_wheel"/>
        <geom name="wheel_right" class="tb3_wheel"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="wheel_left" joint="wheel_left_joint" kv="0.4" forcerange="-0.5 0.5" ctrlrange="-7.9 7.9"/>
    <velocity name="wheel_right" joint="wheel_right_joint" kv="0.4" forcerange="-0.5 0.5" ctrlrange="-7.9 7.9"/>
  </actuator>
</mujoco>
