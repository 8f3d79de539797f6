<!-- A boom and a stick lifted by cylinders on spool valves, and a wrist turned by a rotary
     vane on the SARCOS elbow's jet-pipe servovalve: three valves of two kinds on one pump
     with its relief valve and accumulator. The boom's and the stick's geometry are the
     boom model's (models/boom); the wrist's vane is four times the elbow's displacement
     (it carries a 30 kg tool, about 75 N·m at its hinge). -->
<mujoco model="jet_pipe_wrist">
  <compiler angle="radian"/>
  <option timestep="0.0005"/>
  <default>
    <default class="cylinder">
      <general dyntype="user" gaintype="user" biastype="user" actdim="4"/>
    </default>
    <default class="link">
      <geom type="capsule" rgba="0.95 0.7 0.1 1" contype="2" conaffinity="1"/>
    </default>
  </default>
  <!-- what a viewer and a video show: a sky, a floor that touches nothing, a key light and a
       camera on the machine (the boom's scenes' own) -->
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.4 0.4 0.4" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.42 0.55 0.68" rgb2="0.06 0.08 0.11" width="256" height="1536"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.27 0.29 0.31" rgb2="0.2 0.22 0.24" width="256" height="256" mark="edge" markrgb="0.34 0.36 0.38"/>
    <material name="floor" texture="floor" texrepeat="4 4" texuniform="true" reflectance="0.08"/>
  </asset>
  <worldbody>
    <light name="key" pos="-1.7 -5 7.2" dir="3 5 -6" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="floor" type="plane" pos="1.3 0 -0.05" size="10 10 0.05" material="floor" contype="0" conaffinity="0"/>
    <camera name="scene" pos="-2.79 -5.84 3.13" xyaxes="0.819 -0.574 0 0.148 0.212 0.966" fovy="45"/>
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
          <body name="tool" pos="1.1 0 0" euler="0 0.8 0">
            <joint name="wrist" type="hinge" axis="0 -1 0" range="-1.1 0.9" limited="true"
                   damping="2"/>
            <geom name="tool" class="link" type="box" pos="0.25 0 0" size="0.25 0.2 0.04"
                  mass="30" rgba="0.5 0.5 0.55 1"/>
            <site name="tool_tip" pos="0.5 0 0" size="0.03"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="boom_line"><site site="boom_foot"/><site site="boom_eye"/></spatial>
    <spatial name="stick_line"><site site="stick_foot"/><site site="stick_eye"/></spatial>
  </tendon>
  <actuator>
    <general name="supply" joint="boom" gear="0"
             dyntype="user" gaintype="user" biastype="user" actdim="1"/>
    <general name="boom" class="cylinder" tendon="boom_line"/>
    <general name="stick" class="cylinder" tendon="stick_line"/>
    <!-- the jet pipe's nine states: torque motor, tip, ports, lines, chambers -->
    <general name="wrist" joint="wrist" dyntype="user" gaintype="user" biastype="user"
             actdim="9"/>
  </actuator>
  <custom>
    <text name="hydromj:description" data="a boom and a stick on spool valves, a jet-pipe wrist vane, one pump"/>
    <text name="hydromj:supply" data="supply excavator_pump"/>
    <text name="hydromj:boom" data="cylinder boom_70_40 proportional_60lpm"/>
    <text name="hydromj:stick" data="cylinder stick_63_35 proportional_60lpm"/>
    <text name="hydromj:wrist" data="vane sarcos_vane sarcos_jet_pipe"/>
    <numeric name="hydromj:boom:cylinder:retracted_length_m" data="0.8301"/>
    <numeric name="hydromj:stick:cylinder:retracted_length_m" data="0.7850"/>
    <numeric name="hydromj:wrist:vane:displacement_m3_per_rad" data="2e-5"/>
    <numeric name="hydromj:wrist:vane:chamber_volume_m3" data="4e-5"/>
    <!-- its servo's own gain: the jet pipe's rated current is 1 A, the spool valves' 10 mA;
         4 A/rad opens it fully at 0.25 rad of error -->
    <numeric name="hydromj:wrist:servo:angle_gain_a_per_rad" data="4"/>
    <!-- a vane's waypoints run along its travel, from its end: 1.2 rad is the hinge at 0 -->
    <numeric name="hydromj:waypoints:wrist" data="0 1.2 1.0 1.6"/>
  </custom>
</mujoco>
