<!-- T1 serial model adapted from: https://github.com/BoosterRobotics/booster_gym/blob/main/resources/T1/T1_serial.xml -->

<mujoco model="T1">
  <compiler angle="radian" meshdir="meshes/"/>

  <default>
    <!-- general defaults -->
    <equality solref="0.001 2" />

    <!-- joint defaults -->
    <joint pos="0 0 0" limited="true" damping="0.01" armature="0.01" frictionloss="0.1" />

    <!-- joint classes -->
    <default class="jXXS">
      <joint actuatorfrcrange="-7 7"/>
    </default>
    <default class="jXS">
      <joint actuatorfrcrange="-15 15"/>
    </default>
    <default class="jS">
      <joint actuatorfrcrange="-18 18"/>
    </default>
    <default class="jM">
      <joint actuatorfrcrange="-20 20"/>
    </default>
    <default class="jL">
      <joint actuatorfrcrange="-30 30"/>
    </default>
    <default class="jXL">
      <joint actuatorfrcrange="-45 45"/>
    </default>
    <default class="jXXL">
      <joint actuatorfrcrange="-60 60"/>
    </default>

    <!-- geometry classes -->
    <default class="visual">
      <geom type="mesh" contype="0" conaffinity="0" group="2" density="0"/>
    </default>
    <default class="collision">
      <geom group="3" material="transparent" priority="1" friction="1. 0.01 0.005"/>
    </default>
  </default>

  <asset>
    <material name="metal" rgba=".9 .95 .95 1"/>
    <material name="black" rgba="0 0 0 1"/>
    <material name="white" rgba="1 1 1 1"/>
    <material name="gray" rgba="0.4 0.4 0.4 1"/>
    <material name="team" rgba="0.4 0.4 0.4 1"/>
    <material name="transparent" rgba="0.5 0.5 0.5 1"/>
    <mesh name="Trunk" file="Trunk.STL"/>
    <mesh name="H1" file="H1.STL"/>
    <mesh name="H2" file="H2.STL"/>
    <mesh name="AL1" file="AL1.STL"/>
    <mesh name="AL2" file="AL2.STL"/>
    <mesh name="AL3" file="AL3.STL"/>
    <mesh name="left_hand_link" file="left_hand_link.STL"/>
    <mesh name="AR1" file="AL1.STL" scale="1 -1 1"/>
    <mesh name="AR2" file="AL2.STL" scale="1 -1 1"/>
    <mesh name="AR3" file="AL3.STL" scale="1 -1 1"/>
    <mesh name="right_hand_link" file="left_hand_link.STL" scale="1 -1 1"/>
    <mesh name="Waist" file="Waist.STL"/>
    <mesh name="Hip_Pitch_Left" file="Hip_Pitch_Left.STL"/>
    <mesh name="Hip_Roll_Left" file="Hip_Roll.STL"/>
    <mesh name="Hip_Yaw_Left" file="Hip_Yaw.STL"/>
    <mesh name="Shank_Left" file="Shank_Left.STL"/>
    <mesh name="Ankle_Cross_Left" file="Ankle_Cross_Left.STL"/>
    <mesh name="left_foot_link" file="foot_link.STL"/>
    <mesh name="Hip_Pitch_Right" file="Hip_Pitch_Left.STL" scale="1 -1 1"/>
    <mesh name="Hip_Roll_Right" file="Hip_Roll.STL"/>
    <mesh name="Hip_Yaw_Right" file="Hip_Yaw.STL"/>
    <mesh name="Shank_Right" file="Shank_Left.STL" scale="1 -1 1"/>
    <mesh name="Ankle_Cross_Right" file="Ankle_Cross_Left.STL" scale="1 -1 1"/>
    <mesh name="right_foot_link" file="foot_link.STL"/>
  </asset>

  <worldbody>
    <body name="torso" pos="0 0 0.6735">
      <site name="torso" pos="0.0 0.0 0.0"/>
      <!-- <site name="torso-vismarker" pos="0 0 0"/> -->
      <site name="jersey" pos="-0.025 0 0.13" size="0.005 0.06 0.08" type="box" group="3"/>
      <site name="jersey-front" pos="0.141 0 0.09" quat="0 0.9986 0 -0.0523" size="0.005 0.05 0.07" type="box" group="3"/>
      <inertial pos="0.0551365 -1.42058e-06 0.105062" quat="0.99996 1.40561e-05 -0.00899532 -1.39249e-05" mass="11.7" diaginertia="0.0915404 0.0767787 0.0556055"/>
      <geom class="visual" material="team" mesh="Trunk"/>
      <!-- <geom class="collision" name="torso_left" size="0.09 0.09" pos="0.055 0.022 0.1" type="capsule" quat="0.997189 -0.074930 0 0"/>
      <geom class="collision" name="torso_right" size="0.09 0.09" pos="0.055 -0.022 0.1" type="capsule" quat="0.997189 0.074930 0 0"/> -->
      <geom class="collision" name="torso" size="0.075 0.1 0.15" pos="0.06 0 0.12" type="box"/>
      <freejoint name="root"/>

      <!-- head -->
      <body name="H1" pos="0.0625 0 0.243">
        <inertial pos="-0.000508 -0.001403 0.057432" quat="0.763881 -0.0132172 0.00173419 0.645219" mass="0.44391" diaginertia="0.000241549 0.00022351 0.000149941"/>
        <joint class="jXXS" name="AAHead_yaw" axis="0 0 1" range="-1.57 1.57"/>
        <geom class="visual" material="gray" mesh="H1"/>

        <body name="H2" pos="0 0 0.06185">
          <site name="head-vismarker" pos="0.01 0 0.11"/>
          <site name="camera" pos="0.05 0 0.12"/>
          <site name="say_a-speaker" pos="0 0 0.06"/>
          <site name="hear_a-micro" pos="0 0 0.13"/>
          <inertial pos="0.007802 0.001262 0.098631" quat="0.988453 0.106172 -0.0745686 -0.0782786" mass="0.631019" diaginertia="0.00203553 0.00192467 0.00172381"/>
          <joint class="jXXS" name="Head_pitch" axis="0 1 0" range="-0.35 1.22"/>
          <geom class="visual" material="gray" mesh="H2"/>
          <geom class="collision" name="head" size="0.08" pos="0.01 0 0.11"/>
        </body>
      </body>

      <!-- left arm -->
      <body name="AL1" pos="0.0575 0.1063 0.219" quat="1 0 0.000440565 0">
        <inertial pos="-0.000677 0.044974 0" quat="0.50423 0.495734 -0.50423 0.495734" mass="0.53" diaginertia="0.001367 0.00129329 0.000292711"/>
        <joint class="jS" name="Left_Shoulder_Pitch" axis="0 1 0" range="-3.31 1.22"/>
        <geom class="visual" material="gray" mesh="AL1"/>

        <body name="AL2" pos="0 0.047 0">
          <inertial pos="0.003862 0.037976 0" quat="0.487991 0.511727 -0.487991 0.511727" mass="0.16" diaginertia="0.000401 0.00034538 0.00017662"/>
          <joint class="jS" name="Left_Shoulder_Roll" axis="1 0 0" range="-1.74 1.57"/>
          <geom class="visual" material="gray" mesh="AL2"/>

          <body name="AL3" pos="0.00025 0.0605 0">
            <inertial pos="0 0.085353 -9.9e-05" quat="0.70641 0.707803 0 0" mass="1.02" diaginertia="0.012869 0.012798 0.000620953"/>
            <joint class="jS" name="Left_Elbow_Pitch" axis="0 1 0" range="-2.27 2.27"/>
            <geom class="visual" material="gray" mesh="AL3"/>
            <geom class="collision" name="left_forearm" size="0.03 0.075" pos="0 0.05 0" quat="0.707105 0.707108 0 0" type="capsule"/>

            <body name="left_hand_link" pos="0 0.1471 0">
              <inertial pos="-0.000108 0.109573 0.000591" quat="0.707866 0.706347 -5.22939e-05 -0.000214913" mass="0.327214" diaginertia="0.008159 0.00813104 0.000214962"/>
              <joint class="jS" name="Left_Elbow_Yaw" axis="0 0 1" range="-2.44 0"/>
              <geom class="visual" material="gray" mesh="left_hand_link"/>
              <geom class="collision" name="left_hand" size="0.03 0.0875" pos="0 0.13 0" quat="0.707105 0.707108 0 0" type="capsule"/>
            </body>
          </body>
        </body>
      </body>

      <!-- right arm -->
      <body name="AR1" pos="0.0575 -0.1063 0.219" quat="1 0 0.000440565 0">
        <inertial pos="-0.000677 -0.044974 0" quat="0.50423 0.495734 -0.50423 0.495734" mass="0.53" diaginertia="0.001367 0.00129329 0.000292711"/>
        <joint class="jS" name="Right_Shoulder_Pitch" axis="0 1 0" range="-3.31 1.22"/>
        <geom class="visual" material="gray" mesh="AR1"/>

        <body name="AR2" pos="0 -0.047 0">
          <inertial pos="0.003862 -0.037976 0" quat="0.511727 0.487991 -0.511727 0.487991" mass="0.16" diaginertia="0.000401 0.00034538 0.00017662"/>
          <joint class="jS" name="Right_Shoulder_Roll" axis="1 0 0" range="-1.57 1.74"/>
          <geom class="visual" material="gray" mesh="AR2"/>

          <body name="AR3" pos="0.00025 -0.0605 0">
            <inertial pos="0 -0.085353 -9.9e-05" quat="0.707803 0.70641 0 0" mass="1.02" diaginertia="0.012869 0.012798 0.000620953"/>
            <joint class="jS" name="Right_Elbow_Pitch" axis="0 1 0" range="-2.27 2.27"/>
            <geom class="visual" material="gray" mesh="AR3"/>
            <geom class="collision" name="right_forearm" size="0.03 0.075" pos="0 -0.05 0" quat="0.707105 0.707108 0 0" type="capsule"/>

            <body name="right_hand_link" pos="0 -0.1471 0">
              <inertial pos="-0.000108 -0.109573 0.000591" quat="0.706347 0.707866 0.000214913 5.22939e-05" mass="0.327214" diaginertia="0.008159 0.00813104 0.000214962"/>
              <joint class="jS" name="Right_Elbow_Yaw" axis="0 0 1" range="0 2.44"/>
              <geom class="visual" material="gray" mesh="right_hand_link"/>
              <geom class="collision" name="right_hand" size="0.03 0.0875" pos="0 -0.13 0" quat="0.707105 0.707108 0 0" type="capsule"/>
            </body>
          </body>
        </body>
      </body>

      <!-- waist -->
      <body name="Waist" pos="0.0625 0 -0.1155">
        <inertial pos="0.002284 3e-06 0.007301" quat="0.983649 0.000360386 -0.180076 0.00269791" mass="2.581" diaginertia="0.00536742 0.005299 0.00474258"/>
        <joint class="jL" name="Waist" axis="0 0 1" range="-1.57 1.57"/>
        <geom class="visual" material="gray" mesh="Waist"/>

        <!-- left leg -->
        <body name="Hip_Pitch_Left" pos="0 0.106 0">
          <inertial pos="0.000534 -0.007296 -0.018083" quat="0.975141 0.2211 0.0145808 0.0017406" mass="1.021" diaginertia="0.00180547 0.00145926 0.00125327"/>
          <joint class="jXL" name="Left_Hip_Pitch" axis="0 1 0" range="-1.8 1.57"/>
          <geom class="visual" material="gray" mesh="Hip_Pitch_Left"/>

          <body name="Hip_Roll_Left" pos="0 0 -0.02">
            <inertial pos="0.001101 2.4e-05 -0.05375" quat="0.707081 -0.00599604 -0.00599604 0.707081" mass="0.385" diaginertia="0.001743 0.00151729 0.000514712"/>
            <joint class="jL" name="Left_Hip_Roll" axis="1 0 0" range="-0.2 1.57"/>
            <geom class="visual" material="gray" mesh="Hip_Roll_Left"/>
            <geom class="collision" name="left_thigh" size="0.05 0.08" pos="0 0 -0.08" type="capsule"/>

            <body name="Hip_Yaw_Left" pos="0 0 -0.081854">
              <inertial pos="-0.007233 0.000206 -0.089184" quat="0.696808 -0.033953 -0.0315708 0.715758" mass="2.166" diaginertia="0.0257334 0.0253024 0.00259215"/>
              <joint class="jL" name="Left_Hip_Yaw" axis="0 0 1" range="-1 1"/>
              <geom class="visual" material="gray" mesh="Hip_Yaw_Left"/>

              <body name="Shank_Left" pos="-0.014 0 -0.134">
                <inertial pos="-0.006012 0.000259 -0.124318" quat="0.997573 0.00144024 -0.023949 0.0653706" mass="1.73" diaginertia="0.0346951 0.0345375 0.00185844"/>
                <joint class="jXXL" name="Left_Knee_Pitch" axis="0 1 0" range="0 2.34"/>
                <geom class="visual" material="gray" mesh="Shank_Left"/>
                <geom class="collision" name="left_calf" size="0.05 0.075" pos="0 0 -0.12" type="capsule"/>

                <body name="Ankle_Cross_Left" pos="0 0 -0.28">
                  <inertial pos="-0.003722 0 -0.007981" quat="0.443136 0.551027 0.551027 0.443136" mass="0.073" diaginertia="2.9e-05 2.56589e-05 1.13411e-05"/>
                  <joint class="jM" name="Left_Ankle_Pitch" axis="0 1 0" range="-0.87 0.35"/>
                  <geom class="visual" material="gray" mesh="Ankle_Cross_Left"/>

                  <body name="left_foot_link" pos="0 0.00025 -0.012">
                    <site name="lfoot-vismarker" pos="0 0 0"/>
                    <inertial pos="-0.000249 0 -0.00914" quat="0 0.679927 0 0.733279" mass="0.685" diaginertia="0.00268212 0.002385 0.000726885"/>
                    <joint class="jXS" name="Left_Ankle_Roll" axis="1 0 0" range="-0.44 0.44"/>
                    <geom class="visual" material="gray" mesh="left_foot_link"/>
                    <!-- <geom class="collision" name="left_foot_1" size="0.02 0.0915" pos="0.01 0.035 -0.01" quat="0.707105 0 0.707108 0" type="capsule"/>
                    <geom class="collision" name="left_foot_2" size="0.02 0.0915" pos="0.01 -0.035 -0.01" quat="0.707105 0 0.707108 0" type="capsule"/> -->
                    <geom class="collision" name="left_foot" type="box" size="0.1115 0.05 0.015" solimp="0.015 1 0.015" pos="0.01 0 -0.015"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>

        <!-- right leg -->
        <body name="Hip_Pitch_Right" pos="0 -0.106 0">
          <inertial pos="0.000534 0.007514 -0.018082" quat="0.973446 -0.228403 0.0147148 -0.00419349" mass="1.021" diaginertia="0.00180552 0.0014632 0.00124928"/>
          <joint class="jXL" name="Right_Hip_Pitch" axis="0 1 0" range="-1.8 1.57"/>
          <geom class="visual" material="gray" mesh="Hip_Pitch_Right"/>

          <body name="Hip_Roll_Right" pos="0 0 -0.02">
            <inertial pos="0.001099 2.4e-05 -0.053748" quat="0.707081 -0.00599604 -0.00599604 0.707081" mass="0.385" diaginertia="0.001743 0.00151729 0.000514712"/>
            <joint class="jL" name="Right_Hip_Roll" axis="1 0 0" range="-1.57 0.2"/>
            <geom class="visual" material="gray" mesh="Hip_Roll_Right"/>
            <geom class="collision" name="right_thigh" size="0.05 0.08" pos="0 0 -0.08" type="capsule"/>

            <body name="Hip_Yaw_Right" pos="0 0 -0.081854">
              <inertial pos="-0.007191 -0.000149 -0.08922" quat="0.714468 -0.0315638 -0.0336391 0.698146" mass="2.17" diaginertia="0.0257623 0.0253298 0.00259389"/>
              <joint class="jL" name="Right_Hip_Yaw" axis="0 0 1" range="-1 1"/>
              <geom class="visual" material="gray" mesh="Hip_Yaw_Right"/>

              <body name="Shank_Right" pos="-0.014 0 -0.134">
                <inertial pos="-0.005741 -0.000541 -0.122602" quat="0.99926 -0.000580963 -0.023461 -0.0304754" mass="1.79" diaginertia="0.0351717 0.0349574 0.00196589"/>
                <joint class="jXXL" name="Right_Knee_Pitch" axis="0 1 0" range="0 2.34"/>
                <geom class="visual" material="gray" mesh="Shank_Right"/>
                <geom class="collision" name="right_calf" size="0.05 0.075" pos="0 0 -0.12" type="capsule"/>

                <body name="Ankle_Cross_Right" pos="0 0 -0.28">
                  <inertial pos="-0.003722 0 -0.007981" quat="0.443136 0.551027 0.551027 0.443136" mass="0.073" diaginertia="2.9e-05 2.56589e-05 1.13411e-05"/>
                  <joint class="jM" name="Right_Ankle_Pitch" axis="0 1 0" range="-0.87 0.35"/>
                  <geom class="visual" material="gray" mesh="Ankle_Cross_Right"/>

                  <body name="right_foot_link" pos="0 -0.00025 -0.012">
                    <site name="rfoot-vismarker" pos="0 0 0"/>
                    <inertial pos="-0.000248 0 -0.00914" quat="0 0.679927 0 0.733279" mass="0.685" diaginertia="0.00268212 0.002385 0.000726885"/>
                    <joint class="jXS" name="Right_Ankle_Roll" axis="1 0 0" range="-0.44 0.44"/>
                    <geom class="visual" material="gray" mesh="right_foot_link"/>
                    <!-- <geom class="collision" name="right_foot_1" size="0.02 0.0915" pos="0.01 0.035 -0.01" quat="0.707105 0 0.707108 0" type="capsule"/>
                    <geom class="collision" name="right_foot_2" size="0.02 0.0915" pos="0.01 -0.035 -0.01" quat="0.707105 0 0.707108 0" type="capsule"/> -->
                    <geom class="collision" name="right_foot" type="box" size="0.1115 0.05 0.015" solimp="0.015 1 0.015" pos="0.01 0 -0.015"/>
                  </body>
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

    <motor name="lae1_tau" joint="Left_Shoulder_Pitch"/>
    <position name="lae1_pos" joint="Left_Shoulder_Pitch"/>
    <velocity name="lae1_vel" joint="Left_Shoulder_Pitch"/>

    <motor name="lae2_tau" joint="Left_Shoulder_Roll"/>
    <position name="lae2_pos" joint="Left_Shoulder_Roll"/>
    <velocity name="lae2_vel" joint="Left_Shoulder_Roll"/>

    <motor name="lae3_tau" joint="Left_Elbow_Pitch"/>
    <position name="lae3_pos" joint="Left_Elbow_Pitch"/>
    <velocity name="lae3_vel" joint="Left_Elbow_Pitch"/>

    <motor name="lae4_tau" joint="Left_Elbow_Yaw"/>
    <position name="lae4_pos" joint="Left_Elbow_Yaw"/>
    <velocity name="lae4_vel" joint="Left_Elbow_Yaw"/>

    <motor name="rae1_tau" joint="Right_Shoulder_Pitch"/>
    <position name="rae1_pos" joint="Right_Shoulder_Pitch"/>
    <velocity name="rae1_vel" joint="Right_Shoulder_Pitch"/>

    <motor name="rae2_tau" joint="Right_Shoulder_Roll"/>
    <position name="rae2_pos" joint="Right_Shoulder_Roll"/>
    <velocity name="rae2_vel" joint="Right_Shoulder_Roll"/>

    <motor name="rae3_tau" joint="Right_Elbow_Pitch"/>
    <position name="rae3_pos" joint="Right_Elbow_Pitch"/>
    <velocity name="rae3_vel" joint="Right_Elbow_Pitch"/>

    <motor name="rae4_tau" joint="Right_Elbow_Yaw"/>
    <position name="rae4_pos" joint="Right_Elbow_Yaw"/>
    <velocity name="rae4_vel" joint="Right_Elbow_Yaw"/>

    <motor name="te1_tau" joint="Waist"/>
    <position name="te1_pos" joint="Waist"/>
    <velocity name="te1_vel" joint="Waist"/>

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
    <framequat name="torso_quat" objtype="site" objname="torso"/><!-- Used for ground-truth perception of robot orientation.-->
    <framepos name="torso_pos" objtype="site" objname="torso"/><!-- Used for ground-truth perception of robot position.-->

    <gyro name="torso_gyro" site="torso"/>
    <accelerometer name="torso_acc" site="torso"/>

    <jointpos name="q_hj1" joint="AAHead_yaw"/>
    <jointpos name="q_hj2" joint="Head_pitch"/>
    <jointpos name="q_laj1" joint="Left_Shoulder_Pitch"/>
    <jointpos name="q_laj2" joint="Left_Shoulder_Roll"/>
    <jointpos name="q_laj3" joint="Left_Elbow_Pitch"/>
    <jointpos name="q_laj4" joint="Left_Elbow_Yaw"/>
    <jointpos name="q_raj1" joint="Right_Shoulder_Pitch"/>
    <jointpos name="q_raj2" joint="Right_Shoulder_Roll"/>
    <jointpos name="q_raj3" joint="Right_Elbow_Pitch"/>
    <jointpos name="q_raj4" joint="Right_Elbow_Yaw"/>
    <jointpos name="q_tj1" joint="Waist"/>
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
    <jointvel name="dq_laj1" joint="Left_Shoulder_Pitch"/>
    <jointvel name="dq_laj2" joint="Left_Shoulder_Roll"/>
    <jointvel name="dq_laj3" joint="Left_Elbow_Pitch"/>
    <jointvel name="dq_laj4" joint="Left_Elbow_Yaw"/>
    <jointvel name="dq_raj1" joint="Right_Shoulder_Pitch"/>
    <jointvel name="dq_raj2" joint="Right_Shoulder_Roll"/>
    <jointvel name="dq_raj3" joint="Right_Elbow_Pitch"/>
    <jointvel name="dq_raj4" joint="Right_Elbow_Yaw"/>
    <jointvel name="dq_tj1" joint="Waist"/>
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

  <contact>
    <exclude body1="Hip_Roll_Left" body2="Shank_Left" />
    <exclude body1="Shank_Left" body2="left_foot_link" />
    <exclude body1="Hip_Roll_Right" body2="Shank_Right" />
    <exclude body1="Shank_Right" body2="right_foot_link" />
  </contact>
</mujoco>
