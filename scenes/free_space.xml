<!-- The elbow in free space: no environment, gravity only. -->
<mujoco model="free_space">
  <compiler angle="radian"/>
  <include file="../models/sarcos_elbow/elbow.xml"/>
  <custom>
    <text name="hydromj:description" data="the SARCOS elbow in free space, gravity only"/>
  </custom>
  <worldbody>
    <light pos="0 -2 1" dir="0 1 -0.5"/>
  </worldbody>
</mujoco>
