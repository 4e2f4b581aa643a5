<mujoco model="base">
  <compiler angle="radian" meshdir="meshes/"/>
  <size njmax="500" nconmax="100"/>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.9 0.9 1" rgb2="0.2 0.3 0.4" width="256" height="256" colorspace="linear"/>
    <texture type="2d" colorspace="sRGB" name="texplane" file="/home/user/venv/robosuite/models/assets/textures/light-gray-floor-tile.png"/>
    <mesh name="can_mesh" content_type="model/stl" file="/home/user/venv/robosuite/models/assets/objects/meshes/can.stl"/>
    <material name="floorplane" texture="texplane" texrepeat="2 2"/>
  </asset>
  <worldbody>
    <light pos="1 1 1.5" dir="-0.2 -0.2 -1" type="directional" castshadow="false"/>
    <light pos="0 0 2" type="spot"/>
    <geom name="floor" type="plane" size="3 3 0.125" material="floorplane"/>
    <body name="Can_main" pos="0 0 0.86"><freejoint/><geom type="mesh" mesh="can_mesh"/></body>
  </worldbody>
</mujoco>
