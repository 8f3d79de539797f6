<mujoco model="arm_wall_press">
  <!-- The SARCOS-like arm presses a wall: its tool's tip (x, z, pitch in the arm's plane)
       moves to a vertical wall under the task-space impedance, asks 20 N against it and lets
       go. The wall's contact is 1e4 N/m (a padded wall), set in physical units when the run
       is built; only the tool's tip meets it. -->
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
    <light name="hydromj_key" pos="-0.465 -1.375 2.2" dir="0.825 1.375 -1.65" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <camera name="scene" pos="-0.89278 -1.78916 1.13524" xyaxes="0.819152 -0.573576 0 0.148453 0.212012 0.965926" fovy="45"/>
    <geom name="floor" type="plane" size="2 2 0.1" material="hydromj_floor" contype="0"
          conaffinity="0"/>
    <!-- the wall's face at x = 0.60 m: the tip sphere (r = 0.01 m) meets it at 0.59 m -->
    <geom name="wall" type="box" pos="0.70 0 0.8" size="0.1 0.3 0.3" condim="1"
          contype="0" conaffinity="4" rgba="0.4 0.6 0.9 0.6"/>
  </worldbody>
  <keyframe>
    <!-- the start: the tip at x = 0.50 m, z = 0.80 m, level (the controller's nominal IK) -->
    <key name="home" qpos="-0.5678 0.8828 -0.3149"/>
  </keyframe>
  <custom>
    <text name="hydromj:description" data="the SARCOS-like arm presses a wall with 20 N, in task space"/>
    <text name="hydromj:arm" data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"/>
    <text name="hydromj:arm:space" data="task"/>
    <text name="hydromj:surface" data="wall"/>
    <numeric name="hydromj:surface:stiffness_n_m" data="1e4"/>
    <!-- the tip's path [s, m]: to 5 mm before the wall, 5 mm into it, back at the end -->
    <numeric name="hydromj:task:x" data="0 0.50 0.3 0.50 0.8 0.585 1.1 0.595 2.5 0.595 2.9 0.55"/>
    <!-- the force the tool asks against the wall [s, N] -->
    <numeric name="hydromj:force:x" data="0 0 1.1 0 1.5 20 2.3 20 2.5 0"/>
  </custom>
</mujoco>
