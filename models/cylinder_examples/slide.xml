<!-- A hydraulic cylinder on a slide joint pushing a 200 kg sled: the smallest model with a
     hydromj circuit. One supply actuator (declared once, drives nothing: gear 0) and one
     cylinder actuator; their kinds and presets are named in <custom>. -->
<mujoco model="slide cylinder">
  <compiler angle="radian"/>
  <option timestep="0.00025" gravity="0 0 0"/>
  <worldbody>
    <body name="sled">
      <joint name="sled" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.1 0.1 0.05" mass="200" rgba="0.8 0.3 0.2 1"/>
    </body>
  </worldbody>
  <actuator>
    <general name="supply" joint="sled" gear="0"
             dyntype="user" gaintype="user" biastype="user" actdim="1"/>
    <general name="ram" joint="sled"
             dyntype="user" gaintype="user" biastype="user" actdim="4"/>
  </actuator>
  <custom>
    <text name="hydromj:description" data="a cylinder pushing a 200 kg sled on a slide joint"/>
    <text name="hydromj:supply" data="supply ideal_210bar"/>
    <text name="hydromj:ram" data="cylinder boom_70_40 proportional_60lpm"/>
    <!-- the joint's 0 is 0.1 m out: fully retracted at qpos = -0.1 -->
    <numeric name="hydromj:ram:cylinder:retracted_length_m" data="-0.1"/>
  </custom>
</mujoco>
