<!-- A cylinder between two bodies: a 1 m lever hinged at the origin, lifted by a cylinder
     along a spatial tendon from a base site on the ground to a site on the lever. MuJoCo's
     tendon gives the cylinder's length and velocity and turns its force into the hinge's
     torque through its moment (the lever arm); gravity pulls the lever down. -->
<mujoco model="lever cylinder">
  <compiler angle="radian"/>
  <option timestep="0.00025"/>
  <worldbody>
    <site name="base" pos="0.2 0 -0.6" size="0.02"/>
    <body name="lever">
      <joint name="hinge" type="hinge" axis="0 -1 0" range="-0.35 0.6" limited="true"/>
      <geom type="capsule" fromto="0 0 0 1 0 0" size="0.04" mass="100"/>
      <site name="eye" pos="0.5 0 0" size="0.02"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="ram_line">
      <site site="base"/>
      <site site="eye"/>
    </spatial>
  </tendon>
  <actuator>
    <general name="supply" joint="hinge" gear="0"
             dyntype="user" gaintype="user" biastype="user" actdim="1"/>
    <general name="ram" tendon="ram_line"
             dyntype="user" gaintype="user" biastype="user" actdim="4"/>
  </actuator>
  <custom>
    <text name="hydromj:description" data="a 1 m, 100 kg lever lifted by a cylinder between two sites"/>
    <text name="hydromj:supply" data="supply excavator_pump"/>
    <text name="hydromj:ram" data="cylinder stick_63_35 proportional_60lpm"/>
    <!-- pin to pin 0.55 m fully retracted: the lever level is 0.121 m out -->
    <numeric name="hydromj:ram:cylinder:retracted_length_m" data="0.55"/>
  </custom>
</mujoco>
