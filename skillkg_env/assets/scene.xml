<!--
  Viewer scene for the assets alone (MuJoCo Menagerie style): the UR5 on a floor, with the
  gripper model beside it. `python -m mujoco.viewer --mjcf skillkg_env/assets/scene.xml`.
  The task scenes (platform, areas, objects, particles, the gripper on the flange) are composed
  in Python by skillkg_env.sim.scene.build_scene.
-->
<mujoco model="ur5_assets_scene">
  <asset>
    <model name="ur5" file="ur5.xml"/>
    <model name="gripper" file="gripper_2f85.xml"/>
    <texture name="grid_texture" type="2d" builtin="checker" rgb1="0.3 0.32 0.34"
             rgb2="0.25 0.27 0.29" width="256" height="256"/>
    <material name="grid_material" texture="grid_texture" texrepeat="8 8"/>
  </asset>
  <worldbody>
    <light name="top_light" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.05" material="grid_material"/>
    <frame name="ur5_mount">
      <attach model="ur5" body="base" prefix="ur5/"/>
    </frame>
    <frame name="gripper_stand" pos="0.4 0.4 0.2">
      <attach model="gripper" body="gripper_base" prefix="gripper/"/>
    </frame>
  </worldbody>
</mujoco>
