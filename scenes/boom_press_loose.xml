<mujoco model="boom_press_loose">
  <!-- The paper's impedance controller on the boom's three cylinders, in task space: the
       bucket's edge (x, z, pitch in the boom's plane) comes down onto loose soil, asks
       3 kN into it, holds, and lifts off. The ground is a spring-damper under the edge from
       its physical parameters (2.5e5 N/m, 6.18e3 N·s/m), set when the run is built; the
       force the controller reacts to is the wrist sensor's at the bucket's pin. -->
  <compiler angle="radian"/>
  <include file="../models/boom/boom.xml"/>
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.4 0.4 0.4" specular="0.1 0.1 0.1"/>
    <rgba haze="0.15 0.2 0.25 1"/>
  </visual>
  <asset>
    <texture name="hydromj_sky" type="skybox" builtin="gradient" rgb1="0.42 0.55 0.68" rgb2="0.06 0.08 0.11" width="256" height="1536"/>
    <texture name="hydromj_floor" type="2d" builtin="checker" rgb1="0.27 0.29 0.31" rgb2="0.2 0.22 0.24" width="256" height="256" mark="edge" markrgb="0.34 0.36 0.38"/>
    <material name="hydromj_floor" texture="hydromj_floor" texrepeat="4 4" texuniform="true" reflectance="0.08"/>
  </asset>
  <worldbody>
    <light name="hydromj_key" pos="-1.7 -5 7.22268" dir="3 5 -6" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="hydromj_floor" type="plane" pos="1.3 0 -0.05" size="10 10 0.05" material="hydromj_floor" contype="0" conaffinity="0"/>
    <camera name="scene" pos="-2.78894 -5.83962 3.13285" xyaxes="0.819152 -0.573576 0 0.148453 0.212012 0.965926" fovy="45"/>
    <!-- the soil's surface at z = 0.58 m: the edge's sphere (r = 0.02 m) meets it with the
         task point at z = 0.60 m, 55 mm under the start; only the edge meets it -->
    <geom name="ground" type="box" pos="2.3 0 0.38" size="1.0 1.0 0.2" condim="1"
          contype="0" conaffinity="4" rgba="0.55 0.45 0.35 1"/>
  </worldbody>
  <custom>
    <text name="hydromj:description" data="the boom presses its bucket's edge into loose soil with 3 kN, in task space"/>
    <text name="hydromj:arm" data="tool_tip wrist_force wrist_torque bucket_acceleration bucket_angular_acceleration"/>
    <text name="hydromj:arm:space" data="task"/>
    <!-- the boom's own scale: a desired mass near the bucket edge's (about 300 kg), 18 rad/s
         and critical damping; the pressure feedback's loop gain for its cylinders'
         compliance at 1 kHz (the arm's 3.42e-7 would give the pressure loop a discrete gain
         above 1 on these chambers) -->
    <numeric name="hydromj:controller:task:mass_kg" data="300"/>
    <numeric name="hydromj:controller:task:damping_n_s_m" data="1.1e4"/>
    <numeric name="hydromj:controller:task:stiffness_n_m" data="1e5"/>
    <numeric name="hydromj:controller:task:force_gain" data="0.1"/>
    <numeric name="hydromj:controller:task:rotational_inertia_kg_m2" data="30"/>
    <numeric name="hydromj:controller:task:rotational_damping_nm_s_rad" data="1.1e3"/>
    <numeric name="hydromj:controller:task:rotational_stiffness_nm_rad" data="1e4"/>
    <numeric name="hydromj:controller:feedback:pressure_gain_rad_s_pa" data="2e-8"/>
    <text name="hydromj:surface" data="ground"/>
    <!-- the ground from its physical parameters (hydromj.environments.ground) -->
    <text name="hydromj:ground" data="loose_soil"/>
    <!-- the edge's path [s, m]: down to 5 mm above the soil, 5 mm into it, up at the end -->
    <numeric name="hydromj:task:z" data="0 0.655 0.2 0.655 0.8 0.605 1.0 0.595 2.6 0.595 3.0 0.64"/>
    <!-- the force the bucket asks of the soil [s, N]: pressing down, held 1.3 to 2.4 s -->
    <numeric name="hydromj:force:z" data="0 0 1.0 0 1.3 -3000 2.4 -3000 2.6 0"/>
  </custom>
</mujoco>
