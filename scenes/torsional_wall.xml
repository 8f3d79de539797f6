<!-- The paper's environment (§5.2): a stiff torsional wall at theta_e = 0.1 rad with
     K_e = 1000 lb-in/rad = 112.985 N·m/rad, met by the link's tip sphere (lever r = 0.5 m). -->
<mujoco model="torsional_wall">
  <compiler angle="radian"/>
  <include file="../models/sarcos_elbow/elbow.xml"/>
  <custom>
    <text name="hydromj:description" data="the paper's torsional wall: K_e = 113 N·m/rad at theta_e = 0.1 rad"/>
    <!-- What the environment is meant to be, for analytic references and reports
         (hydromj.sim.scene.environment_numbers); the geometry below is what acts. -->
    <numeric name="hydromj:environment:angle_rad" data="0.1"/>
    <numeric name="hydromj:environment:stiffness_nm_rad" data="112.985"/>
  </custom>
  <worldbody>
    <light pos="0 -2 1" dir="0 1 -0.5"/>
    <!-- The wall frame is the link frame turned to theta_e, so the face below touches the
         tip sphere (radius 0.02 m at 0.5 m) exactly when theta = theta_e = 0.1 rad.
         Contact law: MuJoCo's direct solref "-k -b" with a pinned tiny impedance
         (solimp d = 1e-4, so the link's inertia is not inflated) gives a normal force
         f = (k pen + b pen_rate) / A0, where A0 = 0.057471 is the tip body's translational
         inverse weight that MuJoCo computes at qpos0 (body_invweight0 of "link").
         For a torsional stiffness K_e at lever r: k = K_e / r^2 * A0
         = 112.985 / 0.25 * 0.057471 = 25.974. The wall is undamped, as in the paper.
         The slab is 0.6 m deep, wide and tall: even a stiff position servo pushing the tip 0.5 rad into
         it stays nearer the front face than any other (else the contact normal turns). -->
    <body name="wall" pos="0 0.06 0" euler="0 0.1 0">
      <geom name="wall" type="box" priority="1" size="0.3 0.3 0.3" pos="-0.32 0 -0.5" condim="1"
            solref="-25.974 0" solimp="1e-4 1e-4 0.001 0.5 2" rgba="0.4 0.6 0.9 0.6"/>
    </body>
  </worldbody>
</mujoco>
