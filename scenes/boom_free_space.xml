<mujoco model="boom_free_space">
  <!-- The excavator-like boom in free space: boom, stick and tool cylinders follow their
       waypoints (a lift, a reach and a curl), one pump and relief valve feeding all three. -->
  <compiler angle="radian"/>
  <include file="../models/boom/boom.xml"/>
  <worldbody>
    <geom name="floor" type="plane" size="6 6 0.1" rgba="0.6 0.65 0.6 1" contype="0"
          conaffinity="0"/>
  </worldbody>
  <custom>
    <text name="hydromj:description" data="the boom in free space: lift, reach and curl on one pump"/>
    <!-- staggered, so that the 40 L/min pump keeps up: t0 x0 t1 x1 ... [s, m] -->
    <numeric name="hydromj:waypoints:boom" data="0 0.25 1.2 0.32"/>
    <numeric name="hydromj:waypoints:stick" data="0 0.225 0.8 0.225 2.0 0.16"/>
    <numeric name="hydromj:waypoints:tool" data="0 0.175 1.8 0.175 2.8 0.25"/>
  </custom>
</mujoco>
