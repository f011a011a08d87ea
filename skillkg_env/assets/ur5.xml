<!--
  UR5 (CB-series) arm written for SkillKG-Gym from Universal Robots' published standard DH
  parameters (see README.md). Units: m, kg, rad, N, N·m, s.

  Body frames: body `<link>` sits at DH frame {i-1} and rotates about its local z axis
  (joint i), so the child of body i is placed at (a_i, 0, d_i) with orientation Rx(alpha_i).
  The flange site `attachment_site` is DH frame {6}. Geoms are primitives (cylinders and
  capsules) sized after the real arm's housings and tubes, including the physical shoulder
  (0.13585 m) and elbow (-0.1197 m) offsets that the DH model folds into d4.

  Masses and centres of mass: the UR article (centres converted from DH frame {i} into these
  body frames); inertias: solid-cylinder approximations of each link.
-->
<mujoco model="ur5">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <default class="ur5">
      <joint type="hinge" axis="0 0 1" limited="true" range="-6.28318530718 6.28318530718"
             armature="0.1" damping="1.0" actuatorgravcomp="true"/>
      <geom type="capsule" contype="1" conaffinity="1" condim="3" friction="0.8 0.02 0.001"
            group="2" material="ur5_grey"/>
      <site group="4" size="0.005" rgba="1 0 0 1"/>
      <!-- Size-3 joints (base, shoulder, elbow): peak torque 150 N·m. -->
      <default class="ur5_size3">
        <position kp="2500" kv="150" forcerange="-150 150" ctrlrange="-6.28318530718 6.28318530718"/>
      </default>
      <!-- Size-1 joints (wrists): peak torque 28 N·m. -->
      <default class="ur5_size1">
        <joint armature="0.05" damping="0.5"/>
        <position kp="500" kv="25" forcerange="-28 28" ctrlrange="-6.28318530718 6.28318530718"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="ur5_grey" rgba="0.75 0.77 0.80 1"/>
    <material name="ur5_blue" rgba="0.30 0.55 0.80 1"/>
    <material name="ur5_black" rgba="0.12 0.12 0.14 1"/>
  </asset>

  <worldbody>
    <!-- DH frame {0}: the mounting plane, z up. Gravity-compensated like UR's controller. -->
    <body name="base" childclass="ur5" gravcomp="1">
      <inertial pos="0 0 0.025" mass="4.0" diaginertia="0.00608 0.00608 0.01125"/>
      <geom name="base_geom" type="cylinder" size="0.075 0.0125" pos="0 0 0.0125"
            material="ur5_black"/>
      <site name="base_site" pos="0 0 0"/>

      <body name="shoulder_link" gravcomp="1">
        <joint name="shoulder_pan_joint"/>
        <inertial pos="0 -0.00193 0.063549" mass="3.7" diaginertia="0.01027 0.01027 0.00666"/>
        <geom name="shoulder_link_geom" type="cylinder" fromto="0 0 0.025 0 0 0.089159"
              size="0.06" material="ur5_blue"/>
        <geom name="shoulder_housing_geom" type="cylinder" fromto="0 0.06 0.089159 0 -0.06 0.089159"
              size="0.06" material="ur5_blue"/>

        <!-- DH frame {1}: z = shoulder axis. -->
        <body name="upper_arm_link" pos="0 0 0.089159" quat="0.70710678 0.70710678 0 0"
              gravcomp="1">
          <joint name="shoulder_lift_joint"/>
          <inertial pos="-0.2125 0 0.11336" mass="8.393" diaginertia="0.0151 0.1339 0.1339"/>
          <geom name="upper_arm_housing_geom" type="cylinder" fromto="0 0 0.07 0 0 0.19"
                size="0.06" material="ur5_blue"/>
          <geom name="upper_arm_geom" fromto="-0.065 0 0.13585 -0.36 0 0.13585" size="0.05"/>
          <geom name="elbow_housing_geom" type="cylinder" fromto="-0.425 0 0.095 -0.425 0 0.19"
                size="0.055" material="ur5_blue"/>

          <!-- DH frame {2}: the elbow. -->
          <body name="forearm_link" pos="-0.425 0 0" gravcomp="1">
            <joint name="elbow_joint" range="-3.14159265359 3.14159265359"/>
            <inertial pos="-0.24225 0 0.0265" mass="2.33" diaginertia="0.0029 0.0313 0.0313"/>
            <geom name="forearm_housing_geom" type="cylinder" fromto="0 0 -0.03 0 0 0.095"
                  size="0.05" material="ur5_blue"/>
            <geom name="forearm_geom" fromto="-0.055 0 0.01615 -0.345 0 0.01615" size="0.04"/>
            <geom name="wrist_1_housing_geom" type="cylinder"
                  fromto="-0.39225 0 -0.025 -0.39225 0 0.06" size="0.045" material="ur5_blue"/>

            <!-- DH frame {3}: wrist 1. -->
            <body name="wrist_1_link" pos="-0.39225 0 0" gravcomp="1">
              <joint name="wrist_1_joint" class="ur5_size1"/>
              <inertial pos="0 -0.01634 0.10735" mass="1.219"
                        diaginertia="0.00163 0.00163 0.00123"/>
              <geom name="wrist_1_link_geom" type="cylinder" fromto="0 0 0.062 0 0 0.15415"
                    size="0.045" material="ur5_blue"/>

              <!-- DH frame {4}: wrist 2. -->
              <body name="wrist_2_link" pos="0 0 0.10915" quat="0.70710678 0.70710678 0 0"
                    gravcomp="1">
                <joint name="wrist_2_joint" class="ur5_size1"/>
                <inertial pos="0 0.01634 0.09645" mass="1.219"
                          diaginertia="0.00163 0.00163 0.00123"/>
                <geom name="wrist_2_link_geom" type="cylinder" fromto="0 0 0.047 0 0 0.1397"
                      size="0.045" material="ur5_blue"/>

                <!-- DH frame {5}: wrist 3. -->
                <body name="wrist_3_link" pos="0 0 0.09465" quat="0.70710678 -0.70710678 0 0"
                      gravcomp="1">
                  <joint name="wrist_3_joint" class="ur5_size1"/>
                  <inertial pos="0 0 0.081141" mass="0.1879"
                            diaginertia="0.0000911 0.0000911 0.000132"/>
                  <geom name="wrist_3_link_geom" type="cylinder" fromto="0 0 0.047 0 0 0.0823"
                        size="0.0375" material="ur5_black"/>
                  <!-- DH frame {6}: the tool flange, z out of the flange. -->
                  <site name="attachment_site" pos="0 0 0.0823"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- Housings that touch by construction across one joint. -->
    <!-- The base is welded to the world, so parent filtering does not cover its child. -->
    <exclude name="exclude_base_shoulder" body1="base" body2="shoulder_link"/>
    <exclude name="exclude_base_upper_arm" body1="base" body2="upper_arm_link"/>
    <exclude name="exclude_forearm_wrist_2" body1="forearm_link" body2="wrist_2_link"/>
  </contact>

  <actuator>
    <position name="shoulder_pan" joint="shoulder_pan_joint" class="ur5_size3"/>
    <position name="shoulder_lift" joint="shoulder_lift_joint" class="ur5_size3"/>
    <position name="elbow" joint="elbow_joint" class="ur5_size3"
              ctrlrange="-3.14159265359 3.14159265359"/>
    <position name="wrist_1" joint="wrist_1_joint" class="ur5_size1"/>
    <position name="wrist_2" joint="wrist_2_joint" class="ur5_size1"/>
    <position name="wrist_3" joint="wrist_3_joint" class="ur5_size1"/>
  </actuator>

  <keyframe>
    <!-- Upper arm vertical, forearm horizontal, flange pointing down, facing the base's +x
         (the DH zero stretches the arm along -x). -->
    <key name="home"
         qpos="3.14159265359 -1.57079632679 1.57079632679 -1.57079632679 -1.57079632679 0"
         ctrl="3.14159265359 -1.57079632679 1.57079632679 -1.57079632679 -1.57079632679 0"/>
  </keyframe>
</mujoco>
