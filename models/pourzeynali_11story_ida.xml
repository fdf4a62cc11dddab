<mujoco model="pourzeynali_11story_ida">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" gravity="0 0 -9.8100000000000005" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <visual>
    <map znear="0.01" zfar="1000"/>
    <scale framelength="1" framewidth="0.10000000000000001"/>
  </visual>
  <default>
    <default class="/"/>
  </default>
  <asset>
    <material name="slab" class="/" rgba="0.69999999999999996 0.69999999999999996 0.75 1"/>
    <material name="tmd" class="/" rgba="0.84999999999999998 0.29999999999999999 0.20000000000000001 1"/>
    <material name="table" class="/" rgba="0.29999999999999999 0.34999999999999998 0.45000000000000001 1"/>
  </asset>
  <worldbody>
    <light name="//unnamed_light_0" class="/" directional="true" pos="0 -40 60" dir="0 0.5 -1"/>
    <body name="table" pos="0 0 0">
      <inertial pos="0 0 0" mass="22050" diaginertia="1 1 1"/>
      <joint name="table" class="/" type="slide" axis="1 0 0" armature="2.205e+18"/>
      <geom name="table" class="/" type="box" contype="0" conaffinity="0" size="10 10 0.25" material="table" pos="0 0 -0.25"/>
      <site name="table" class="/" pos="0 0 0"/>
      <body name="floor_1" pos="0 0 3">
        <inertial pos="0 0 0" mass="215000" diaginertia="1 1 1"/>
        <joint name="floor_1" class="/" type="slide" axis="1 0 0" damping="105494.82434752514"/>
        <geom name="floor_1" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_1" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_2" pos="0 0 6">
        <inertial pos="0 0 0" mass="201000" diaginertia="1 1 1"/>
        <joint name="floor_2" class="/" type="slide" axis="1 0 0" damping="98625.393924895601"/>
        <geom name="floor_2" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_2" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_3" pos="0 0 9">
        <inertial pos="0 0 0" mass="201000" diaginertia="1 1 1"/>
        <joint name="floor_3" class="/" type="slide" axis="1 0 0" damping="98625.393924895601"/>
        <geom name="floor_3" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_3" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_4" pos="0 0 12">
        <inertial pos="0 0 0" mass="200000" diaginertia="1 1 1"/>
        <joint name="floor_4" class="/" type="slide" axis="1 0 0" damping="98134.720323279194"/>
        <geom name="floor_4" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_4" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_5" pos="0 0 15">
        <inertial pos="0 0 0" mass="201000" diaginertia="1 1 1"/>
        <joint name="floor_5" class="/" type="slide" axis="1 0 0" damping="98625.393924895601"/>
        <geom name="floor_5" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_5" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_6" pos="0 0 18">
        <inertial pos="0 0 0" mass="201000" diaginertia="1 1 1"/>
        <joint name="floor_6" class="/" type="slide" axis="1 0 0" damping="98625.393924895601"/>
        <geom name="floor_6" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_6" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_7" pos="0 0 21">
        <inertial pos="0 0 0" mass="201000" diaginertia="1 1 1"/>
        <joint name="floor_7" class="/" type="slide" axis="1 0 0" damping="98625.393924895601"/>
        <geom name="floor_7" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_7" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_8" pos="0 0 24">
        <inertial pos="0 0 0" mass="203000" diaginertia="1 1 1"/>
        <joint name="floor_8" class="/" type="slide" axis="1 0 0" damping="99606.741128128386"/>
        <geom name="floor_8" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_8" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_9" pos="0 0 27">
        <inertial pos="0 0 0" mass="203000" diaginertia="1 1 1"/>
        <joint name="floor_9" class="/" type="slide" axis="1 0 0" damping="99606.741128128386"/>
        <geom name="floor_9" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_9" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_10" pos="0 0 30">
        <inertial pos="0 0 0" mass="203000" diaginertia="1 1 1"/>
        <joint name="floor_10" class="/" type="slide" axis="1 0 0" damping="99606.741128128386"/>
        <geom name="floor_10" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_10" class="/" pos="0 0 0"/>
      </body>
      <body name="floor_11" pos="0 0 33">
        <inertial pos="0 0 0" mass="176000" diaginertia="1 1 1"/>
        <joint name="floor_11" class="/" type="slide" axis="1 0 0" damping="86358.553884485693"/>
        <geom name="floor_11" class="/" type="box" contype="0" conaffinity="0" size="6 6 0.14999999999999999" material="slab"/>
        <site name="floor_11" class="/" pos="0 0 0"/>
      </body>
      <body name="tmd" pos="0 0 33.649999999999999">
        <inertial pos="0 0 0" mass="66150" diaginertia="1 1 1"/>
        <joint name="tmd" class="/" type="slide" axis="1 0 0"/>
        <geom name="tmd" class="/" type="box" contype="0" conaffinity="0" size="1.5 1.5 0.5" material="tmd"/>
        <site name="tmd" class="/" pos="0 0 0"/>
      </body>
    </body>
    <camera name="side" class="/" pos="0 -105.60000000000001 18.150000000000002" xyaxes="1 0 0 0 0 1"/>
  </worldbody>
  <tendon>
    <fixed name="story_1" class="/" springlength="0 0" stiffness="-2746660.5" damping="1805015.582830138">
      <joint joint="floor_1" coef="1"/>
    </fixed>
    <fixed name="story_2" class="/" springlength="0 0" stiffness="-1963610.5" damping="1835870.5500580037">
      <joint joint="floor_2" coef="1"/>
      <joint joint="floor_1" coef="-1"/>
    </fixed>
    <fixed name="story_3" class="/" springlength="0 0" stiffness="-1386340.5" damping="1805015.582830138">
      <joint joint="floor_3" coef="1"/>
      <joint joint="floor_2" coef="-1"/>
    </fixed>
    <fixed name="story_4" class="/" springlength="0 0" stiffness="-909070.5" damping="1735591.9065674406">
      <joint joint="floor_4" coef="1"/>
      <joint joint="floor_3" coef="-1"/>
    </fixed>
    <fixed name="story_5" class="/" springlength="0 0" stiffness="-255070.5" damping="1735591.9065674406">
      <joint joint="floor_5" coef="1"/>
      <joint joint="floor_4" coef="-1"/>
    </fixed>
    <fixed name="story_6" class="/" springlength="0 0" stiffness="402199.5" damping="1735591.9065674406">
      <joint joint="floor_6" coef="1"/>
      <joint joint="floor_5" coef="-1"/>
    </fixed>
    <fixed name="story_7" class="/" springlength="0 0" stiffness="1059469.5" damping="1735591.9065674406">
      <joint joint="floor_7" coef="1"/>
      <joint joint="floor_6" coef="-1"/>
    </fixed>
    <fixed name="story_8" class="/" springlength="0 0" stiffness="1586739.5" damping="1685452.5848221588">
      <joint joint="floor_8" coef="1"/>
      <joint joint="floor_7" coef="-1"/>
    </fixed>
    <fixed name="story_9" class="/" springlength="0 0" stiffness="2250549.5" damping="1685452.5848221588">
      <joint joint="floor_9" coef="1"/>
      <joint joint="floor_8" coef="-1"/>
    </fixed>
    <fixed name="story_10" class="/" springlength="0 0" stiffness="2914359.5" damping="1685452.5848221588">
      <joint joint="floor_10" coef="1"/>
      <joint joint="floor_9" coef="-1"/>
    </fixed>
    <fixed name="story_11" class="/" springlength="0 0" stiffness="2328169.5" damping="1203343.7218867587">
      <joint joint="floor_11" coef="1"/>
      <joint joint="floor_10" coef="-1"/>
    </fixed>
    <fixed name="stroke" class="/" springlength="0 0" stiffness="2858091.9811220192" damping="60873.890767749872">
      <joint joint="tmd" coef="1"/>
      <joint joint="floor_11" coef="-1"/>
    </fixed>
  </tendon>
  <actuator>
    <general name="table_drive" class="/" ctrllimited="false" actlimited="false" joint="table" dyntype="integrator" biastype="none" gainprm="2.205000000000022e+18"/>
    <general name="hysteresis_1" class="/" ctrllimited="false" actlimited="false" tendon="story_1" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.028564078846153848 0.5 0.5 2 1 0 0 0 0 0" gainprm="-13234309.011000002"/>
    <general name="hysteresis_2" class="/" ctrllimited="false" actlimited="false" tendon="story_2" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.027682426392463589 0.5 0.5 2 1 0 0 0 0 0" gainprm="-13045066.613184541"/>
    <general name="hysteresis_3" class="/" ctrllimited="false" actlimited="false" tendon="story_3" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.027391926398881092 0.5 0.5 2 1 0 0 0 0 0" gainprm="-12691227.339129588"/>
    <general name="hysteresis_4" class="/" ctrllimited="false" actlimited="false" tendon="story_4" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.02729622542771528 0.5 0.5 2 1 0 0 0 0 0" gainprm="-12160468.428047158"/>
    <general name="hysteresis_5" class="/" ctrllimited="false" actlimited="false" tendon="story_5" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.025715624396708908 0.5 0.5 2 1 0 0 0 0 0" gainprm="-11456310.668733818"/>
    <general name="hysteresis_6" class="/" ctrllimited="false" actlimited="false" tendon="story_6" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.023729994351507147 0.5 0.5 2 1 0 0 0 0 0" gainprm="-10571712.483596435"/>
    <general name="hysteresis_7" class="/" ctrllimited="false" actlimited="false" tendon="story_7" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.021347238297265043 0.5 0.5 2 1 0 0 0 0 0" gainprm="-9510194.6614315771"/>
    <general name="hysteresis_8" class="/" ctrllimited="false" actlimited="false" tendon="story_8" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.019119703215771534 0.5 0.5 2 1 0 0 0 0 0" gainprm="-8271757.2022392387"/>
    <general name="hysteresis_9" class="/" ctrllimited="false" actlimited="false" tendon="story_9" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.015815632181848602 0.5 0.5 2 1 0 0 0 0 0" gainprm="-6842316.9508331604"/>
    <general name="hysteresis_10" class="/" ctrllimited="false" actlimited="false" tendon="story_10" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.0120985522686853 0.5 0.5 2 1 0 0 0 0 0" gainprm="-5234196.6680013211"/>
    <general name="hysteresis_11" class="/" ctrllimited="false" actlimited="false" tendon="story_11" dyntype="user" gaintype="fixed" biastype="none" dynprm="0.011160956856202154 0.5 0.5 2 1 0 0 0 0 0" gainprm="-3447396.3537437213"/>
    <general name="damper" class="/" ctrlrange="-1113999.075 1113999.075" ctrllimited="true" forcelimited="true" forcerange="-1113999.075 1113999.075" gear="1" tendon="stroke"/>
  </actuator>
  <sensor>
    <jointpos name="disp_1" joint="floor_1"/>
    <jointpos name="disp_2" joint="floor_2"/>
    <jointpos name="disp_3" joint="floor_3"/>
    <jointpos name="disp_4" joint="floor_4"/>
    <jointpos name="disp_5" joint="floor_5"/>
    <jointpos name="disp_6" joint="floor_6"/>
    <jointpos name="disp_7" joint="floor_7"/>
    <jointpos name="disp_8" joint="floor_8"/>
    <jointpos name="disp_9" joint="floor_9"/>
    <jointpos name="disp_10" joint="floor_10"/>
    <jointpos name="disp_11" joint="floor_11"/>
    <jointpos name="disp_tmd" joint="tmd"/>
    <jointvel name="vel_1" joint="floor_1"/>
    <jointvel name="vel_2" joint="floor_2"/>
    <jointvel name="vel_3" joint="floor_3"/>
    <jointvel name="vel_4" joint="floor_4"/>
    <jointvel name="vel_5" joint="floor_5"/>
    <jointvel name="vel_6" joint="floor_6"/>
    <jointvel name="vel_7" joint="floor_7"/>
    <jointvel name="vel_8" joint="floor_8"/>
    <jointvel name="vel_9" joint="floor_9"/>
    <jointvel name="vel_10" joint="floor_10"/>
    <jointvel name="vel_11" joint="floor_11"/>
    <jointvel name="vel_tmd" joint="tmd"/>
    <accelerometer name="acc_1" site="floor_1"/>
    <accelerometer name="acc_2" site="floor_2"/>
    <accelerometer name="acc_3" site="floor_3"/>
    <accelerometer name="acc_4" site="floor_4"/>
    <accelerometer name="acc_5" site="floor_5"/>
    <accelerometer name="acc_6" site="floor_6"/>
    <accelerometer name="acc_7" site="floor_7"/>
    <accelerometer name="acc_8" site="floor_8"/>
    <accelerometer name="acc_9" site="floor_9"/>
    <accelerometer name="acc_10" site="floor_10"/>
    <accelerometer name="acc_11" site="floor_11"/>
    <accelerometer name="acc_tmd" site="tmd"/>
    <tendonpos name="drift_1" tendon="story_1"/>
    <tendonpos name="drift_2" tendon="story_2"/>
    <tendonpos name="drift_3" tendon="story_3"/>
    <tendonpos name="drift_4" tendon="story_4"/>
    <tendonpos name="drift_5" tendon="story_5"/>
    <tendonpos name="drift_6" tendon="story_6"/>
    <tendonpos name="drift_7" tendon="story_7"/>
    <tendonpos name="drift_8" tendon="story_8"/>
    <tendonpos name="drift_9" tendon="story_9"/>
    <tendonpos name="drift_10" tendon="story_10"/>
    <tendonpos name="drift_11" tendon="story_11"/>
    <tendonpos name="stroke" tendon="stroke"/>
    <tendonvel name="stroke_rate" tendon="stroke"/>
    <actuatorfrc name="hysteretic_force_1" actuator="hysteresis_1"/>
    <actuatorfrc name="hysteretic_force_2" actuator="hysteresis_2"/>
    <actuatorfrc name="hysteretic_force_3" actuator="hysteresis_3"/>
    <actuatorfrc name="hysteretic_force_4" actuator="hysteresis_4"/>
    <actuatorfrc name="hysteretic_force_5" actuator="hysteresis_5"/>
    <actuatorfrc name="hysteretic_force_6" actuator="hysteresis_6"/>
    <actuatorfrc name="hysteretic_force_7" actuator="hysteresis_7"/>
    <actuatorfrc name="hysteretic_force_8" actuator="hysteresis_8"/>
    <actuatorfrc name="hysteretic_force_9" actuator="hysteresis_9"/>
    <actuatorfrc name="hysteretic_force_10" actuator="hysteresis_10"/>
    <actuatorfrc name="hysteretic_force_11" actuator="hysteresis_11"/>
    <jointpos name="table_pos" joint="table"/>
    <jointvel name="table_vel" joint="table"/>
    <accelerometer name="table_acc" site="table"/>
    <actuatorfrc name="damper_force" actuator="damper"/>
  </sensor>
</mujoco>
