<!-- Rethink Sawyer, 7-DoF, with a parallel-jaw gripper and a wrist camera.
     Kinematics, joint ranges, masses and servo gains: MuJoCo Menagerie rethink_robotics_sawyer
     (Apache-2.0), re-typed from the published numbers; geometry is primitive (see README.md). -->
<mujoco model="sawyer">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="sawyer">
      <joint axis="0 0 1" armature="1" damping="0.1" frictionloss="0.3"/>
      <general gaintype="fixed" biastype="affine" gainprm="800" biasprm="0 -800 -80" forcerange="-80 80"/>
      <default class="link">
        <!-- Arm links are visual only: the tasks never touch the arm, and skipping link contacts
             keeps the primitive capsules from self-colliding at the joints. -->
        <geom type="capsule" contype="0" conaffinity="0" group="2" rgba="0.55 0.07 0.07 1"/>
      </default>
      <default class="wrist">
        <joint frictionloss="0.1"/>
        <general gainprm="500" biasprm="0 -500 -50" forcerange="-9 9"/>
      </default>
      <default class="hand">
        <geom type="box" rgba="0.15 0.15 0.15 1" group="2" contype="1" conaffinity="1" condim="4"
              friction="1.5 0.02 0.001" solref="0.004 1" solimp="0.95 0.99 0.001"/>
      </default>
      <default class="finger">
        <!-- Stroke 0..0.045 m per finger: opening 90 mm fully open, closed on a 40 mm cube at q = 0.025. -->
        <joint type="slide" axis="0 1 0" range="0 0.045" armature="0.01" damping="2" frictionloss="0"/>
        <general gainprm="1000" biasprm="0 -1000 -40" forcerange="-40 40" ctrlrange="0 0.045"/>
        <geom type="box" rgba="0.25 0.25 0.25 1" group="2" contype="1" conaffinity="1" condim="4"
              friction="2 0.02 0.001" solref="0.004 1" solimp="0.95 0.99 0.001" priority="1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" childclass="sawyer">
      <inertial pos="0 0 0" mass="2.0687" diaginertia="0.0074 0.0074 0.0074"/>
      <geom class="link" type="cylinder" size="0.09 0.04" pos="0 0 0.04" rgba="0.2 0.2 0.2 1"/>
      <body name="right_l0" pos="0 0 0.08" gravcomp="1">
        <inertial pos="0.024 0.011 0.094" mass="5.3213" diaginertia="0.053 0.047 0.037"/>
        <joint name="right_j0" range="-3.0503 3.0503"/>
        <geom class="link" size="0.07" fromto="0 0 0 0.081 0.05 0.237"/>
        <geom class="link" type="box" size="0.02 0.11 0.07" pos="0.03 0 0.2965" rgba="0.1 0.1 0.1 1"/>
        <body name="right_l1" pos="0.081 0.05 0.237" quat="1 -1 1 1" gravcomp="1">
          <inertial pos="-0.003 -0.032 0.119" mass="4.505" diaginertia="0.022 0.014 0.020"/>
          <joint name="right_j1" range="-3.8095 2.2736"/>
          <geom class="link" size="0.068" fromto="0 0 0 0 -0.14 0.1425"/>
          <body name="right_l2" pos="0 -0.14 0.1425" quat="1 1 0 0" gravcomp="1">
            <inertial pos="-0.0001 -0.023 -0.0687" mass="1.745" diaginertia="0.026 0.025 0.0027"/>
            <joint name="right_j2" range="-3.0426 3.0426"/>
            <geom class="link" size="0.055" fromto="0 0 0 0 -0.042 0.26"/>
            <body name="right_l3" pos="0 -0.042 0.26" quat="1 -1 0 0" gravcomp="1">
              <inertial pos="-0.0036 -0.0367 -0.0378" mass="2.5097" diaginertia="0.012 0.0087 0.0089"/>
              <joint name="right_j3" range="-3.0439 3.0439"/>
              <geom class="link" size="0.055" fromto="0 0 0 0 -0.125 -0.1265"/>
              <body name="right_l4" pos="0 -0.125 -0.1265" quat="1 1 0 0" gravcomp="1">
                <inertial pos="0.0001 0.0054 0.1156" mass="1.1136" diaginertia="0.014 0.014 0.0011"/>
                <joint name="right_j4" class="wrist" range="-2.9761 2.9761"/>
                <geom class="link" size="0.045" fromto="0 0 0 0 0.031 0.275"/>
                <body name="right_l5" pos="0 0.031 0.275" quat="1 -1 0 0" gravcomp="1">
                  <inertial pos="0.0061 0.0069 0.0251" mass="1.5625" diaginertia="0.0047 0.0039 0.0029"/>
                  <joint name="right_j5" class="wrist" range="-2.9761 2.9761"/>
                  <geom class="link" size="0.045" fromto="0 0 0 0 -0.11 0.1053"/>
                  <body name="right_l6" pos="0 -0.11 0.1053" quat="0.0616248 0.06163 -0.704416 0.704416" gravcomp="1">
                    <inertial pos="-0.0000081 -0.0000519 -0.0150" mass="0.3292" diaginertia="0.00031 0.00022 0.00036"/>
                    <joint name="right_j6" class="wrist" range="-4.7124 4.7124"/>
                    <geom class="link" type="cylinder" size="0.035 0.012" pos="0 0 0.012"/>
                    <site name="flange" pos="0 0 0.0245" quat="0 0 0 1" group="4"/>
                    <!-- The hand: palm, two fingers closing along the hand's y axis, wrist camera. -->
                    <body name="hand" pos="0 0 0.0245" quat="0 0 0 1" gravcomp="1">
                      <inertial pos="0 0 0.03" mass="0.6" diaginertia="0.001 0.001 0.001"/>
                      <geom class="hand" size="0.025 0.06 0.02" pos="0 0 0.02"/>
                      <!-- Approach axis = hand +z; the TCP sits between the finger pads. -->
                      <site name="pinch" pos="0 0 0.1" group="4" size="0.005"/>
                      <!-- MuJoCo cameras look along their -z: quat "0 1 0 0" flips it onto the hand's +z. -->
                      <camera name="wrist" pos="0.065 0 0.02" quat="0 1 0 0" fovy="75"/>
                      <geom class="hand" type="cylinder" size="0.015 0.01" pos="0.065 0 0.02" rgba="0.05 0.05 0.05 1"/>
                      <body name="left_finger" pos="0 0.045 0.04" gravcomp="1">
                        <inertial pos="0 0 0.035" mass="0.05" diaginertia="0.00002 0.00002 0.00002"/>
                        <joint name="left_finger" class="finger" axis="0 -1 0"/>
                        <geom class="finger" size="0.012 0.006 0.04" pos="0 0.006 0.04"/>
                      </body>
                      <body name="right_finger" pos="0 -0.045 0.04" gravcomp="1">
                        <inertial pos="0 0 0.035" mass="0.05" diaginertia="0.00002 0.00002 0.00002"/>
                        <joint name="right_finger" class="finger" axis="0 1 0"/>
                        <geom class="finger" size="0.012 0.006 0.04" pos="0 -0.006 0.04"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="hand" body2="left_finger"/>
    <exclude body1="hand" body2="right_finger"/>
    <exclude body1="left_finger" body2="right_finger"/>
  </contact>

  <actuator>
    <general class="sawyer" name="a_j0" joint="right_j0" ctrlrange="-3.0503 3.0503"/>
    <general class="sawyer" name="a_j1" joint="right_j1" ctrlrange="-3.8095 2.2736"/>
    <general class="sawyer" name="a_j2" joint="right_j2" ctrlrange="-3.0426 3.0426" forcerange="-40 40"/>
    <general class="sawyer" name="a_j3" joint="right_j3" ctrlrange="-3.0439 3.0439" forcerange="-40 40"/>
    <general class="wrist" name="a_j4" joint="right_j4" ctrlrange="-2.9761 2.9761"/>
    <general class="wrist" name="a_j5" joint="right_j5" ctrlrange="-2.9761 2.9761"/>
    <general class="wrist" name="a_j6" joint="right_j6" ctrlrange="-4.7124 4.7124"/>
    <general class="finger" name="a_left_finger" joint="left_finger"/>
    <general class="finger" name="a_right_finger" joint="right_finger"/>
  </actuator>

  <keyframe>
    <!-- The paper's initial posture (0, -60, 0, 60, 0, 90, 0) deg, gripper open. -->
    <key name="home" qpos="0 -1.0471976 0 1.0471976 0 1.5707963 0 0 0"
         ctrl="0 -1.0471976 0 1.0471976 0 1.5707963 0 0 0"/>
  </keyframe>
</mujoco>
