<!-- spring_paddle: a paddle on a spring: K = 100 N·m/rad in series with a face of 2000 N·m/rad at theta_e = 0.1 rad, 0.5 kg 0.25 m off the axis.
     Written by hydromj.environments.builder from the parameters below (SI units);
     `hydromj scene new KIND` writes your own. The contact solref is computed from the
     compiled model for the pair of bodies in contact (both inverse weights). -->
<mujoco model="spring_paddle">
  <compiler angle="radian"/>
  <include file="../models/sarcos_elbow/elbow.xml"/>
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
    <light pos="0 -2 1" dir="0 1 -0.5"/>
    <body name="paddle" pos="0.0 0.06 0.0"><joint name="paddle" type="hinge" axis="0 1 0" stiffness="100.0" springref="0" damping="1.0"/><inertial pos="0.0 0.0 -0.25" mass="0.5" diaginertia="0.01 0.01 0.01"/><geom name="face" type="box" priority="1" size="0.3 0.3 0.3" pos="-0.3683180412123823 0.0 -0.4655553893120279" euler="0.0 0.1 0.0" condim="1" solref="-4500.17415534657 -0.0" solimp="0.0001 0.0001 0.001 0.5 2.0" rgba="0.5 0.8 0.4 0.6"/></body>
  </worldbody>
</mujoco>
