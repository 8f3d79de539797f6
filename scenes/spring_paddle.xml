<!-- spring_paddle: a paddle on a spring: K = 100 N·m/rad in series with a face of 2000 N·m/rad at theta_e = 0.1 rad, 0.5 kg 0.25 m off the axis.
     Written by hydromj.environments.builder from the parameters below (SI units);
     `hydromj scene new KIND` writes your own. The contact solref is computed from the
     compiled model for the pair of bodies in contact (both inverse weights). -->
<mujoco model="spring_paddle">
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
    <text name="hydromj:description" data="a paddle on a spring: K = 100 N·m/rad in series with a face of 2000 N·m/rad at theta_e = 0.1 rad, 0.5 kg 0.25 m off the axis"/>
    <text name="hydromj:environment" data="spring_paddle"/>
    <numeric name="hydromj:environment:stiffness_nm_rad" data="100.0"/>
    <numeric name="hydromj:environment:damping_nm_s_rad" data="1.0"/>
    <numeric name="hydromj:environment:contact_stiffness_nm_rad" data="2000.0"/>
    <numeric name="hydromj:environment:angle_rad" data="0.1"/>
    <numeric name="hydromj:environment:inertia_kg_m2" data="0.01"/>
    <numeric name="hydromj:environment:mass_kg" data="0.5"/>
    <numeric name="hydromj:environment:mass_offset_m" data="0.25"/>
  </custom>
  <worldbody>
    <light name="hydromj_key" pos="-0.95889 -1.00751 0.914007" dir="0.640505 1.06751 -1.28101" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="hydromj_floor" type="plane" pos="-0.318385 0.06 -0.844007" size="1.89192 1.89192 0.05" material="hydromj_floor" contype="0" conaffinity="0"/>
    <camera name="scene" pos="0.705111 -1.4017 0.111128" xyaxes="0.819152 0.573576 -0 -0.148453 0.212012 0.965926" fovy="45"/>
    <body name="paddle" pos="0.0 0.06 0.0"><joint name="paddle" type="hinge" axis="0 1 0" stiffness="100.0" springref="0" damping="1.0"/><inertial pos="0.0 0.0 -0.25" mass="0.5" diaginertia="0.01 0.01 0.01"/><geom name="face" type="box" priority="1" size="0.3 0.3 0.3" pos="-0.3683180412123823 0.0 -0.4655553893120279" euler="0.0 0.1 0.0" condim="1" solref="-4500.17415534657 -0.0" solimp="0.0001 0.0001 0.001 0.5 2.0" rgba="0.5 0.8 0.4 0.6"/></body>
  </worldbody>
</mujoco>
