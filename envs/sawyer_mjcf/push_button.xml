<!-- Button pushing: a housing with a spring-loaded cap on a slide joint; success when the cap
     travels more than 3 mm (RLBench's criterion). Pose and colour set at reset. -->
<mujoco model="sawyer push_button">
  <include file="scene.xml"/>
  <worldbody>
    <body name="button_base" mocap="true" pos="0.65 0.15 0">
      <geom name="button_housing" type="box" size="0.045 0.045 0.015" pos="0 0 0.015" rgba="0.3 0.3 0.3 1"/>
      <geom name="button_marker" type="box" size="0.03 0.004 0.0005" pos="0 -0.038 0.0305" rgba="1 1 1 1" contype="0" conaffinity="0"/>
      <body name="button_cap" pos="0 0 0.03">
        <!-- Spring 300 N/m: 3 mm needs ~1 N, so a gentle press triggers and the cap returns. -->
        <joint name="button" type="slide" axis="0 0 -1" range="0 0.012" stiffness="300" damping="3" springref="0"/>
        <geom name="button_cap" type="cylinder" size="0.025 0.01" pos="0 0 0.01" rgba="0.8 0.1 0.1 1" mass="0.02"/>
      </body>
    </body>
  </worldbody>
</mujoco>
