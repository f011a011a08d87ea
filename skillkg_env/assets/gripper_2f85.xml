<!--
  Parallel-jaw gripper with Robotiq 2F-85 dimensions, written for SkillKG-Gym (see README.md).
  Units: m, kg, N, s.

  Frame: z is the approach direction (out of the UR flange), the fingers slide along y.
  Stroke 85 mm: each finger travels 42.5 mm, joint value 0 = open (pads 85 mm apart),
  0.0425 = closed (pads touching). One position actuator drives the left finger; an equality
  constraint makes the right finger mirror it. Total mass 0.9 kg. The `tcp` site lies midway
  between the pad centres.
-->
<mujoco model="gripper">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <default class="gripper">
      <geom type="box" contype="1" conaffinity="1" condim="3" friction="0.8 0.02 0.001"
            group="2" material="gripper_black"/>
      <joint type="slide" limited="true" range="0 0.0425" armature="0.02" damping="2"/>
      <site group="4" size="0.004" rgba="0 1 0 1"/>
      <default class="gripper_pad">
        <!-- Rubber pads: high sliding and torsional friction. -->
        <geom condim="4" friction="1.5 0.05 0.002" solref="0.004 1" material="gripper_pad"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="gripper_black" rgba="0.15 0.15 0.17 1"/>
    <material name="gripper_grey" rgba="0.55 0.56 0.58 1"/>
    <material name="gripper_pad" rgba="0.35 0.35 0.38 1"/>
  </asset>

  <worldbody>
    <body name="gripper_base" childclass="gripper" gravcomp="1">
      <inertial pos="0 0 0.045" mass="0.83" diaginertia="0.00135 0.00075 0.00095"/>
      <geom name="coupling_geom" type="cylinder" size="0.0375 0.007" pos="0 0 0.007"/>
      <geom name="palm_geom" size="0.03 0.062 0.033" pos="0 0 0.047" material="gripper_grey"/>
      <site name="tcp" pos="0 0 0.134"/>

      <body name="left_finger" pos="0 0.0425 0" gravcomp="1">
        <joint name="left_finger_joint" axis="0 -1 0" damping="800"/>
        <inertial pos="0 0.012 0.113" mass="0.035" diaginertia="0.000016 0.000014 0.000004"/>
        <geom name="left_finger_geom" size="0.011 0.008 0.034" pos="0 0.016 0.114"/>
        <geom name="left_pad_geom" class="gripper_pad" size="0.011 0.004 0.016" pos="0 0.004 0.134"/>
      </body>

      <body name="right_finger" pos="0 -0.0425 0" gravcomp="1">
        <joint name="right_finger_joint" axis="0 1 0"/>
        <inertial pos="0 -0.012 0.113" mass="0.035" diaginertia="0.000016 0.000014 0.000004"/>
        <geom name="right_finger_geom" size="0.011 0.008 0.034" pos="0 -0.016 0.114"/>
        <geom name="right_pad_geom" class="gripper_pad" size="0.011 0.004 0.016"
              pos="0 -0.004 0.134"/>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude name="exclude_fingers" body1="left_finger" body2="right_finger"/>
  </contact>

  <equality>
    <joint name="finger_coupling" joint1="right_finger_joint" joint2="left_finger_joint"
           polycoef="0 1 0 0 0" solref="0.004 1" solimp="0.95 0.99 0.001"/>
  </equality>

  <actuator>
    <!-- ctrl: left finger travel in m (0 open, 0.0425 closed; up to 0.0485: a target 6 mm
         past closed, GRIPPER_SQUEEZE, keeps the squeeze at the force limit at any width, as
         the force-regulated 2F-85 does). The stiff servo saturates at
         its 60 N limit until 6 mm from the target; against the left finger's 800 N·s/m
         damping the fingers then move at 60 / 800 = 75 mm/s each (the 2F-85 closes at
         20-150 mm/s), so pads never strike through thin walls; the 60 N drives both
         coupled fingers: each pad presses with 30 N (the 2F-85: 20-235 N).
         The speed limit is joint damping, not actuator kv: MuJoCo's implicit integration
         treats kv as unclamped and chatters when the force saturates. -->
    <position name="fingers" joint="left_finger_joint" kp="10000" ctrlrange="0 0.0485"
              forcerange="-60 60"/>
  </actuator>
</mujoco>
