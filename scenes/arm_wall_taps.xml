<mujoco model="arm_wall_taps">
  <!-- In-and-out taps: the SARCOS-like arm's tool taps a wall four times, its desired
       position stepping 8 mm into the wall and back out every 0.3 s under the task-space
       impedance: each tap an impact, a short press and a release. The wall's contact is
       1e4 N/m; only the tool's tip meets it. -->
  <compiler angle="radian"/>
  <include file="../models/sarcos_arm/arm.xml"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.6 0.65 0.6 1" contype="0"
          conaffinity="0"/>
    <!-- the wall's face at x = 0.60 m: the tip sphere (r = 0.01 m) meets it at 0.59 m -->
    <geom name="wall" type="box" pos="0.70 0 0.8" size="0.1 0.3 0.3" condim="1"
          contype="0" conaffinity="4" rgba="0.4 0.6 0.9 0.6"/>
  </worldbody>
  <keyframe>
    <key name="home" qpos="-0.5678 0.8828 -0.3149"/>
  </keyframe>
  <custom>
    <text name="hydromj:description" data="the SARCOS-like arm taps a wall four times, in task space"/>
    <text name="hydromj:arm" data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"/>
    <text name="hydromj:arm:space" data="task"/>
    <text name="hydromj:surface" data="wall"/>
    <numeric name="hydromj:surface:stiffness_n_m" data="1e4"/>
    <!-- the tip's path [s, m]: to 1 cm before the wall, then four taps 8 mm into it -->
    <numeric name="hydromj:task:x" data="0 0.50 0.6 0.58 0.8 0.598 1.0 0.58 1.2 0.598 1.4 0.58 1.6 0.598 1.8 0.58 2.0 0.598 2.2 0.58 2.6 0.50"/>
  </custom>
</mujoco>
