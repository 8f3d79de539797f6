<mujoco model="arm_reach">
  <!-- Free-space tracking of a Cartesian path: the SARCOS-like arm's tool tip goes round a
       10 cm square in its pitch plane, level, under the task-space impedance (as the paper's
       §5.1 tracks one joint's path); nothing to touch. -->
  <compiler angle="radian"/>
  <include file="../models/sarcos_arm/arm.xml"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.6 0.65 0.6 1" contype="0"
          conaffinity="0"/>
  </worldbody>
  <keyframe>
    <key name="home" qpos="-0.5678 0.8828 -0.3149"/>
  </keyframe>
  <custom>
    <text name="hydromj:description" data="the SARCOS-like arm's tool goes round a 10 cm square, in task space"/>
    <text name="hydromj:arm" data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"/>
    <text name="hydromj:arm:space" data="task"/>
    <!-- the square's corners [s, m], 0.5 s a side, each side a minimum-jerk segment -->
    <numeric name="hydromj:task:x" data="0 0.50 0.2 0.50 0.7 0.60 1.2 0.60 1.7 0.50 2.2 0.50"/>
    <numeric name="hydromj:task:z" data="0 0.80 0.7 0.80 1.2 0.70 1.7 0.70 2.2 0.80"/>
  </custom>
</mujoco>
