<!-- Two rotary vanes on the two hinges of a planar arm (a shoulder and an elbow), each fed
     by its own servo valve from one pumped supply: the SARCOS elbow's vane on any hinge,
     several per model. Gravity acts in the arm's plane. -->
<mujoco model="two vanes">
  <compiler angle="radian"/>
  <option timestep="0.00025"/>
  <default>
    <default class="vane">
      <general dyntype="user" gaintype="user" biastype="user" actdim="4"/>
    </default>
  </default>
  <worldbody>
    <body name="upper" pos="0 0 1">
      <joint name="shoulder" type="hinge" axis="0 -1 0" range="-1.3 1.3" limited="true"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="4"/>
      <body name="fore" pos="0.4 0 0">
        <joint name="elbow_joint" type="hinge" axis="0 -1 0" range="-1.3 1.3" limited="true"/>
        <geom type="capsule" fromto="0 0 0 0.35 0 0" size="0.025" mass="2"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="supply" joint="shoulder" gear="0"
             dyntype="user" gaintype="user" biastype="user" actdim="1"/>
    <general name="shoulder" class="vane" joint="shoulder"/>
    <general name="elbow" class="vane" joint="elbow_joint"/>
  </actuator>
  <custom>
    <text name="hydromj:description" data="two SARCOS vanes on a planar arm, one pump"/>
    <text name="hydromj:supply" data="supply compensated_pump"/>
    <text name="hydromj:shoulder" data="vane sarcos_vane servo_40lpm"/>
    <text name="hydromj:elbow" data="vane sarcos_vane servo_40lpm"/>
    <!-- the shoulder's vane is twice the elbow's: it carries the whole arm -->
    <numeric name="hydromj:shoulder:vane:displacement_m3_per_rad" data="1e-5"/>
    <numeric name="hydromj:shoulder:vane:chamber_volume_m3" data="2e-5"/>
    <numeric name="hydromj:shoulder:valve:rated_current_a" data="0.01"/>
    <numeric name="hydromj:elbow:valve:rated_current_a" data="0.01"/>
    <numeric name="hydromj:waypoints:shoulder" data="0 1.2 1 1.5 2 1.0"/>
    <numeric name="hydromj:waypoints:elbow" data="0 1.2 0.5 1.2 1.5 0.7 2.5 1.4"/>
  </custom>
</mujoco>
