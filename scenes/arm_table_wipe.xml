<mujoco model="arm_table_wipe">
  <!-- The classic impedance demonstration: the SARCOS-like arm's tool comes down onto a
       table, asks 15 N down on it and wipes along it (out, back, home) while holding that
       normal force, then lifts off. The table's contact is 1e4 N/m (a rubber mat),
       frictionless (condim 1: the contact's stiffness is set exactly in physical units only
       without friction rows; with condim 3 the settled force came out 43 % over the
       static balance); only the tool's tip meets it. -->
  <compiler angle="radian"/>
  <include file="../models/sarcos_arm/arm.xml"/>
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
    <light name="hydromj_key" pos="-0.43024 -1.31707 2.10731" dir="0.79024 1.31707 -1.58048" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <camera name="scene" pos="-0.854036 -1.73382 1.09397" xyaxes="0.819152 -0.573576 0 0.148453 0.212012 0.965926" fovy="45"/>
    <geom name="floor" type="plane" size="2 2 0.1" material="hydromj_floor" contype="0"
          conaffinity="0"/>
    <!-- the table's top at z = 0.70 m: the tip sphere (r = 0.01 m) meets it at 0.71 m -->
    <geom name="table" type="box" pos="0.5 0 0.6" size="0.3 0.3 0.1" condim="1"
          contype="0" conaffinity="4" rgba="0.7 0.55 0.4 1"/>
  </worldbody>
  <keyframe>
    <!-- the start: the tip at x = 0.50 m, z = 0.80 m, level (the controller's nominal IK) -->
    <key name="home" qpos="-0.5678 0.8828 -0.3149"/>
  </keyframe>
  <custom>
    <text name="hydromj:description" data="the SARCOS-like arm wipes a table holding 15 N down, in task space"/>
    <text name="hydromj:arm" data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"/>
    <text name="hydromj:arm:space" data="task"/>
    <text name="hydromj:surface" data="table"/>
    <numeric name="hydromj:surface:stiffness_n_m" data="1e4"/>
    <!-- the tip's path [s, m]: down to 5 mm above the table, 5 mm into it; the wipe along
         x out to 0.60 m, back to 0.42 m, home; up at the end -->
    <numeric name="hydromj:task:z" data="0 0.80 0.5 0.715 0.7 0.705 2.6 0.705 2.95 0.78"/>
    <numeric name="hydromj:task:x" data="0 0.50 1.0 0.50 1.5 0.60 2.1 0.42 2.45 0.50"/>
    <!-- the force the tool asks down on the table [s, N] (negative z: down) -->
    <numeric name="hydromj:force:z" data="0 0 0.7 0 0.95 -15 2.45 -15 2.6 0"/>
  </custom>
</mujoco>
