<mujoco model="boom_free_space">
  <!-- The excavator-like boom in free space: boom, stick and tool cylinders follow their
       waypoints (a lift, a reach and a curl), one pump and relief valve feeding all three. -->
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
    <light name="hydromj_key" pos="-1.50212 -4.01061 6.03542" dir="2.40637 4.01061 -4.81274" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <camera name="scene" pos="-2.11946 -4.3183 2.63522" xyaxes="0.819152 -0.573576 0 0.148453 0.212012 0.965926" fovy="45"/>
    <geom name="floor" type="plane" size="6 6 0.1" material="hydromj_floor" contype="0"
          conaffinity="0"/>
  </worldbody>
  <custom>
    <text name="hydromj:description" data="the boom in free space: lift, reach and curl on one pump"/>
    <!-- staggered, so that the 40 L/min pump keeps up: t0 x0 t1 x1 ... [s, m] -->
    <numeric name="hydromj:waypoints:boom" data="0 0.25 1.2 0.32"/>
    <numeric name="hydromj:waypoints:stick" data="0 0.225 0.8 0.225 2.0 0.16"/>
    <numeric name="hydromj:waypoints:tool" data="0 0.175 1.8 0.175 2.8 0.25"/>
  </custom>
</mujoco>
