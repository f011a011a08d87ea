<!--
  SkillKG-Gym manipulation platform (the scene root): floor, table, the paper's four fixed
  areas, lights, cameras and the physics options. Units: m, kg, s.

  The table top is at z = 0.75 m; the UR5 mounts at `robot_mount` (the world origin on the
  table's back edge region, base x along world x). Its DH zero configuration (the model's
  default pose) stretches the arm backwards, off the table, so objects can start asleep;
  `home` turns the base by pi to face the table (+x). The area coordinates are mirrored by
  the constants in skillkg_env/sim/scene.py (a test checks they agree).
-->
<mujoco model="skillkg_scene">
  <compiler angle="radian" autolimits="true"/>
  <!-- 2 ms step, implicit damping for the position actuators' kv terms. Sleeping islands:
       objects and particles at rest (below 1 mm/s) drop out of the pipeline until something
       awake touches them; the actuated robot never sleeps. -->
  <option timestep="0.002" integrator="implicitfast" cone="pyramidal" solver="Newton"
          iterations="30" ls_iterations="10" tolerance="1e-8" sleep_tolerance="0.001">
    <flag sleep="enable"/>
  </option>

  <visual>
    <global offwidth="640" offheight="480" azimuth="180" elevation="-25"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.4 0.4 0.4" specular="0.1 0.1 0.1"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <texture name="floor_texture" type="2d" builtin="checker" rgb1="0.32 0.34 0.36"
             rgb2="0.26 0.28 0.30" width="256" height="256"/>
    <texture name="sky_texture" type="skybox" builtin="gradient" rgb1="0.6 0.7 0.8"
             rgb2="0.1 0.1 0.15" width="256" height="256"/>
    <material name="floor_material" texture="floor_texture" texrepeat="6 6" reflectance="0.05"/>
    <material name="table_material" rgba="0.82 0.74 0.62 1"/>
    <material name="leg_material" rgba="0.35 0.35 0.37 1"/>
    <material name="production_material" rgba="0.85 0.25 0.20 1"/>
    <material name="material_1_material" rgba="0.20 0.55 0.85 1"/>
    <material name="material_2_material" rgba="0.25 0.70 0.35 1"/>
    <material name="stirring_material" rgba="0.90 0.75 0.20 1"/>
  </asset>

  <worldbody>
    <light name="key_light" pos="0.8 -0.6 2.4" dir="-0.3 0.25 -1" diffuse="0.7 0.7 0.7"
           castshadow="true"/>
    <light name="fill_light" pos="-0.5 0.8 2.2" dir="0.4 -0.3 -1" diffuse="0.35 0.35 0.35"
           castshadow="false"/>
    <!-- Table and floor take priority in their contacts: rolling friction (condim 6) stops
         spilled particles, which are frictionless inside containers, where they land. -->
    <geom name="floor" type="plane" size="3 3 0.05" material="floor_material" priority="2"
          condim="6" friction="1.0 0.01 0.01"/>

    <!-- Table: 1.1 m x 1.2 m top, 0.04 m thick, top surface at z = 0.75 m. -->
    <body name="table">
      <geom name="table_top" type="box" size="0.55 0.6 0.02" pos="0.35 0 0.73"
            material="table_material" priority="2" condim="6" friction="0.8 0.01 0.01"/>
      <geom name="table_leg_0" type="box" size="0.025 0.025 0.355" pos="-0.15 -0.55 0.355"
            material="leg_material"/>
      <geom name="table_leg_1" type="box" size="0.025 0.025 0.355" pos="-0.15 0.55 0.355"
            material="leg_material"/>
      <geom name="table_leg_2" type="box" size="0.025 0.025 0.355" pos="0.85 -0.55 0.355"
            material="leg_material"/>
      <geom name="table_leg_3" type="box" size="0.025 0.025 0.355" pos="0.85 0.55 0.355"
            material="leg_material"/>
      <site name="robot_mount" pos="0 0 0.75" size="0.01" group="4"/>

      <!-- The four fixed areas (paper, section 6.2), as the make-drink catalogue places them:
           0.2 m x 0.2 m thin visual squares + a site at each centre on the table surface. -->
      <geom name="production_area_marker" type="box" size="0.1 0.1 0.0005" pos="0.5 0 0.7505"
            material="production_material" contype="0" conaffinity="0" group="1"/>
      <site name="production_area" pos="0.5 0 0.75" size="0.01" group="4"/>
      <geom name="material_area_1_marker" type="box" size="0.1 0.1 0.0005" pos="0.35 0.3 0.7505"
            material="material_1_material" contype="0" conaffinity="0" group="1"/>
      <site name="material_area_1" pos="0.35 0.3 0.75" size="0.01" group="4"/>
      <geom name="material_area_2_marker" type="box" size="0.1 0.1 0.0005"
            pos="0.35 -0.3 0.7505" material="material_2_material" contype="0" conaffinity="0"
            group="1"/>
      <site name="material_area_2" pos="0.35 -0.3 0.75" size="0.01" group="4"/>
      <geom name="stirring_area_marker" type="box" size="0.1 0.1 0.0005" pos="0.65 0.22 0.7505"
            material="stirring_material" contype="0" conaffinity="0" group="1"/>
      <site name="stirring_area" pos="0.65 0.22 0.75" size="0.01" group="4"/>
    </body>

    <!-- Cameras: `front` is the rgb_array camera (from +x, looking back over the table). -->
    <camera name="front" pos="1.65 0 1.45" xyaxes="0 1 0 -0.6 0 1.25" fovy="50"/>
    <camera name="top" pos="0.4 0 2.3" xyaxes="0 1 0 -1 0 0" fovy="45"/>
    <camera name="side" pos="0.45 -1.5 1.3" xyaxes="1 0 0 0 0.45 1" fovy="50"/>
  </worldbody>
</mujoco>
