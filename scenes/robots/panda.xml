<!--
  A Franka-Emika-Panda-like 7-DoF arm with a parallel gripper, from primitive geoms, on a
  0.72 m pedestal: the second registered arm (it proves the robot registry; twin/ROBOTS.md).
  Kinematics: the published Craig (modified) DH parameters of the Panda (Franka documentation):
  each link body sits at RotX(alpha) TransX(a) TransZ(d) from its parent and turns about its
  own z axis.  Joint limits and torque limits (87/87/87/87/12/12/12 N m) are the documented
  ones; link masses, centres of mass and inertias follow the public dynamic identification
  used by franka_description / MuJoCo Menagerie (Apache-2.0) and are approximate.  The hand:
  fingers 0-0.04 m each, 70 N continuous force; the site "grip" lies between the pads,
  its x axis along the approach (the flange's z), its y axis along the closing direction.
  Geoms: contype 2 / conaffinity 0, as the Fetch (collides with the world and a tool's shape,
  not with itself or a tool's hull).
  The finger drives' reflected inertia (armature 0.3 kg) and damping (60 N s/m) are not
  published; they are the Fetch gripper's ratio, and with the 0.1 / 20 first used the
  position-servoed fingers lost grasps at the scenes' 16 ms steps (benchmarks/RESULTS.md).
-->
<mujoco model="panda">
  <compiler angle="radian" autolimits="true"/>
  <option cone="elliptic" integrator="implicitfast"/>
  <default>
    <default class="panda">
      <geom contype="2" conaffinity="0" density="0" condim="3" rgba="0.25 0.25 0.27 1" friction="0.8 0.005 0.0001"/>
      <joint type="hinge" axis="0 0 1" damping="1"/>
      <default class="panda_white">
        <geom rgba="0.95 0.95 0.95 1"/>
      </default>
      <default class="panda_visual">
        <geom contype="0" conaffinity="0" group="1"/>
      </default>
      <default class="panda_pad">
        <geom type="box" size="0.009 0.005 0.018" condim="4" friction="1.2 0.02 0.0001" solref="0.016 1.5" solimp="0.95 0.99 0.001" rgba="0.1 0.1 0.1 1"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="base" childclass="panda">
      <geom name="pedestal" type="cylinder" size="0.12 0.35" pos="0 0 0.36" rgba="0.4 0.4 0.42 1"/>
      <body name="link0" pos="0 0 0.72">
        <inertial pos="-0.041018 -0.00014 0.049974" mass="0.629769" fullinertia="0.00315 0.00388 0.004285 8.2904e-07 0.00015 8.2299e-06"/>
        <geom name="link0" type="cylinder" size="0.08 0.05" pos="0 0 0.05" class="panda_white"/>
            <body name="link1" pos="0 -0 0.333" quat="1 0 0 0">
              <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684" fullinertia="0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169"/>
              <joint name="joint1" range="-2.8973 2.8973" armature="0.2"/>
              <geom name="link1" type="sphere" size="0.06" class="panda_white"/>
                <body name="link2" pos="0 -0 0" quat="0.707107 -0.707107 0 0">
                  <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926" fullinertia="0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704"/>
                  <joint name="joint2" range="-1.7628 1.7628" armature="0.2"/>
                  <geom name="link2" type="capsule" size="0.06" fromto="0 0 0 0 -0.316 1.93494e-17"/>
                    <body name="link3" pos="0 -0.316 1.93494e-17" quat="0.707107 0.707107 0 0">
                      <inertial pos="0.027518 0.039252 -0.066502" mass="3.228604" fullinertia="0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805"/>
                      <joint name="joint3" range="-2.8973 2.8973" armature="0.15"/>
                      <geom name="link3" type="capsule" size="0.055" fromto="0 0 0 0.0825 0 0" class="panda_white"/>
                        <body name="link4" pos="0.0825 0 0" quat="0.707107 0.707107 0 0">
                          <inertial pos="-0.05317 0.104419 0.027454" mass="3.587895" fullinertia="0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641"/>
                          <joint name="joint4" range="-3.0718 -0.0698" armature="0.15"/>
                          <geom name="link4" type="capsule" size="0.055" fromto="0 0 0 -0.0825 0.384 2.35132e-17"/>
                            <body name="link5" pos="-0.0825 0.384 2.35132e-17" quat="0.707107 -0.707107 0 0">
                              <inertial pos="-0.011953 0.041065 -0.038437" mass="1.225946" fullinertia="0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229"/>
                              <joint name="joint5" range="-2.8973 2.8973" armature="0.05"/>
                              <geom name="link5" type="sphere" size="0.05" class="panda_white"/>
                                <body name="link6" pos="0 0 0" quat="0.707107 0.707107 0 0">
                                  <inertial pos="0.060149 -0.014117 -0.010517" mass="1.666555" fullinertia="0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341"/>
                                  <joint name="joint6" range="-0.0175 3.7525" armature="0.05"/>
                                  <geom name="link6" type="capsule" size="0.045" fromto="0 0 0 0.088 0 0"/>
                                    <body name="link7" pos="0.088 0 0" quat="0.707107 0.707107 0 0">
                                      <inertial pos="0.010517 -0.004252 0.061597" mass="0.735522" fullinertia="0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741"/>
                                      <joint name="joint7" range="-2.8973 2.8973" armature="0.05"/>
                                      <geom name="link7" type="capsule" size="0.04" fromto="0 0 0 0 0 0.107" class="panda_white"/>
                                        <body name="hand" pos="0 0 0.107" quat="0.92388 0 0 -0.382683">
                                          <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
                                          <geom name="hand" type="box" size="0.03 0.1 0.03" pos="0 0 0.035"/>
                                          <site name="grip" pos="0 0 0.1034" quat="0.7071068 0 -0.7071068 0" size="0.008" rgba="1 0 0 0.5"/>
                                          <body name="left_finger" pos="0 0 0.0584">
                                            <inertial pos="0 0.01 0.02" mass="0.015" diaginertia="2.4e-6 2.4e-6 1.3e-6"/>
                                            <joint name="finger_joint_left" type="slide" axis="0 1 0" range="0 0.04" damping="60" armature="0.3"/>
                                            <geom class="panda_visual" type="box" size="0.01 0.006 0.02" pos="0 0.012 0.02" rgba="0.2 0.2 0.2 1"/>
                                            <geom name="left_pad" class="panda_pad" pos="0 0.007 0.045"/>
                                          </body>
                                          <body name="right_finger" pos="0 0 0.0584">
                                            <inertial pos="0 -0.01 0.02" mass="0.015" diaginertia="2.4e-6 2.4e-6 1.3e-6"/>
                                            <joint name="finger_joint_right" type="slide" axis="0 -1 0" range="0 0.04" damping="60" armature="0.3"/>
                                            <geom class="panda_visual" type="box" size="0.01 0.006 0.02" pos="0 -0.012 0.02" rgba="0.2 0.2 0.2 1"/>
                                            <geom name="right_pad" class="panda_pad" pos="0 -0.007 0.045"/>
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
    <position name="actuator1" joint="joint1" kp="800" kv="60" forcerange="-87 87"/>
    <position name="actuator2" joint="joint2" kp="800" kv="60" forcerange="-87 87"/>
    <position name="actuator3" joint="joint3" kp="600" kv="40" forcerange="-87 87"/>
    <position name="actuator4" joint="joint4" kp="600" kv="40" forcerange="-87 87"/>
    <position name="actuator5" joint="joint5" kp="150" kv="8" forcerange="-12 12"/>
    <position name="actuator6" joint="joint6" kp="150" kv="8" forcerange="-12 12"/>
    <position name="actuator7" joint="joint7" kp="80" kv="4" forcerange="-12 12"/>
    <position name="finger_left" joint="finger_joint_left" kp="2000" forcerange="-70 70" ctrlrange="0 0.04"/>
    <position name="finger_right" joint="finger_joint_right" kp="2000" forcerange="-70 70" ctrlrange="0 0.04"/>
  </actuator>
</mujoco>
