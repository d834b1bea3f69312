<!-- Block sorting (paper Table 1): a tray, three 40 mm blocks (one target, two distractors) and
     two open boxes, 200 (length) x 125 (width) x 50 (height) mm. Colours and poses are set by the
     env at reset (lerobot_ghcbc.envs.tasks.sort). -->
<mujoco model="sawyer sort">
  <include file="scene.xml"/>
  <default>
    <default class="block">
      <!-- 40 mm wooden cube, 50 g; high friction and soft-but-stiff contacts for a robust pinch grasp. -->
      <geom type="box" size="0.02 0.02 0.02" mass="0.05" condim="4" friction="1.5 0.02 0.001"
            solref="0.004 1" solimp="0.95 0.99 0.001"/>
    </default>
    <default class="box_wall">
      <geom type="box" condim="3" friction="1 0.02 0.001"/>
    </default>
  </default>
  <worldbody>
    <body name="tray" mocap="true" pos="0.55 -0.1 0">
      <geom name="tray" type="box" size="0.145 0.145 0.002" pos="0 0 0.002" rgba="0.75 0.75 0.72 1" condim="3"/>
    </body>
    <body name="block_0" pos="0.5 -0.1 0.02">
      <freejoint name="block_0"/>
      <geom name="block_0" class="block" rgba="0.8 0.1 0.1 1"/>
    </body>
    <body name="block_1" pos="0.5 -0.04 0.02">
      <freejoint name="block_1"/>
      <geom name="block_1" class="block" rgba="0.8 0.1 0.1 1"/>
    </body>
    <body name="block_2" pos="0.5 0.02 0.02">
      <freejoint name="block_2"/>
      <geom name="block_2" class="block" rgba="0.8 0.1 0.1 1"/>
    </body>
    <body name="box_0" mocap="true" pos="0.6 0.3 0">
      <geom name="box_0_floor" class="box_wall" size="0.1 0.0625 0.0025" pos="0 0 0.0025" rgba="0.2 0.6 0.2 1"/>
      <geom name="box_0_wall_px" class="box_wall" size="0.0025 0.0625 0.025" pos="0.0975 0 0.025" rgba="0.2 0.6 0.2 1"/>
      <geom name="box_0_wall_nx" class="box_wall" size="0.0025 0.0625 0.025" pos="-0.0975 0 0.025" rgba="0.2 0.6 0.2 1"/>
      <geom name="box_0_wall_py" class="box_wall" size="0.1 0.0025 0.025" pos="0 0.06 0.025" rgba="0.2 0.6 0.2 1"/>
      <geom name="box_0_wall_ny" class="box_wall" size="0.1 0.0025 0.025" pos="0 -0.06 0.025" rgba="0.2 0.6 0.2 1"/>
    </body>
    <body name="box_1" mocap="true" pos="0.6 0.3 0">
      <geom name="box_1_floor" class="box_wall" size="0.1 0.0625 0.0025" pos="0 0 0.0025" rgba="0.2 0.2 0.7 1"/>
      <geom name="box_1_wall_px" class="box_wall" size="0.0025 0.0625 0.025" pos="0.0975 0 0.025" rgba="0.2 0.2 0.7 1"/>
      <geom name="box_1_wall_nx" class="box_wall" size="0.0025 0.0625 0.025" pos="-0.0975 0 0.025" rgba="0.2 0.2 0.7 1"/>
      <geom name="box_1_wall_py" class="box_wall" size="0.1 0.0025 0.025" pos="0 0.06 0.025" rgba="0.2 0.2 0.7 1"/>
      <geom name="box_1_wall_ny" class="box_wall" size="0.1 0.0025 0.025" pos="0 -0.06 0.025" rgba="0.2 0.2 0.7 1"/>
    </body>
  </worldbody>
</mujoco>
