<mujoco model="arm_free_space">
  <!-- The SARCOS-like arm in free space: each joint's vane follows its waypoints under a
       position servo, one 3000 psi supply for all three. -->
  <compiler angle="radian"/>
  <include file="../models/sarcos_arm/arm.xml"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.6 0.65 0.6 1" contype="0"
          conaffinity="0"/>
  </worldbody>
  <custom>
    <text name="hydromj:description" data="the SARCOS-like arm in free space: three vanes on one supply"/>
    <!-- waypoints are angles along each vane's travel (0 at one stop, 1.2 at mid) [s, rad] -->
    <numeric name="hydromj:waypoints:shoulder" data="0 1.2 1 1.6 2 1.0"/>
    <numeric name="hydromj:waypoints:elbow" data="0 1.2 0.5 1.2 1.5 0.8 2.5 1.3"/>
    <numeric name="hydromj:waypoints:wrist" data="0 1.2 1 0.9 2 1.4"/>
  </custom>
</mujoco>
