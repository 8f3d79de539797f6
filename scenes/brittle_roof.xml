<!-- brittle_roof: a brittle roof: K_e = 112.985 N·m/rad at theta_e = 0.1 rad, gives way at 1.5 N·m.
     Written by hydromj.environments.builder from the parameters below (SI units);
     `hydromj scene new KIND` writes your own. The contact solref is computed from the
     compiled model for the pair of bodies in contact (both inverse weights). -->
<mujoco model="brittle_roof">
  <compiler angle="radian"/>
  <include file="../models/sarcos_elbow/elbow.xml"/>
  <custom>
    <text name="hydromj:description" data="a brittle roof: K_e = 112.985 N·m/rad at theta_e = 0.1 rad, gives way at 1.5 N·m"/>
    <text name="hydromj:environment" data="brittle_roof"/>
    <numeric name="hydromj:environment:stiffness_nm_rad" data="112.98482902761668"/>
    <numeric name="hydromj:environment:angle_rad" data="0.1"/>
    <numeric name="hydromj:environment:damping_nm_s_rad" data="0.0"/>
    <numeric name="hydromj:environment:break_torque_nm" data="1.5"/>
  </custom>
  <worldbody>
    <light pos="0 -2 1" dir="0 1 -0.5"/>
    <body name="roof" mocap="true" pos="0.0 0.06 0.0"><geom name="face" type="box" priority="1" size="0.3 0.3 0.3" pos="-0.3683180412123823 0.0 -0.4655553893120279" euler="0.0 0.1 0.0" condim="1" solref="-25.973523914394644 -0.0" solimp="0.0001 0.0001 0.001 0.5 2.0" rgba="0.7 0.4 0.3 0.8"/></body>
  </worldbody>
</mujoco>
