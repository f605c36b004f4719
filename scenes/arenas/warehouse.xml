<!--
  Warehouse arena template: floor, light, physics options.  The scene composer
  (twin/arena.py) adds the walls and doorways of the scenario's rooms, the
  table, tools, humans and robots with dm_control.mjcf.
  Physics: elliptic friction cones, implicit-fast integration, sleeping of
  resting bodies (tools on the table) enabled.
-->
<mujoco model="warehouse">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.004" cone="elliptic" integrator="implicitfast" impratio="1">
    <flag sleep="enable"/>
  </option>
  <size memory="20M"/>
  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="2048"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.62 0.62 0.6" rgb2="0.55 0.55 0.53" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="10 10" reflectance="0.0"/>
    <material name="wall" rgba="0.8 0.8 0.76 1"/>
  </asset>
  <default>
    <default class="world">
      <geom contype="1" conaffinity="3" condim="3" friction="1 0.005 0.0001"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" pos="4 2.5 6" dir="0 0 -1" directional="true" diffuse="0.8 0.8 0.8"/>
    <!-- the floor only collides with geoms that have contype bit 4 (wheels, casters, tools) -->
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="4" conaffinity="4" condim="3" friction="1 0.005 0.0001"/>
  </worldbody>
</mujoco>
