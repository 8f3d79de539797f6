<!-- A SARCOS-like hydraulic arm in its pitch plane: shoulder, elbow and wrist on hinges about
     -y, each turned by a rotary vane fed by its own miniature servo valve, one ideal 3000 psi
     supply (the elbow's); a force/torque sensor at the wrist flange, a tool beyond it. The
     elbow's vane is the SARCOS elbow's; the shoulder's is twice it, the wrist's a third: each
     number and its reasoning in README.md. Every vane is folded (actdim 6): its rotor and the
     flexible shaft to its link ride in the circuit's implicit block
     (hydromj.hydraulics.circuit_rotor), MuJoCo turns each hinge by its shaft's torque. -->
<mujoco model="sarcos_arm">
  <compiler angle="radian"/>
  <option timestep="0.00025"/>
  <default>
    <default class="vane">
      <general dyntype="user" gaintype="user" biastype="user" actdim="6"/>
    </default>
    <default class="link">
      <geom type="capsule" rgba="0.75 0.75 0.8 1" contype="2" conaffinity="1"/>
    </default>
  </default>
  <worldbody>
    <!-- The pitch plane seen from the side (-y), for renders and videos. -->
    <camera name="side" pos="0.45 -2.4 0.75" xyaxes="1 0 0 0 0 1" fovy="35"/>
    <light name="key" pos="0.5 -1.5 2.5" dir="0 0.5 -1" diffuse="0.8 0.8 0.8"/>
    <geom name="pedestal" type="cylinder" pos="0 0 0.45" size="0.08 0.45" rgba="0.3 0.3 0.3 1"
          contype="0" conaffinity="0"/>
    <body name="upper_arm" pos="0 0 1.0" euler="0 0.7854 0">
      <joint name="shoulder" type="hinge" axis="0 -1 0" range="-1.3 1.3" limited="true"
             damping="2"/>
      <geom name="upper_arm" class="link" fromto="0 0 0 0.3 0 0" size="0.045" mass="6"/>
      <body name="forearm" pos="0.3 0 0" euler="0 -0.7854 0">
        <joint name="elbow" type="hinge" axis="0 -1 0" range="-1.3 1.3" limited="true"
               damping="1"/>
        <geom name="forearm" class="link" fromto="0 0 0 0.3 0 0" size="0.035" mass="4"/>
        <body name="hand" pos="0.3 0 0">
          <joint name="wrist" type="hinge" axis="0 -1 0" range="-1.3 1.3" limited="true"
                 damping="0.2"/>
          <geom name="wrist" class="link" fromto="0 0 0 0.05 0 0" size="0.03" mass="0.5"/>
          <body name="tool" pos="0.05 0 0">
            <site name="flange" pos="0 0 0" size="0.01"/>
            <geom name="tool" class="link" type="box" pos="0.05 0 0" size="0.05 0.03 0.02"
                  mass="1.0" rgba="0.9 0.4 0.1 1"/>
            <site name="tool_tip" pos="0.1 0 0" size="0.01"/>
            <site name="tool_com" pos="0.05 0 0" size="0.005"/>
            <geom name="tip" type="sphere" pos="0.1 0 0" size="0.01" mass="0" contype="4"
                  conaffinity="0" rgba="0.9 0.1 0.1 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="supply" joint="shoulder" gear="0"
             dyntype="user" gaintype="user" biastype="user" actdim="1"/>
    <general name="shoulder" class="vane" joint="shoulder"/>
    <general name="elbow" class="vane" joint="elbow"/>
    <general name="wrist" class="vane" joint="wrist"/>
  </actuator>
  <sensor>
    <force name="wrist_force" site="flange"/>
    <torque name="wrist_torque" site="flange"/>
    <accelerometer name="tool_acceleration" site="tool_com"/>
    <frameangacc name="tool_angular_acceleration" objtype="site" objname="tool_com"/>
  </sensor>
  <custom>
    <text name="hydromj:supply" data="supply sarcos_3000psi"/>
    <text name="hydromj:shoulder" data="vane sarcos_vane servo_4lpm"/>
    <text name="hydromj:elbow" data="vane sarcos_vane servo_4lpm"/>
    <text name="hydromj:wrist" data="vane sarcos_vane servo_4lpm"/>
    <numeric name="hydromj:shoulder:vane:displacement_m3_per_rad" data="1e-5"/>
    <numeric name="hydromj:shoulder:vane:chamber_volume_m3" data="2e-5"/>
    <numeric name="hydromj:shoulder:vane:coulomb_friction_nm" data="4"/>
    <numeric name="hydromj:wrist:vane:displacement_m3_per_rad" data="1.7e-6"/>
    <numeric name="hydromj:wrist:vane:chamber_volume_m3" data="3.4e-6"/>
    <numeric name="hydromj:wrist:vane:coulomb_friction_nm" data="0.7"/>
    <numeric name="hydromj:wrist:vane:end_stop_stiffness_nm_rad" data="3000"/>
    <!-- Rotors and shafts (README.md): the elbow's, the shoulder's and the wrist's scaled. -->
    <numeric name="hydromj:shoulder:rotor:inertia_kg_m2" data="6.3e-3"/>
    <numeric name="hydromj:shoulder:rotor:damping_nm_s_rad" data="0"/>
    <numeric name="hydromj:shoulder:rotor:shaft_stiffness_nm_rad" data="5e4"/>
    <numeric name="hydromj:shoulder:rotor:shaft_damping_nm_s_rad" data="0.71"/>
    <numeric name="hydromj:elbow:rotor:inertia_kg_m2" data="2e-3"/>
    <numeric name="hydromj:elbow:rotor:damping_nm_s_rad" data="0"/>
    <numeric name="hydromj:elbow:rotor:shaft_stiffness_nm_rad" data="2.5e4"/>
    <numeric name="hydromj:elbow:rotor:shaft_damping_nm_s_rad" data="0.3"/>
    <numeric name="hydromj:wrist:rotor:inertia_kg_m2" data="3.2e-4"/>
    <numeric name="hydromj:wrist:rotor:damping_nm_s_rad" data="0"/>
    <numeric name="hydromj:wrist:rotor:shaft_stiffness_nm_rad" data="8.5e3"/>
    <numeric name="hydromj:wrist:rotor:shaft_damping_nm_s_rad" data="0.066"/>
  </custom>
</mujoco>
