<!-- free_space: the SARCOS elbow in free space, gravity only.
     Written by hydromj.environments.builder from the parameters below (SI units);
     `hydromj scene new KIND` writes your own. The contact solref is computed from the
     compiled model for the pair of bodies in contact (both inverse weights). -->
<mujoco model="free_space">
  <compiler angle="radian"/>
  <include file="../models/sarcos_elbow/elbow.xml"/>
  <custom>
    <text name="hydromj:description" data="the SARCOS elbow in free space, gravity only"/>
    <text name="hydromj:environment" data="free_space"/>
  </custom>
  <worldbody>
    <light pos="0 -2 1" dir="0 1 -0.5"/>
  </worldbody>
</mujoco>
