<!-- Basketball: a 45 mm ball and a hoop on a stand whose base rotates (+-45 deg at reset). The rim
     (radius 60 mm, 0.25 m above the table) carries a tapered net that catches the ball, so it stays in
     the success volume (the cylinder of the rim's radius reaching 100 mm below the rim). -->
<mujoco model="sawyer basketball">
  <include file="scene.xml"/>
  <default>
    <default class="rim">
      <geom type="capsule" size="0.005" rgba="0.9 0.35 0.05 1" condim="3"/>
    </default>
    <default class="net">
      <geom type="capsule" size="0.004" rgba="0.95 0.95 0.95 1" condim="3"/>
    </default>
  </default>
  <worldbody>
    <body name="ball" pos="0.5 0 0.0225">
      <freejoint name="ball"/>
      <!-- 45 mm foam ball, 30 g; rolling friction keeps it from rolling away on the table. -->
      <geom name="ball" type="sphere" size="0.0225" mass="0.03" rgba="0.95 0.45 0.1 1" condim="6"
            friction="1.5 0.02 0.002" solref="0.004 1" solimp="0.95 0.99 0.001"/>
    </body>
    <body name="hoop_base" mocap="true" pos="0.8 0.3 0">
      <geom name="hoop_foot" type="box" size="0.06 0.06 0.01" pos="0 0 0.01" rgba="0.2 0.2 0.2 1"/>
      <geom name="hoop_pole" type="cylinder" size="0.012 0.15" pos="0 0 0.16" rgba="0.2 0.2 0.2 1"/>
      <geom name="hoop_board" type="box" size="0.006 0.09 0.07" pos="-0.015 0 0.3" rgba="0.95 0.95 0.95 1"/>
      <geom name="hoop_arm" type="box" size="0.025 0.005 0.005" pos="-0.045 0 0.25" rgba="0.9 0.35 0.05 1"/>
      <body name="hoop_rim" pos="-0.13 0 0.25">
        <site name="hoop_rim" size="0.005" group="4"/>
        <geom class="rim" fromto="0.0600 0.0000 0 0.0520 0.0300 0"/>
        <geom class="rim" fromto="0.0520 0.0300 0 0.0300 0.0520 0"/>
        <geom class="rim" fromto="0.0300 0.0520 0 0.0000 0.0600 0"/>
        <geom class="rim" fromto="0.0000 0.0600 0 -0.0300 0.0520 0"/>
        <geom class="rim" fromto="-0.0300 0.0520 0 -0.0520 0.0300 0"/>
        <geom class="rim" fromto="-0.0520 0.0300 0 -0.0600 0.0000 0"/>
        <geom class="rim" fromto="-0.0600 0.0000 0 -0.0520 -0.0300 0"/>
        <geom class="rim" fromto="-0.0520 -0.0300 0 -0.0300 -0.0520 0"/>
        <geom class="rim" fromto="-0.0300 -0.0520 0 -0.0000 -0.0600 0"/>
        <geom class="rim" fromto="-0.0000 -0.0600 0 0.0300 -0.0520 0"/>
        <geom class="rim" fromto="0.0300 -0.0520 0 0.0520 -0.0300 0"/>
        <geom class="rim" fromto="0.0520 -0.0300 0 0.0600 -0.0000 0"/>
        <geom class="net" fromto="0.0600 0.0000 0 0.0180 0.0000 -0.09"/>
        <geom class="net" fromto="0.0520 0.0300 0 0.0156 0.0090 -0.09"/>
        <geom class="net" fromto="0.0300 0.0520 0 0.0090 0.0156 -0.09"/>
        <geom class="net" fromto="0.0000 0.0600 0 0.0000 0.0180 -0.09"/>
        <geom class="net" fromto="-0.0300 0.0520 0 -0.0090 0.0156 -0.09"/>
        <geom class="net" fromto="-0.0520 0.0300 0 -0.0156 0.0090 -0.09"/>
        <geom class="net" fromto="-0.0600 0.0000 0 -0.0180 0.0000 -0.09"/>
        <geom class="net" fromto="-0.0520 -0.0300 0 -0.0156 -0.0090 -0.09"/>
        <geom class="net" fromto="-0.0300 -0.0520 0 -0.0090 -0.0156 -0.09"/>
        <geom class="net" fromto="-0.0000 -0.0600 0 -0.0000 -0.0180 -0.09"/>
        <geom class="net" fromto="0.0300 -0.0520 0 0.0090 -0.0156 -0.09"/>
        <geom class="net" fromto="0.0520 -0.0300 0 0.0156 -0.0090 -0.09"/>
      </body>
    </body>
  </worldbody>
</mujoco>
