<mujoco model="arm_free_space">
  <!-- The SARCOS-like arm in free space: each joint's vane follows its waypoints under a
       position servo, one 3000 psi supply for all three. -->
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
    <light name="hydromj_key" pos="-0.501664 -1.32955 2.12728" dir="0.79773 1.32955 -1.59546" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <camera name="scene" pos="-0.781235 -1.53855 1.03509" xyaxes="0.819152 -0.573576 0 0.148453 0.212012 0.965926" fovy="45"/>
    <geom name="floor" type="plane" size="2 2 0.1" material="hydromj_floor" contype="0"
          conaffinity="0"/>
  </worldbody>
  <custom>
    <text name="hydromj:description" data="the SARCOS-like arm in free space: three vanes on one supply"/>
    <!-- waypoints are angles along each vane's travel (0 at one stop, 1.2 at mid) [s, rad] -->
    <numeric name="hydromj:waypoints:shoulder" data="0 1.2 1 1.6 2 1.0"/>
    <numeric name="hydromj:waypoints:elbow" data="0 1.2 0.5 1.2 1.5 0.8 2.5 1.3"/>
    <numeric name="hydromj:waypoints:wrist" data="0 1.2 1 0.9 2 1.4"/>
  </custom>
</mujoco>
