<mujoco model="boom_ground">
  <!-- The boom presses its tool onto the ground: the boom cylinder is commanded past the
       contact, so the tool's edge meets a stiff slab and the pressures build towards what
       the supply holds; the stick and tool cylinders hold their positions. -->
  <compiler angle="radian"/>
  <include file="../models/boom/boom.xml"/>
  <worldbody>
    <geom name="ground" type="box" pos="2.3 0 0.35" size="1.0 1.0 0.2" rgba="0.55 0.45 0.35 1"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
  </worldbody>
  <custom>
    <text name="hydromj:description" data="the boom presses its tool onto a stiff slab of ground"/>
    <numeric name="hydromj:waypoints:boom" data="0 0.25 1.5 0.17"/>
  </custom>
</mujoco>
