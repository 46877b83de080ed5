<!-- K1 22 DOF model adapted from: https://github.com/BoosterRobotics/booster_assets/blob/main/robots/K1/K1_22dof.xml -->

<mujoco model="K1">
  <compiler angle="radian" meshdir="meshes/"/>

  <default>
    <!-- joint defaults -->
    <joint pos="0 0 0" limited="true"/>

    <!-- joint classes -->
    <default class="jXXS">
      <joint actuatorfrcrange="-6 6" armature="0.002"/>
    </default>
    <default class="jXS">
      <joint actuatorfrcrange="-14 14" armature="0.001"/>
    </default>
    <default class="jS">
      <joint actuatorfrcrange="-20 20" armature="0.0565"/>
    </default>
    <default class="jM">
      <joint actuatorfrcrange="-30 30" armature="0.0478125"/>
    </default>
    <default class="jL">
      <joint actuatorfrcrange="-35 35" armature="0.0339552"/>
    </default>
    <default class="jXL">
      <joint actuatorfrcrange="-40 40" armature="0.095625"/>
    </default>

    <!-- geometry classes -->
    <default class="visual">
      <geom type="mesh" contype="0" conaffinity="0" group="2" density="0"/>
    </default>
    <default class="collision">
      <geom group="3" material="transparent" priority="1" solimp="0.90 0.95 0.001" solref="0.001 1"/>
    </default>
  </default>

  <asset>
    <material name="gray" rgba="0.4 0.4 0.4 1"/>
    <material name="team" rgba="0.4 0.4 0.4 1"/>
    <material name="transparent" rgba="0.75294 0.75294 0.75294 1"/>

    <mesh name="Trunk" file="Trunk.STL"/>
    <mesh name="K1logo" file="K1logo.STL"/>
    <mesh name="Head_1" file="Head_1.STL"/>
    <mesh name="Head_2" file="Head_2_ZED.STL"/>
    <mesh name="Left_Arm_1" file="Left_Arm_1.STL"/>
    <mesh name="Left_Arm_2" file="Left_Arm_2.STL"/>
    <mesh name="Left_Arm_3" file="Left_Arm_3.STL"/>
    <mesh name="Left_Arm_4" file="Left_Arm_4.STL"/>
    <mesh name="Right_Arm_1" file="Left_Arm_1.STL" scale="1 -1 1"/>
    <mesh name="Right_Arm_2" file="Left_Arm_2.STL" scale="1 -1 1"/>
    <mesh name="Right_Arm_3" file="Left_Arm_3.STL" scale="1 -1 1"/>
    <mesh name="Right_Arm_4" file="Left_Arm_4.STL" scale="1 -1 1"/>
    <mesh name="Left_Hip_Pitch" file="Left_Hip_Pitch.STL"/>
    <mesh name="Left_Hip_Roll" file="Hip_Roll.STL"/>
    <mesh name="Left_Hip_Yaw" file="Left_Hip_Yaw.STL"/>
    <mesh name="Left_Shank" file="Left_Shank.STL"/>
    <mesh name="Left_Ankle_Cross" file="Ankle_Cross.STL"/>
    <mesh name="Left_Foot" file="Left_Foot.STL"/>
    <mesh name="Right_Hip_Pitch" file="Left_Hip_Pitch.STL" scale="1 -1 1"/>
    <mesh name="Right_Hip_Roll" file="Hip_Roll.STL"/>
    <mesh name="Right_Hip_Yaw" file="Left_Hip_Yaw.STL" scale="1 -1 1"/>
    <mesh name="Right_Shank" file="Left_Shank.STL" scale="1 -1 1"/>
    <mesh name="Right_Ankle_Cross" file="Ankle_Cross.STL"/>
    <mesh name="Right_Foot" file="Left_Foot.STL" scale="1 -1 1"/>
  </asset>

  <worldbody>
    <body name="torso" pos="0 0 1.0">
      <site name='torso' pos='0.0 0.0 0.0' />
      <!-- <site name="torso-vismarker" pos="0 0 0"/> -->
      <site name="jersey" pos="-0.065 0 0.1" size="0.005 0.05 0.07" type="box" group="3"/>
      <site name="jersey-front" pos="0.071 0 0.08" quat="0 0.99985 0 -0.01745" size="0.005 0.05 0.07" type="box" group="3"/>
      <inertial pos="-0.0043392 -0.00065534 0.065686" quat="0.999896 -0.00411546 0.0137413 -0.00168959" mass="6.5" diaginertia="0.0962166 0.0895166 0.0201248"/>
      <freejoint name="root"/>
      <geom class="visual" material="team" mesh="Trunk"/>
      <!-- <geom class="collision" type="mesh" mesh="Trunk"/> -->
      <geom class="collision" size="0.06 0.08 0.1" pos="0 0 0.1" type="box" rgba="0.75294 0.75294 0.75294 0.0"/>
      <geom class="collision" size="0.05 0.05" pos="0 0 -0.06" quat="0.707105 0.707108 0 0" type="cylinder"/>
      <geom class="visual" rgba="0.7922 0.8196 0.9333 1" mesh="K1logo"/>

      <!-- head -->
      <body name="Head_1" pos="0.0056 0 0.2149">
        <inertial pos="-0.00069503 -0.00038527 0.031688" quat="0.993827 -0.00957801 0.00894723 -0.110168" mass="0.3" diaginertia="0.000429546 0.000420659 0.000125795"/>
        <joint class="jXXS" name="AAHead_yaw" axis="0 0 1" range="-1 1"/>
        <geom class="visual" material="gray" mesh="Head_1"/>
        <geom class="collision" type="mesh" mesh="Head_1"/>

        <body name="Head_2" pos="0 0 0.033">
          <site name="head-vismarker" pos="0 0 0.08"/>
          <site name="camera" pos="0.06 0 0.08"/>
          <site name="say_a-speaker" pos="0 0 0.05"/>
          <site name="hear_a-micro" pos="0 0 0.09"/>
          <inertial pos="0.011042 -0.00092871 0.080698" quat="0.996402 -0.00118413 -0.0779414 -0.0332651" mass="0.7" diaginertia="0.00603249 0.00577511 0.0017024"/>
          <joint class="jXXS" name="Head_pitch" axis="0 1 0" range="-0.349 0.855"/>
          <geom class="visual" material="gray" mesh="Head_2"/>
          <geom class="collision" type="mesh" mesh="Head_2"/>
        </body>
      </body>

      <!-- left arm -->
      <body name="Left_Arm_1" pos="0 0.077 0.1845">
        <inertial pos="-0.002701 0.062383 -0.011965" quat="0.578658 0.689818 -0.347436 0.261905" mass="0.5" diaginertia="0.00223871 0.00217107 0.000254225"/>
        <joint class="jXS" name="ALeft_Shoulder_Pitch" axis="0 1 0" range="-3.316 1.22"/>
        <geom class="visual" material="gray" mesh="Left_Arm_1"/>

        <body name="Left_Arm_2" pos="0.0025 0.068 -0.0135">
          <inertial pos="0.01729 0.018221 -4.329e-05" quat="0.413453 0.573635 -0.413453 0.573635" mass="0.09" diaginertia="0.000113 9.5e-05 6.5e-05"/>
          <joint class="jXS" name="Left_Shoulder_Roll" axis="1 0 0" range="-1.74 1.57"/>
          <geom class="visual" material="gray" mesh="Left_Arm_2"/>
          <geom class="collision" size="0.035 0.034" pos="-0.007 0 0" quat="0.707105 0 0.707108 0" type="cylinder"/>

          <body name="Left_Arm_3" pos="0 0.044428 0">
            <inertial pos="-0.0003979 0.072617 -0.00066218" quat="0.679502 0.689551 0.177403 -0.176989" mass="0.8" diaginertia="0.00606947 0.00606767 0.000385851"/>
            <joint class="jXS" name="Left_Elbow_Pitch" axis="0 1 0" range="-2.27 2.27"/>
            <geom class="visual" material="gray" mesh="Left_Arm_3"/>
            <geom class="collision" type="mesh" mesh="Left_Arm_3"/>

            <body name="left_hand_link" pos="0 0.1215 0">
              <inertial pos="-0.0015751 0.084637 0.0087033" quat="0.712106 0.700961 0.0264125 -0.0293496" mass="0.19" diaginertia="0.00205619 0.00202933 8.1482e-05"/>
              <joint class="jXS" name="Left_Elbow_Yaw" axis="0 0 1" range="-2.44 0"/>
              <geom class="visual" material="gray" mesh="Left_Arm_4"/>
              <geom class="collision" type="mesh" mesh="Left_Arm_4"/>
            </body>
          </body>
        </body>
      </body>

      <!-- right arm -->
      <body name="Right_Arm_1" pos="0 -0.077 0.1845">
        <inertial pos="-0.0026302 -0.06251 -0.01199" quat="0.689302 0.577958 -0.263425 0.348475" mass="0.5" diaginertia="0.00224439 0.00217742 0.000255199"/>
        <joint class="jXS" name="ARight_Shoulder_Pitch" axis="0 1 0" range="-3.316 1.22"/>
        <geom class="visual" material="gray" mesh="Right_Arm_1"/>

        <body name="Right_Arm_2" pos="0.0025 -0.068 -0.0135">
          <inertial pos="0.017229 -0.018428 4.3784e-05" quat="0.573635 0.413453 -0.573635 0.413453" mass="0.09" diaginertia="0.000113 9.5e-05 6.5e-05"/>
          <joint class="jXS" name="Right_Shoulder_Roll" axis="1 0 0" range="-1.57 1.74"/>
          <geom class="visual" material="gray" mesh="Right_Arm_2"/>
          <geom class="collision" size="0.035 0.034" pos="-0.007 0 0" quat="0.707105 0 0.707108 0" type="cylinder"/>

          <body name="Right_Arm_3" pos="0 -0.044428 0">
            <inertial pos="-0.00039919 -0.072601 -0.00065629" quat="0.689551 0.679502 0.176989 -0.177403" mass="0.8" diaginertia="0.00607047 0.00606867 0.000386851"/>
            <joint class="jXS" name="Right_Elbow_Pitch" axis="0 1 0" range="-2.27 2.27"/>
            <geom class="visual" material="gray" mesh="Right_Arm_3"/>
            <geom class="collision" type="mesh" mesh="Right_Arm_3"/>

            <body name="right_hand_link" pos="0 -0.1215 0">
              <inertial pos="-0.0015177 -0.084536 0.0086733" quat="0.700925 0.712091 0.0296562 -0.0274245" mass="0.19" diaginertia="0.00205618 0.00203032 8.14943e-05"/>
              <joint class="jXS" name="Right_Elbow_Yaw" axis="0 0 1" range="0 2.44"/>
              <geom class="visual" material="gray" mesh="Right_Arm_4"/>
              <geom class="collision" type="mesh" mesh="Right_Arm_4"/>
            </body>
          </body>
        </body>
      </body>

      <!-- left leg -->
      <body name="Left_Hip_Pitch" pos="0 0.096 -0.077">
        <inertial pos="-0.010093 -0.0019934 -0.024713" quat="0.704206 -0.178798 -0.198986 0.65767" mass="0.69" diaginertia="0.000987585 0.000880963 0.000503452"/>
        <joint class="jM" name="Left_Hip_Pitch" axis="0 1 0" range="-3 2.21"/>
        <geom class="visual" material="gray" mesh="Left_Hip_Pitch"/>

        <body name="Left_Hip_Roll" pos="0 0 -0.026">
          <inertial pos="0.023585 4.9e-05 -0.024996" quat="0.677218 0.203412 0.203412 0.677218" mass="0.13" diaginertia="0.000262 0.000222694 0.000118306"/>
          <joint class="jL" name="Left_Hip_Roll" axis="1 0 0" range="-0.4 1.57"/>
          <geom class="visual" material="gray" mesh="Left_Hip_Roll"/>
          <geom class="collision" size="0.036 0.047" quat="0.707105 0 0.707108 0" type="cylinder"/>

          <body name="Left_Hip_Yaw" pos="0.012 0 -0.0485">
            <inertial pos="-0.0084744 -0.0040494 -0.087906" quat="0.857995 -0.00590801 -0.0582713 0.510308" mass="1.65" diaginertia="0.0162716 0.0158564 0.00134895"/>
            <joint class="jS" name="Left_Hip_Yaw" axis="0 0 1" range="-1 1" armature="0.0282528"/>
            <geom class="visual" material="gray" mesh="Left_Hip_Yaw"/>
            <geom class="collision" size="0.04 0.033" pos="0 0 -0.03" type="cylinder"/>

            <body name="Left_Shank" pos="-0.014 0 -0.117">
              <inertial pos="-0.00081083 0.0031459 -0.10922" quat="0.940563 -0.00388906 -0.00385774 0.339574" mass="1.5" diaginertia="0.0237114 0.0236423 0.00123731"/>
              <joint class="jXL" name="Left_Knee_Pitch" axis="0 1 0" range="0 2.23"/>
              <geom class="visual" material="gray" mesh="Left_Shank"/>
              <geom class="collision" size="0.045 0.035" quat="0.707105 0.707108 0 0" type="cylinder"/>
              <geom class="collision" size="0.03 0.03 0.05" pos="0 0 -0.13" type="box"/>

              <body name="Left_Ankle_Cross" pos="0.00019706 0.0002 -0.24519">
                <inertial pos="0 0 0" quat="0.5 0.5 0.5 0.5" mass="0.039" diaginertia="4e-06 4e-06 2e-06"/>
                <joint class="jS" name="Left_Ankle_Pitch" axis="0 1 0" range="-0.87 0.345"/>
                <geom class="visual" material="gray" mesh="Left_Ankle_Cross"/>

                <body name="left_foot_link">
                  <site name="lfoot-vismarker" pos="0 0 0"/>
                  <inertial pos="0.011662 0.000244 -0.014364" quat="-0.00144487 0.663983 -0.00148176 0.747745" mass="0.494" diaginertia="0.0012267 0.00117 0.000247305"/>
                  <joint class="jS" name="Left_Ankle_Roll" axis="1 0 0" range="-0.345 0.345"/>
                  <geom class="visual" material="gray" mesh="Left_Foot"/>
                  <!-- <geom class="collision" type="mesh" mesh="Left_Foot" friction="0.1 0.005 0.0001"/> -->
                  <geom class="collision" type="box" pos="0.026 0 -0.02" size="0.09 0.035 0.018" rgba="0.75294 0.75294 0.75294 0.0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right leg -->
      <body name="Right_Hip_Pitch" pos="0 -0.096 -0.077">
        <inertial pos="-0.010065 0.0020086 -0.024739" quat="0.656712 -0.199052 -0.176963 0.705544" mass="0.69" diaginertia="0.000988671 0.000880749 0.00050458"/>
        <joint class="jM" name="Right_Hip_Pitch" axis="0 1 0" range="-3 2.21"/>
        <geom class="visual" material="gray" mesh="Right_Hip_Pitch"/>

        <body name="Right_Hip_Roll" pos="0 0 -0.026">
          <inertial pos="0.023585 4.9e-05 -0.024996" quat="0.677218 0.203412 0.203412 0.677218" mass="0.13" diaginertia="0.000262 0.000222694 0.000118306"/>
          <joint class="jL" name="Right_Hip_Roll" axis="1 0 0" range="-1.57 0.4"/>
          <geom class="visual" material="gray" mesh="Right_Hip_Roll"/>
          <geom class="collision" size="0.036 0.047" quat="0.707105 0 0.707108 0" type="cylinder"/>

          <body name="Right_Hip_Yaw" pos="0.012 0 -0.0485">
            <inertial pos="-0.008475 0.0040392 -0.087906" quat="0.510308 -0.0582713 -0.00590801 0.857995" mass="1.65" diaginertia="0.0162716 0.0158564 0.00134895"/>
            <joint class="jS" name="Right_Hip_Yaw" axis="0 0 1" range="-1 1" armature="0.0282528"/>
            <geom class="visual" material="gray" mesh="Right_Hip_Yaw"/>
            <geom class="collision" size="0.04 0.033" pos="0 0 -0.03" type="cylinder"/>

            <body name="Right_Shank" pos="-0.014 0 -0.117">
              <inertial pos="-0.000805 -0.003146 -0.109215" quat="0.940537 0.00388176 -0.00383651 -0.339646" mass="1.5" diaginertia="0.0237114 0.0236423 0.00123733"/>
              <joint class="jXL" name="Right_Knee_Pitch" axis="0 1 0" range="0 2.23"/>
              <geom class="visual" material="gray" mesh="Right_Shank"/>
              <geom class="collision" size="0.045 0.035" quat="0.707105 0.707108 0 0" type="cylinder"/>
              <geom class="collision" size="0.03 0.03 0.05" pos="0 0 -0.13" type="box"/>

              <body name="Right_Ankle_Cross" pos="0.00019706 -0.0002 -0.24519">
                <inertial pos="0 0 0" quat="0.5 0.5 0.5 0.5" mass="0.039" diaginertia="4e-06 4e-06 2e-06"/>
                <joint class="jS" name="Right_Ankle_Pitch" axis="0 1 0" range="-0.87 0.345"/>
                <geom class="visual" material="gray" mesh="Right_Ankle_Cross"/>

                <body name="right_foot_link">
                  <site name="rfoot-vismarker" pos="0 0 0"/>
                  <inertial pos="0.011662 -0.000244 -0.014364" quat="0.00144487 0.663983 0.00148176 0.747745" mass="0.494" diaginertia="0.0012267 0.00117 0.000247305"/>
                  <joint class="jS" name="Right_Ankle_Roll" axis="1 0 0" range="-0.345 0.345"/>
                  <geom class="visual" material="gray" mesh="Right_Foot"/>
                  <!-- <geom class="collision" type="mesh" mesh="Right_Foot" friction="0.1 0.005 0.0001"/> -->
                  <geom class="collision" type="box" pos="0.026 0 -0.02" size="0.09 0.035 0.018" rgba="0.75294 0.75294 0.75294 0.0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="he1_tau" joint="AAHead_yaw"/>
    <position name="he1_pos" joint="AAHead_yaw"/>
    <velocity name="he1_vel" joint="AAHead_yaw"/>

    <motor name="he2_tau" joint="Head_pitch"/>
    <position name="he2_pos" joint="Head_pitch"/>
    <velocity name="he2_vel" joint="Head_pitch"/>

    <motor name="lae1_tau" joint="ALeft_Shoulder_Pitch"/>
    <position name="lae1_pos" joint="ALeft_Shoulder_Pitch"/>
    <velocity name="lae1_vel" joint="ALeft_Shoulder_Pitch"/>

    <motor name="lae2_tau" joint="Left_Shoulder_Roll"/>
    <position name="lae2_pos" joint="Left_Shoulder_Roll"/>
    <velocity name="lae2_vel" joint="Left_Shoulder_Roll"/>

    <motor name="lae3_tau" joint="Left_Elbow_Pitch"/>
    <position name="lae3_pos" joint="Left_Elbow_Pitch"/>
    <velocity name="lae3_vel" joint="Left_Elbow_Pitch"/>

    <motor name="lae4_tau" joint="Left_Elbow_Yaw"/>
    <position name="lae4_pos" joint="Left_Elbow_Yaw"/>
    <velocity name="lae4_vel" joint="Left_Elbow_Yaw"/>

    <motor name="rae1_tau" joint="ARight_Shoulder_Pitch"/>
    <position name="rae1_pos" joint="ARight_Shoulder_Pitch"/>
    <velocity name="rae1_vel" joint="ARight_Shoulder_Pitch"/>

    <motor name="rae2_tau" joint="Right_Shoulder_Roll"/>
    <position name="rae2_pos" joint="Right_Shoulder_Roll"/>
    <velocity name="rae2_vel" joint="Right_Shoulder_Roll"/>

    <motor name="rae3_tau" joint="Right_Elbow_Pitch"/>
    <position name="rae3_pos" joint="Right_Elbow_Pitch"/>
    <velocity name="rae3_vel" joint="Right_Elbow_Pitch"/>

    <motor name="rae4_tau" joint="Right_Elbow_Yaw"/>
    <position name="rae4_pos" joint="Right_Elbow_Yaw"/>
    <velocity name="rae4_vel" joint="Right_Elbow_Yaw"/>

    <motor name="lle1_tau" joint="Left_Hip_Pitch"/>
    <position name="lle1_pos" joint="Left_Hip_Pitch"/>
    <velocity name="lle1_vel" joint="Left_Hip_Pitch"/>

    <motor name="lle2_tau" joint="Left_Hip_Roll"/>
    <position name="lle2_pos" joint="Left_Hip_Roll"/>
    <velocity name="lle2_vel" joint="Left_Hip_Roll"/>

    <motor name="lle3_tau" joint="Left_Hip_Yaw"/>
    <position name="lle3_pos" joint="Left_Hip_Yaw"/>
    <velocity name="lle3_vel" joint="Left_Hip_Yaw"/>

    <motor name="lle4_tau" joint="Left_Knee_Pitch"/>
    <position name="lle4_pos" joint="Left_Knee_Pitch"/>
    <velocity name="lle4_vel" joint="Left_Knee_Pitch"/>

    <motor name="lle5_tau" joint="Left_Ankle_Pitch"/>
    <position name="lle5_pos" joint="Left_Ankle_Pitch"/>
    <velocity name="lle5_vel" joint="Left_Ankle_Pitch"/>

    <motor name="lle6_tau" joint="Left_Ankle_Roll"/>
    <position name="lle6_pos" joint="Left_Ankle_Roll"/>
    <velocity name="lle6_vel" joint="Left_Ankle_Roll"/>

    <motor name="rle1_tau" joint="Right_Hip_Pitch"/>
    <position name="rle1_pos" joint="Right_Hip_Pitch"/>
    <velocity name="rle1_vel" joint="Right_Hip_Pitch"/>

    <motor name="rle2_tau" joint="Right_Hip_Roll"/>
    <position name="rle2_pos" joint="Right_Hip_Roll"/>
    <velocity name="rle2_vel" joint="Right_Hip_Roll"/>

    <motor name="rle3_tau" joint="Right_Hip_Yaw"/>
    <position name="rle3_pos" joint="Right_Hip_Yaw"/>
    <velocity name="rle3_vel" joint="Right_Hip_Yaw"/>

    <motor name="rle4_tau" joint="Right_Knee_Pitch"/>
    <position name="rle4_pos" joint="Right_Knee_Pitch"/>
    <velocity name="rle4_vel" joint="Right_Knee_Pitch"/>

    <motor name="rle5_tau" joint="Right_Ankle_Pitch"/>
    <position name="rle5_pos" joint="Right_Ankle_Pitch"/>
    <velocity name="rle5_vel" joint="Right_Ankle_Pitch"/>

    <motor name="rle6_tau" joint="Right_Ankle_Roll"/>
    <position name="rle6_pos" joint="Right_Ankle_Roll"/>
    <velocity name="rle6_vel" joint="Right_Ankle_Roll"/>
  </actuator>

  <sensor>
    <framequat name="torso_quat" objtype="site" objname="torso" /><!-- Used for ground-truth perception of robot orientation.-->
    <framepos name="torso_pos" objtype="site" objname="torso"/><!-- Used for ground-truth perception of robot position.-->

    <gyro name="torso_gyro" site="torso" />
    <accelerometer name="torso_acc" site="torso"/>

    <jointpos name="q_hj1" joint="AAHead_yaw"/>
    <jointpos name="q_hj2" joint="Head_pitch"/>
    <jointpos name="q_laj1" joint="ALeft_Shoulder_Pitch"/>
    <jointpos name="q_laj2" joint="Left_Shoulder_Roll"/>
    <jointpos name="q_laj3" joint="Left_Elbow_Pitch"/>
    <jointpos name="q_laj4" joint="Left_Elbow_Yaw"/>
    <jointpos name="q_raj1" joint="ARight_Shoulder_Pitch"/>
    <jointpos name="q_raj2" joint="Right_Shoulder_Roll"/>
    <jointpos name="q_raj3" joint="Right_Elbow_Pitch"/>
    <jointpos name="q_raj4" joint="Right_Elbow_Yaw"/>
    <jointpos name="q_llj1" joint="Left_Hip_Pitch"/>
    <jointpos name="q_llj2" joint="Left_Hip_Roll"/>
    <jointpos name="q_llj3" joint="Left_Hip_Yaw"/>
    <jointpos name="q_llj4" joint="Left_Knee_Pitch"/>
    <jointpos name="q_llj5" joint="Left_Ankle_Pitch"/>
    <jointpos name="q_llj6" joint="Left_Ankle_Roll"/>
    <jointpos name="q_rlj1" joint="Right_Hip_Pitch"/>
    <jointpos name="q_rlj2" joint="Right_Hip_Roll"/>
    <jointpos name="q_rlj3" joint="Right_Hip_Yaw"/>
    <jointpos name="q_rlj4" joint="Right_Knee_Pitch"/>
    <jointpos name="q_rlj5" joint="Right_Ankle_Pitch"/>
    <jointpos name="q_rlj6" joint="Right_Ankle_Roll"/>

    <jointvel name="dq_hj1" joint="AAHead_yaw"/>
    <jointvel name="dq_hj2" joint="Head_pitch"/>
    <jointvel name="dq_laj1" joint="ALeft_Shoulder_Pitch"/>
    <jointvel name="dq_laj2" joint="Left_Shoulder_Roll"/>
    <jointvel name="dq_laj3" joint="Left_Elbow_Pitch"/>
    <jointvel name="dq_laj4" joint="Left_Elbow_Yaw"/>
    <jointvel name="dq_raj1" joint="ARight_Shoulder_Pitch"/>
    <jointvel name="dq_raj2" joint="Right_Shoulder_Roll"/>
    <jointvel name="dq_raj3" joint="Right_Elbow_Pitch"/>
    <jointvel name="dq_raj4" joint="Right_Elbow_Yaw"/>
    <jointvel name="dq_llj1" joint="Left_Hip_Pitch"/>
    <jointvel name="dq_llj2" joint="Left_Hip_Roll"/>
    <jointvel name="dq_llj3" joint="Left_Hip_Yaw"/>
    <jointvel name="dq_llj4" joint="Left_Knee_Pitch"/>
    <jointvel name="dq_llj5" joint="Left_Ankle_Pitch"/>
    <jointvel name="dq_llj6" joint="Left_Ankle_Roll"/>
    <jointvel name="dq_rlj1" joint="Right_Hip_Pitch"/>
    <jointvel name="dq_rlj2" joint="Right_Hip_Roll"/>
    <jointvel name="dq_rlj3" joint="Right_Hip_Yaw"/>
    <jointvel name="dq_rlj4" joint="Right_Knee_Pitch"/>
    <jointvel name="dq_rlj5" joint="Right_Ankle_Pitch"/>
    <jointvel name="dq_rlj6" joint="Right_Ankle_Roll"/>
  </sensor>
</mujoco>
