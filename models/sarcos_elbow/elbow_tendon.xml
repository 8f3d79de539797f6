<!-- SARCOS slave-arm elbow: rotary vane actuator, flexible shaft, forearm link, with the
     vane rotor a MuJoCo body on its own hinge and the shaft a tendon. elbow.xml is the
     same elbow folded (the rotor and shaft in the actuator's block, 1 ms steps); this one
     is kept to compare against (README, "Performance").
     Every number is an estimate with its reasoning in README.md beside this file.
     Angles in radians; theta = 0 is the link hanging straight down; +theta raises it
     towards -x (rotation about +y). -->
<mujoco model="sarcos_elbow_tendon">
  <compiler angle="radian" autolimits="true"/>
  <!-- The hydraulic state is stiff: the actuator callback integrates it implicitly inside
       each step (MuJoCo's own act update stays a single explicit increment). The shaft
       mode (~3.5e3 rad/s) caps explicit stiffness below 5.7e-4 s; the discrete integrator
       treats the shaft's stiffness implicitly, so longer steps run stable. It is first
       order: 0.25 ms keeps the open-loop error against SciPy BDF at 5.9e-4 rad (0.5 ms:
       1.2e-3, past the 1e-3 rad bound; README, "Performance"). -->
  <option timestep="2.5e-4" integrator="discrete"/>

  <custom>
    <!-- The hydraulic parameter set of actuator "valve" (hydromj.params presets).
         Any field may be overridden with <numeric name="hydromj:valve:FIELD" data="..."/>. -->
    <text name="hydromj:valve" data="sarcos_elbow"/>
  </custom>

  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>

  <worldbody>
    <body name="housing">
      <geom class="visual" type="cylinder" size="0.06 0.03" euler="1.5707963 0 0" rgba="0.3 0.3 0.35 1"/>
    </body>
    <!-- Vane rotor and its half of the shaft: 2e-3 kg·m^2 about the axis (estimate).
         Seal drag 1 N·m·s/rad acts here (estimate). -->
    <body name="vane">
      <joint name="vane" type="hinge" axis="0 1 0" damping="1.0" range="-1.5 1.5"/>
      <inertial pos="0 0 0" mass="0.8" diaginertia="2e-3 2e-3 2e-3"/>
      <geom class="visual" type="box" size="0.004 0.025 0.05" pos="0 0 -0.05" rgba="0.8 0.6 0.2 1"/>
    </body>
    <!-- Forearm and wrist: 5 kg with its centre of mass 0.25 m from the axis (estimate):
         W = m g l_c = 12.26 N·m, J = 0.05 + 5 * 0.25^2 = 0.3625 kg·m^2 about the axis. -->
    <body name="link" pos="0 0.06 0">
      <!-- Coulomb friction 2 N·m of the vane seals and bearings (estimate). It sits on this
           joint, not on the light vane: MuJoCo's soft dry friction on a 2e-3 kg·m^2 joint
           behaves like a ~1.7 N·m·s/rad damper below ~1 rad/s and never holds 2 N·m at low
           speed; on the link it is saturated down to < 0.005 rad/s. The loop's tau_e leaves
           the friction rows out. -->
      <joint name="elbow" type="hinge" axis="0 1 0" frictionloss="2.0"/>
      <inertial pos="0 0 -0.25" mass="5" diaginertia="0.05 0.05 0.005"/>
      <geom class="visual" name="forearm" type="capsule" fromto="0 0 0 0 0 -0.47" size="0.025" rgba="0.7 0.7 0.75 1"/>
      <!-- The tip that touches environments: 0.5 m lever arm, frictionless contact. -->
      <geom name="tip" type="sphere" pos="0 0 -0.5" size="0.02" condim="1" rgba="0.9 0.2 0.2 1"/>
    </body>
  </worldbody>

  <tendon>
    <!-- Torsional shaft between vane and link: steel, 20 mm diameter, 50 mm long:
         G J_p / L = 80e9 * pi * 0.02^4 / 32 / 0.05 = 2.5e4 N·m/rad; 2 % structural damping. -->
    <fixed name="shaft" stiffness="2.5e4" damping="0.3" springlength="0">
      <joint joint="elbow" coef="1"/>
      <joint joint="vane" coef="-1"/>
    </fixed>
  </tendon>

  <actuator>
    <!-- Nine hydraulic states (hydromj.hydraulics.layout); control is valve current [A]. -->
    <general name="valve" joint="vane" dyntype="user" gaintype="user" biastype="user"
             actdim="9" ctrlrange="-1 1"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0"/>
  </keyframe>
</mujoco>
