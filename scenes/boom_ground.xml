<mujoco model="boom_ground">
  <!-- The boom presses its tool onto the ground: the boom cylinder is commanded past the
       contact, so the tool's edge meets a stiff slab and the pressures build towards what
       the supply holds; the stick and tool cylinders hold their positions. -->
  <compiler angle="radian"/>
  <include file="../models/boom/boom.xml"/>
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.4 0.4 0.4" specular="0.1 0.1 0.1"/>
    <rgba haze="0.15 0.2 0.25 1"/>
  </visual>
  <asset>
    <texture name="hydromj_sky" type="skybox" builtin="gradient" rgb1="0.42 0.55 0.68" rgb2="0.06 0.08 0.11" width="256" height="1536"/>
    <texture name="hydromj_floor" type="2d" builtin="checker" rgb1="0.27 0.29 0.31" rgb2="0.2 0.22 0.24" width="256" height="256" mark="edge" markrgb="0.34 0.36 0.38"/>
    <material name="hydromj_floor" texture="hydromj_floor" texrepeat="4 4" texuniform="true" reflectance="0.08"/>
  </asset>
  <worldbody>
    <light name="hydromj_key" pos="-1.7 -5 7.22268" dir="3 5 -6" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="hydromj_floor" type="plane" pos="1.3 0 -0.05" size="10 10 0.05" material="hydromj_floor" contype="0" conaffinity="0"/>
    <camera name="scene" pos="-2.78894 -5.83962 3.13285" xyaxes="0.819152 -0.573576 0 0.148453 0.212012 0.965926" fovy="45"/>
    <geom name="ground" type="box" pos="2.3 0 0.35" size="1.0 1.0 0.2" rgba="0.55 0.45 0.35 1"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
  </worldbody>
  <custom>
    <text name="hydromj:description" data="the boom presses its tool onto a stiff slab of ground"/>
    <numeric name="hydromj:waypoints:boom" data="0 0.25 1.5 0.17"/>
  </custom>
</mujoco>
