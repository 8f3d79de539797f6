<!-- An excavator-like boom: boom, stick and a tool (bucket) on three hinges, each lifted by a
     hydraulic cylinder along a spatial tendon between two sites; one pump with its relief
     valve and accumulator feeds the three spool valves. Proportions of a 2-3 t machine;
     every number and its reasoning in README.md. -->
<mujoco model="boom">
  <compiler angle="radian"/>
  <option timestep="0.0005"/>
  <default>
    <default class="cylinder">
      <general dyntype="user" gaintype="user" biastype="user" actdim="4"/>
    </default>
    <default class="link">
      <!-- contype 2, conaffinity 1: the links never touch one another (their pins are
           where they meet), but meet any geom of MuJoCo's default class, 1 and 1 -->
      <geom type="capsule" rgba="0.95 0.7 0.1 1" contype="2" conaffinity="1"/>
    </default>
  </default>
  <worldbody>
    <body name="base" pos="0 0 0">
      <geom name="house" type="box" pos="-0.2 0 0.5" size="0.5 0.6 0.5" rgba="0.3 0.3 0.3 1"
            contype="0" conaffinity="0"/>
      <site name="boom_foot" pos="0.35 0 0.45" size="0.03"/>
      <body name="boom" pos="0 0 1.0" euler="0 -0.5236 0">
        <joint name="boom" type="hinge" axis="0 -1 0" range="-0.45 0.5" limited="true"
               damping="50"/>
        <geom name="boom" class="link" fromto="0 0 0 2.2 0 0" size="0.08" mass="150"/>
        <site name="boom_eye" pos="1.0 0 -0.18" size="0.03"/>
        <site name="stick_foot" pos="1.2 0 0.25" size="0.03"/>
        <body name="stick" pos="2.2 0 0" euler="0 1.6 0">
          <joint name="stick" type="hinge" axis="0 -1 0" range="-0.85 0.82" limited="true"
                 damping="20"/>
          <geom name="stick" class="link" fromto="-0.3 0 0 1.1 0 0" size="0.06" mass="70"/>
          <site name="stick_eye" pos="-0.3 0 0" size="0.03"/>
          <site name="tool_foot" pos="0.25 0 0.12" size="0.03"/>
          <body name="tool" pos="1.1 0 0" euler="0 0.8 0">
            <joint name="tool" type="hinge" axis="0 -1 0" range="-1.1 0.9" limited="true"
                   damping="5"/>
            <site name="tool_eye" pos="-0.12 0 0.1" size="0.03"/>
            <!-- the bucket, welded to the tool's hinge: its plate, its edge (the task point)
                 and, at the pin, the wrist's force/torque sensor site (a body of no joint of
                 its own, so the sensor reads what the bucket meets) -->
            <body name="bucket">
              <geom name="tool" class="link" type="box" pos="0.25 0 0" size="0.25 0.25 0.04"
                    mass="50" rgba="0.5 0.5 0.55 1"/>
              <site name="tool_tip" pos="0.5 0 0" size="0.03"/>
              <!-- the cutting edge's contact (class 4, as the arm's tip: a scene's ground of
                   conaffinity 4 meets it alone, not the plate); massless -->
              <geom name="edge" type="sphere" pos="0.5 0 0" size="0.02" mass="0" contype="4"
                    conaffinity="0" rgba="0.8 0.2 0.1 1"/>
              <site name="wrist" pos="0 0 0" size="0.02"/>
              <site name="bucket_centre" pos="0.25 0 0" size="0.01"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="boom_line"><site site="boom_foot"/><site site="boom_eye"/></spatial>
    <spatial name="stick_line"><site site="stick_foot"/><site site="stick_eye"/></spatial>
    <spatial name="tool_line"><site site="tool_foot"/><site site="tool_eye"/></spatial>
  </tendon>
  <actuator>
    <general name="supply" joint="boom" gear="0"
             dyntype="user" gaintype="user" biastype="user" actdim="1"/>
    <general name="boom" class="cylinder" tendon="boom_line"/>
    <general name="stick" class="cylinder" tendon="stick_line"/>
    <general name="tool" class="cylinder" tendon="tool_line"/>
  </actuator>
  <sensor>
    <!-- what the tool's pin passes to the bucket: an arm scene's wrist sensor -->
    <force name="wrist_force" site="wrist"/>
    <torque name="wrist_torque" site="wrist"/>
    <!-- the bucket's own motion, which the controller takes out of the wrist's reading -->
    <accelerometer name="bucket_acceleration" site="bucket_centre"/>
    <frameangacc name="bucket_angular_acceleration" objtype="site" objname="bucket_centre"/>
  </sensor>
  <custom>
    <text name="hydromj:supply" data="supply excavator_pump"/>
    <text name="hydromj:boom" data="cylinder boom_70_40 proportional_60lpm"/>
    <text name="hydromj:stick" data="cylinder stick_63_35 proportional_60lpm"/>
    <text name="hydromj:tool" data="cylinder tool_50_30 proportional_60lpm"/>
    <numeric name="hydromj:boom:cylinder:retracted_length_m" data="0.8301"/>
    <numeric name="hydromj:stick:cylinder:retracted_length_m" data="0.7850"/>
    <numeric name="hydromj:tool:cylinder:retracted_length_m" data="0.6639"/>
  </custom>
</mujoco>
