<!--
  Fetch mobile manipulator, stationary base (it may yaw in place), modelled from
  primitive geoms.  Kinematics (joint origins and axes), joint limits, efforts,
  damping, link masses, centres of mass and inertias are the numbers of the public
  fetch_description URDF (fetch_ros); its meshes are not used.  Body names are the
  URDF link names, joint names the URDF joint names.

  Departures, on purpose:
  * base_yaw_joint (hinge about z at the base origin) stands in for the
    differential drive: the base stays at the table and only turns in place.
  * The head pan/tilt joints and the bellows are fixed (the head is not used);
    their masses are kept.  The wheels are fixed to the base and do not collide.
  * The URDF finger inertias are not physical (iyy = izz = 0); the fingers keep
    their URDF mass and centre of mass with a box inertia.
  * Joint armature (reflected rotor inertia) is not in the URDF; small values are
    set for numerical stiffness.
  * Actuators: position servos whose force ranges are the URDF efforts; the
    controllers add gravity compensation computed with pinocchio from this file.
    The arm joints' servos interpolate their set point (timeconst 0.04 s: a first-order
    filter, half a control tick), as a robot's joint trajectory controller does between
    commands: a set point that steps every 80 ms control tick made the hand start each
    tick with a jolt, which swung a held tool ~1.3 cm against the soft grasp weld at 20 ms
    steps and launched the tool stacked under it (benchmarks/RESULTS.md, "fifth pass").

  Geom classes: the robot's geoms have contype 2 / conaffinity 0, so the robot
  collides with the world (tools, table, TurtleBots: their conaffinity has bit 2) but
  not with itself, and not with a tool's hull (conaffinity 1): the arm touches a tool's
  shaped geoms, the world its bounding box (scenes/objects).
-->
<mujoco model="fetch">
  <compiler angle="radian" autolimits="true"/>
  <option cone="elliptic" integrator="implicitfast"/>

  <default>
    <default class="fetch">
      <geom contype="2" conaffinity="0" rgba="0.86 0.86 0.86 1" density="0" condim="3" friction="0.8 0.005 0.0001"/>
      <joint damping="1" armature="0.02"/>
      <default class="fetch_visual">
        <geom contype="0" conaffinity="0" group="1"/>
      </default>
      <default class="fetch_blue">
        <geom rgba="0.086 0.506 0.767 1"/>
      </default>
      <default class="fetch_pad">
        <geom type="box" size="0.018 0.007 0.015" rgba="0.2 0.2 0.2 1" condim="4"
              friction="1.2 0.02 0.0001" solref="0.016 1.5" solimp="0.95 0.99 0.001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="fetch">
      <inertial pos="-0.0036 0.0 0.0014" mass="70.1294" fullinertia="1.225 1.2853 0.987 0.0099 0.0062 -0.0034"/>
      <joint name="base_yaw_joint" type="hinge" axis="0 0 1" range="-3.14159 3.14159" damping="40" armature="5"/>
      <geom name="base" type="cylinder" size="0.28 0.17" pos="0 0 0.2" rgba="0.356 0.361 0.376 1"/>
      <geom name="base_top" class="fetch_visual" type="cylinder" size="0.26 0.005" pos="0 0 0.372" rgba="0.9 0.9 0.9 1"/>
      <site name="base" pos="0 0 0" size="0.01"/>
      <body name="r_wheel_link" pos="0.0012914 -0.18738 0.055325">
        <inertial pos="0 0 0" mass="4.3542" diaginertia="0.0045 0.005 0.0045"/>
        <geom class="fetch_visual" type="cylinder" size="0.06 0.02" quat="0.7071068 0.7071068 0 0" rgba="0.086 0.506 0.767 1"/>
      </body>
      <body name="l_wheel_link" pos="0.0012914 0.18738 0.055325">
        <inertial pos="0 0 0" mass="4.3542" diaginertia="0.0045 0.005 0.0045"/>
        <geom class="fetch_visual" type="cylinder" size="0.06 0.02" quat="0.7071068 0.7071068 0 0" rgba="0.086 0.506 0.767 1"/>
      </body>
      <body name="torso_fixed_link" pos="-0.086875 0 0.377425">
        <inertial pos="-0.0722 0.0057 0.2656" mass="13.2775" fullinertia="0.3861 0.3388 0.1018 0.0015 -0.0102 0.0117"/>
        <geom name="torso_fixed" type="box" size="0.09 0.15 0.2" pos="-0.07 0 0.2" class="fetch_blue"/>
      </body>
      <body name="torso_lift_link" pos="-0.086875 0 0.37743">
        <inertial pos="-0.0013 -0.0009 0.2935" mass="10.7796" fullinertia="0.3354 0.3354 0.0954 0.0 -0.0162 -0.0006"/>
        <joint name="torso_lift_joint" type="slide" axis="0 0 1" range="0 0.38615" damping="100" armature="1"/>
        <geom name="torso_lift" type="box" size="0.1 0.14 0.3" pos="-0.03 0 0.3"/>
        <site name="torso" pos="0 0 0" size="0.01"/>
        <body name="bellows_link2" pos="0 0 0">
          <inertial pos="0.019132 0 -0.134862" mass="0.169374" fullinertia="0.00331159 0.00174447 0.00169418 0 -5.386e-08 0"/>
        </body>
        <body name="head_pan_link" pos="0.053125 0 0.603001417713939">
          <inertial pos="0.0321 0.0161 0.0390" mass="2.2556" fullinertia="0.0129 0.0095 0.0184 0.0002 0.0007 0.0"/>
          <geom name="head_pan" type="box" size="0.09 0.12 0.04" pos="0.03 0 0.04" class="fetch_visual"/>
          <body name="head_tilt_link" pos="0.14253 0 0.057999">
            <inertial pos="0.0081 0.0025 0.0113" mass="0.9087" fullinertia="0.0061 0.0014 0.0061 0.0 0.0002 -0.0001"/>
            <geom name="head_tilt" type="box" size="0.05 0.14 0.05" pos="0 0 0.02" class="fetch_visual"/>
            <site name="head_camera" pos="0.055 0 0.0225" size="0.01"/>
          </body>
        </body>
        <body name="shoulder_pan_link" pos="0.119525 0 0.34858">
          <inertial pos="0.0927 -0.0056 0.0564" mass="2.5587" fullinertia="0.0043 0.0087 0.0087 -0.0001 0.001 -0.0001"/>
          <joint name="shoulder_pan_joint" axis="0 0 1" range="-1.6056 1.6056" damping="1.0" armature="0.1"/>
          <geom name="shoulder_pan" type="capsule" size="0.06" fromto="0 0 0.0 0.1 0 0.06"/>
          <body name="shoulder_lift_link" pos="0.117 0 0.06">
            <inertial pos="0.1432 0.0072 -0.0001" mass="2.6615" fullinertia="0.0028 0.0111 0.0112 -0.0021 0.0 0.0"/>
            <joint name="shoulder_lift_joint" axis="0 1 0" range="-1.221 1.518" damping="1.0" armature="0.1"/>
            <geom name="shoulder_lift" type="capsule" size="0.06" fromto="0.02 0 0 0.2 0 0" class="fetch_blue"/>
            <body name="upperarm_roll_link" pos="0.219 0 0">
              <inertial pos="0.1165 0.0014 0.0" mass="2.3311" fullinertia="0.0019 0.0045 0.0047 -0.0001 0.0 0.0"/>
              <joint name="upperarm_roll_joint" axis="1 0 0" damping="5.0" armature="0.05"/>
              <geom name="upperarm_roll" type="capsule" size="0.055" fromto="0 0 0 0.13 0 0"/>
              <body name="elbow_flex_link" pos="0.133 0 0">
                <inertial pos="0.1279 0.0073 0.0" mass="2.1299" fullinertia="0.0024 0.0082 0.0084 -0.0016 0.0 0.0"/>
                <joint name="elbow_flex_joint" axis="0 1 0" range="-2.251 2.251" damping="1.0" armature="0.05"/>
                <geom name="elbow_flex" type="capsule" size="0.055" fromto="0.02 0 0 0.18 0 0" class="fetch_blue"/>
                <body name="forearm_roll_link" pos="0.197 0 0">
                  <inertial pos="0.1097 -0.0266 0.0" mass="1.6563" fullinertia="0.0016 0.003 0.0035 -0.0003 0.0 0.0"/>
                  <joint name="forearm_roll_joint" axis="1 0 0" damping="5.0" armature="0.02"/>
                  <geom name="forearm_roll" type="capsule" size="0.05" fromto="0 0 0 0.11 0 0"/>
                  <body name="wrist_flex_link" pos="0.1245 0 0">
                    <inertial pos="0.0882 0.0009 -0.0001" mass="1.725" fullinertia="0.0018 0.0042 0.0042 -0.0001 0.0 0.0"/>
                    <joint name="wrist_flex_joint" axis="0 1 0" range="-2.16 2.16" damping="1.0" armature="0.02"/>
                    <geom name="wrist_flex" type="capsule" size="0.045" fromto="0.015 0 0 0.12 0 0" class="fetch_blue"/>
                    <body name="wrist_roll_link" pos="0.1385 0 0">
                      <inertial pos="0.0095 0.0004 -0.0002" mass="0.1354" diaginertia="0.0001 0.0001 0.0001"/>
                      <joint name="wrist_roll_joint" axis="1 0 0" damping="5.0" armature="0.02"/>
                      <geom name="wrist_roll" type="cylinder" size="0.04 0.01" pos="0.005 0 0" quat="0.7071068 0 0.7071068 0"/>
                      <body name="gripper_link" pos="0.16645 0 0">
                        <inertial pos="-0.0900 -0.0001 -0.0017" mass="1.5175" fullinertia="0.0013 0.0019 0.0024 0.0 0.0 0.0"/>
                        <geom name="palm" type="box" size="0.06 0.065 0.03" pos="-0.095 0 0"/>
                        <geom name="palm_front" type="box" size="0.005 0.055 0.018" pos="-0.032 0 0" rgba="0.3 0.3 0.3 1"/>
                        <site name="grip" pos="0 0 0" size="0.008" rgba="1 0 0 0.5"/>
                        <body name="r_gripper_finger_link" pos="0 0.015425 0">
                          <inertial pos="-0.01 0 0" mass="0.0798" diaginertia="2.0e-5 2.0e-5 2.0e-5"/>
                          <joint name="r_gripper_finger_joint" type="slide" axis="0 1 0" range="0 0.05" damping="100" armature="0.3"/>
                          <geom name="r_finger_pad" class="fetch_pad" pos="0 -0.008425 0"/>
                          <geom class="fetch_visual" type="box" size="0.004 0.004 0.012" pos="-0.029 -0.01 0" rgba="0.2 0.2 0.2 1"/>
                        </body>
                        <body name="l_gripper_finger_link" pos="0 -0.015425 0">
                          <inertial pos="-0.01 0 0" mass="0.0798" diaginertia="2.0e-5 2.0e-5 2.0e-5"/>
                          <joint name="l_gripper_finger_joint" type="slide" axis="0 -1 0" range="0 0.05" damping="100" armature="0.3"/>
                          <geom name="l_finger_pad" class="fetch_pad" pos="0 0.008425 0"/>
                          <geom class="fetch_visual" type="box" size="0.004 0.004 0.012" pos="-0.029 0.01 0" rgba="0.2 0.2 0.2 1"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="base_yaw" joint="base_yaw_joint" kp="1500" kv="250" forcerange="-55 55"/>
    <position name="torso_lift" joint="torso_lift_joint" kp="20000" kv="1500" forcerange="-450 450"/>
    <position timeconst="0.04" name="shoulder_pan" joint="shoulder_pan_joint" kp="400" kv="30" forcerange="-33.82 33.82"/>
    <position timeconst="0.04" name="shoulder_lift" joint="shoulder_lift_joint" kp="800" kv="50" forcerange="-131.76 131.76"/>
    <position timeconst="0.04" name="upperarm_roll" joint="upperarm_roll_joint" kp="400" kv="25" forcerange="-76.94 76.94"/>
    <position timeconst="0.04" name="elbow_flex" joint="elbow_flex_joint" kp="400" kv="25" forcerange="-66.18 66.18"/>
    <position timeconst="0.04" name="forearm_roll" joint="forearm_roll_joint" kp="200" kv="10" forcerange="-29.35 29.35"/>
    <position timeconst="0.04" name="wrist_flex" joint="wrist_flex_joint" kp="150" kv="6" forcerange="-25.7 25.7"/>
    <position timeconst="0.04" name="wrist_roll" joint="wrist_roll_joint" kp="60" kv="2" forcerange="-7.36 7.36"/>
    <position name="r_gripper_finger" joint="r_gripper_finger_joint" kp="3000" kv="0" forcerange="-60 60" ctrlrange="0 0.05"/>
    <position name="l_gripper_finger" joint="l_gripper_finger_joint" kp="3000" kv="0" forcerange="-60 60" ctrlrange="0 0.05"/>
  </actuator>
</mujoco>
