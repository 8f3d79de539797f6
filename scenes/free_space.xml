<!-- free_space: the SARCOS elbow in free space, gravity only.
     Written by hydromj.environments.builder from the parameters below (SI units);
     `hydromj scene new KIND` writes your own. The contact solref is computed from the
     compiled model for the pair of bodies in contact (both inverse weights). -->
<mujoco model="free_space">
  <compiler angle="radian"/>
  <include file="../models/sarcos_elbow/elbow.xml"/>
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.4 0.4 0.4" specular="0.1 0.1 0.1"/>
    <rgba haze="0.15 0.2 0.25 1"/>
  </visual>
  <asset>
    <texture name="hydromj_sky" type="skybox" builtin="gradient" rgb1="0.42 0.55 0.68" rgb2="0.06 0.08 0.11" width="256" height="1536"/>
    <texture name="hydromj_floor" type="2d" builtin="checker" rgb1="0.27 0.29 0.31" rgb2="0.2 0.22 0.24" width="256" height="256" mark="edge" markrgb="0.34 0.36 0.38"/>
    <material name="hydromj_floor" texture="hydromj_floor" texrepeat="4 4" texuniform="true" reflectance="0.08"/>
  </asset>
  <custom>
    <text name="hydromj:description" data="the SARCOS elbow in free space, gravity only"/>
    <text name="hydromj:environment" data="free_space"/>
  </custom>
  <worldbody>
    <light name="hydromj_key" pos="-0.435 -0.6975 0.64" dir="0.435 0.725 -0.87" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="hydromj_floor" type="plane" pos="0 0.0275 -0.57" size="1 1 0.05" material="hydromj_floor" contype="0" conaffinity="0"/>
    <camera name="scene" pos="0.539392 -0.742832 0.0219798" xyaxes="0.819152 0.573576 -0 -0.148453 0.212012 0.965926" fovy="45"/>
  </worldbody>
</mujoco>
