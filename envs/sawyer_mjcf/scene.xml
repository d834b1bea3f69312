<!-- The shared world: the Sawyer on a pedestal at the origin (robot base frame = world frame),
     a table whose top is the plane z = 0, and lights. Task scenes include this file. -->
<mujoco model="sawyer scene">
  <include file="sawyer.xml"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <visual>
    <!-- Small offscreen buffer: the external view for videos is 240 x 320. -->
    <global offwidth="320" offheight="240" azimuth="200" elevation="-30"/>
    <quality shadowsize="512" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
    <map znear="0.01"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.45 0.35" rgb2="0.5 0.4 0.3" width="64" height="64"/>
    <material name="table" texture="grid" texrepeat="8 8" reflectance="0"/>
  </asset>

  <worldbody>
    <!-- Lighting "default": one directional light, no shadows (cheap with software OpenGL).
         Lighting "shadows": the env switches on the three shadow-casting lights below (paper: three
         light sources with shadows). -->
    <light name="main" pos="0.6 0 1.5" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5" castshadow="false"/>
    <light name="shadow_0" pos="0.3 -0.8 1.6" dir="0.2 0.5 -1" diffuse="0.35 0.35 0.35" castshadow="true" active="false"/>
    <light name="shadow_1" pos="0.3 0.8 1.6" dir="0.2 -0.5 -1" diffuse="0.35 0.35 0.35" castshadow="true" active="false"/>
    <light name="shadow_2" pos="1.5 0 1.6" dir="-0.5 0 -1" diffuse="0.35 0.35 0.35" castshadow="true" active="false"/>

    <geom name="floor" type="plane" size="3 3 0.1" pos="0 0 -0.75" rgba="0.3 0.3 0.32 1" contype="0" conaffinity="0"/>
    <geom name="pedestal" type="cylinder" size="0.1 0.375" pos="0 0 -0.375" rgba="0.15 0.15 0.15 1" contype="0" conaffinity="0"/>
    <geom name="table" type="box" size="0.45 0.7 0.02" pos="0.7 0.1 -0.02" material="table" friction="1 0.02 0.001" condim="3"/>
    <camera name="external" pos="1.75 0.15 0.85" xyaxes="0 1 0 -0.45 0 0.9" fovy="55"/>
  </worldbody>
</mujoco>
