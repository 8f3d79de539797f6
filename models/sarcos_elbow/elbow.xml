<!-- SARCOS slave-arm elbow: rotary vane actuator, flexible shaft, forearm link.
     Every number is an estimate with its reasoning in README.md beside this file.
     Angles in radians; theta = 0 is the link hanging straight down; +theta raises it
     towards -x (rotation about +y).

     The actuator is *folded*: the vane rotor and the shaft that joins it to the forearm
     ride inside the actuator's implicit block with the hydraulics (actdim 11: nine
     hydraulic states, the rotor's angle and speed; hydromj.hydraulics.rotor), so MuJoCo
     integrates the forearm alone, pulled by the shaft torque K_s (theta_v - theta) +
     c_s (omega_v - omega). The rotor's stiff modes (the shaft's ~3.5e3 rad/s) are then
     integrated implicitly with the pressures: any step is stable, and 1 ms steps (one a
     controller tick) follow a run's trajectory closely. The default stays 0.25 ms:
     MuJoCo's first-order step of the link damps the contact's fast modes at 1 ms, which
     would move the stability boundaries the studies find (README, "Performance").
     elbow_tendon.xml is the same elbow with the rotor as a MuJoCo body and the shaft as a
     tendon. -->
<mujoco model="sarcos_elbow">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="2.5e-4" integrator="discrete"/>

  <custom>
    <!-- The hydraulic parameter set of actuator "valve" (hydromj.params presets).
         Any field may be overridden with <numeric name="hydromj:valve:FIELD" data="..."/>. -->
    <text name="hydromj:valve" data="sarcos_elbow"/>
    <!-- The vane rotor and the shaft (hydromj.params.RotorParams; every field required).
         Rotor: 2e-3 kg·m^2 about the axis, seal drag 1 N·m·s/rad (estimates). Shaft: steel,
         20 mm diameter, 50 mm long: G J_p / L = 80e9 * pi * 0.02^4 / 32 / 0.05 = 2.5e4
         N·m/rad; 2 % structural damping. -->
    <numeric name="hydromj:valve:rotor:inertia_kg_m2" data="2e-3"/>
    <numeric name="hydromj:valve:rotor:damping_nm_s_rad" data="1.0"/>
    <numeric name="hydromj:valve:rotor:shaft_stiffness_nm_rad" data="2.5e4"/>
    <numeric name="hydromj:valve:rotor:shaft_damping_nm_s_rad" data="0.3"/>
  </custom>

  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>

  <worldbody>
    <!-- The joint's plane seen from the side (-y), for renders and videos. -->
    <camera name="side" pos="0 -1.9 -0.3" xyaxes="1 0 0 0 0 1" fovy="40"/>
    <body name="housing">
      <geom class="visual" type="cylinder" size="0.06 0.03" euler="1.5707963 0 0" rgba="0.3 0.3 0.35 1"/>
    </body>
    <!-- Forearm and wrist: 5 kg with its centre of mass 0.25 m from the axis (estimate):
         W = m g l_c = 12.26 N·m, J = 0.05 + 5 * 0.25^2 = 0.3625 kg·m^2 about the axis. -->
    <body name="link" pos="0 0.06 0">
      <!-- Coulomb friction 2 N·m of the vane seals and bearings (estimate), on the link as in
           elbow_tendon.xml; the loop's tau_e leaves the friction rows out. The range is the
           vane's travel (the shaft's twist is a few mrad). -->
      <joint name="elbow" type="hinge" axis="0 1 0" frictionloss="2.0" range="-1.5 1.5"/>
      <inertial pos="0 0 -0.25" mass="5" diaginertia="0.05 0.05 0.005"/>
      <geom class="visual" name="forearm" type="capsule" fromto="0 0 0 0 0 -0.47" size="0.025" rgba="0.7 0.7 0.75 1"/>
      <!-- The tip that touches environments: 0.5 m lever arm, frictionless contact. -->
      <geom name="tip" type="sphere" pos="0 0 -0.5" size="0.02" condim="1" rgba="0.9 0.2 0.2 1"/>
      <!-- The vane, drawn turning with the link (its twist is too small to see); its
           inertia is the rotor's, in the actuator. -->
      <geom class="visual" name="vane" type="box" size="0.004 0.025 0.05" pos="0 -0.06 -0.05" rgba="0.8 0.6 0.2 1"/>
    </body>
  </worldbody>

  <actuator>
    <!-- Eleven states (hydromj.hydraulics.layout): nine hydraulic, the rotor's two; control
         is valve current [A]; the force on the link is the shaft's torque. -->
    <general name="valve" joint="elbow" dyntype="user" gaintype="user" biastype="user"
             actdim="11" ctrlrange="-1 1"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0"/>
  </keyframe>
</mujoco>
