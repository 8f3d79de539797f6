<mujoco model="arm_reach">
  <!-- Free-space tracking of a Cartesian path: the SARCOS-like arm's tool tip goes round a
       10 cm square in its pitch plane, level, under the task-space impedance (as the paper's
       §5.1 tracks one joint's path); nothing to touch. -->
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
    <light name="hydromj_key" pos="-0.575238 -1.31707 2.10731" dir="0.79024 1.31707 -1.58048" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <camera name="scene" pos="-0.822847 -1.4822 1.01166" xyaxes="0.819152 -0.573576 0 0.148453 0.212012 0.965926" fovy="45"/>
    <geom name="floor" type="plane" size="2 2 0.1" material="hydromj_floor" contype="0"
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
