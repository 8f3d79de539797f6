<!-- SARCOS slave-arm elbow with a rigid shaft: the vane rotor fixed to the forearm, one hinge.
     The same estimates as elbow.xml (README.md beside this file) less the shaft's
     compliance: vane inertia and seal drag on the one joint, the vane's travel as its
     range. With the shaft's 3.5e3 rad/s mode gone, one 1 ms MuJoCo step per controller
     tick is stable and accurate (README, "Performance": the rigid shaft against the
     flexible one); the hydraulics are sub-stepped inside the step (run.max_substep_s). -->
<mujoco model="sarcos_elbow_rigid">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="1e-3" integrator="discrete"/>

  <custom>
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
    <!-- Forearm and wrist as in elbow.xml; the vane's seal drag (1 N·m·s/rad) and the
         seals' Coulomb friction (2 N·m) on the one joint, its range the vane's travel. -->
    <body name="link" pos="0 0.06 0">
      <joint name="elbow" type="hinge" axis="0 1 0" damping="1.0" frictionloss="2.0" range="-1.5 1.5"/>
      <inertial pos="0 0 -0.25" mass="5" diaginertia="0.05 0.05 0.005"/>
      <geom class="visual" name="forearm" type="capsule" fromto="0 0 0 0 0 -0.47" size="0.025" rgba="0.7 0.7 0.75 1"/>
      <geom name="tip" type="sphere" pos="0 0 -0.5" size="0.02" condim="1" rgba="0.9 0.2 0.2 1"/>
      <!-- The vane rotor, 2e-3 kg·m^2 about the axis, fixed to the link (no joint). -->
      <body name="vane" pos="0 -0.06 0">
        <inertial pos="0 0 0" mass="0.8" diaginertia="2e-3 2e-3 2e-3"/>
        <geom class="visual" type="box" size="0.004 0.025 0.05" pos="0 0 -0.05" rgba="0.8 0.6 0.2 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="valve" joint="elbow" dyntype="user" gaintype="user" biastype="user"
             actdim="9" ctrlrange="-1 1"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0"/>
  </keyframe>
</mujoco>
