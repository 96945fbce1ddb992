<?xml version="1.0"?>
<!--
  Zagi-class flying wing for flock (docs/jsbsim.md).

  Source of every mass, geometry and aerodynamic number below: R. W. Beard and T. W. McLain,
  "Small Unmanned Aircraft: Theory and Practice", Princeton University Press, 2012, appendix E,
  the Zagi flying-wing parameters (table E.2), with the aerodynamic model of chapter 4
  (eqs. 4.6, 4.9-4.11, 4.14; coefficients per radian, body rates made dimensionless by b/2Va and
  c/2Va). The values were entered from the book as the authors of this file know it; docs/jsbsim.md
  lists them and says what to check against a copy of the book.

  Two departures from the book, both stated in docs/jsbsim.md:
  - drag due to elevon deflection is C_D_de * |de| (the book's linear C_D_de * de gives negative
    drag at the trimmed, trailing-edge-up elevon deflection);
  - propulsion is a JSBSim brushless DC motor driving a 9.4 x 5.0 in pusher propeller (JSBSim's
    DJI E305 / 9450 data, in engine/), because the book's Zagi thrust model (k_motor = 20 m/s)
    cannot hold the 18 m/s cruise that flock flies.

  Frames: JSBSim structural frame (x aft, y right, z up), CG at the origin, moments about the CG.
  Elevons: positive deflection is trailing edge down; elevator de = (left + right)/2,
  aileron da = (left - right)/2 (positive da rolls right, C_l_da > 0).
-->
<fdm_config name="zagi" version="2.0" release="BETA">
  <fileheader>
    <author>flock project</author>
    <description>Zagi-class flying wing, 1.56 kg, 1.42 m span, electric pusher, elevons</description>
    <reference refID="Beard2012" author="R. W. Beard, T. W. McLain"
               title="Small Unmanned Aircraft: Theory and Practice, appendix E (Zagi)" date="2012"/>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> 0.2589 </wingarea>   <!-- S -->
    <wingspan unit="M"> 1.4224 </wingspan>    <!-- b -->
    <chord unit="M"> 0.3302 </chord>          <!-- c -->
    <location name="AERORP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="VRP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>

  <mass_balance>
    <!-- inertia tensor [Jx 0 -Jxz; 0 Jy 0; -Jxz 0 Jz] as in the book: JSBSim negates ixz -->
    <ixx unit="KG*M2"> 0.1147 </ixx>
    <iyy unit="KG*M2"> 0.0576 </iyy>
    <izz unit="KG*M2"> 0.1712 </izz>
    <ixz unit="KG*M2"> 0.0015 </ixz>
    <emptywt unit="KG"> 1.56 </emptywt>
    <location name="CG" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>

  <ground_reactions>
    <!-- skid points, only so that a landing is not a fall through the ground -->
    <contact type="STRUCTURE" name="NOSE">
      <location unit="M"> <x> -0.30 </x> <y> 0 </y> <z> -0.05 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 2000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 60 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="LEFT_TIP">
      <location unit="M"> <x> 0.25 </x> <y> -0.71 </y> <z> -0.02 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 2000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 60 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="RIGHT_TIP">
      <location unit="M"> <x> 0.25 </x> <y> 0.71 </y> <z> -0.02 </z> </location>
      <static_friction> 0.8 </static_friction> <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 2000 </spring_coeff> <damping_coeff unit="N/M/SEC"> 60 </damping_coeff>
    </contact>
  </ground_reactions>

  <propulsion>
    <engine file="zagi_motor">
      <thruster file="zagi_prop">
        <location unit="M"> <x> 0.30 </x> <y> 0 </y> <z> 0 </z> </location>
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
        <sense> 1 </sense>
        <p_factor> 0 </p_factor>
      </thruster>
    </engine>
  </propulsion>

  <!-- roll-attitude, altitude and airspeed hold (ap/ properties) -->
  <system file="zagi-autopilot"/>

  <flight_control name="zagi elevons">
    <channel name="mixer">
      <!-- Without the autopilot (ap/engage 0, e.g. while JSBSim trims) the pilot's normalized
           commands drive the surfaces: elevator 1 = 0.5 rad, aileron 1 = 0.3 rad. -->
      <pure_gain name="fcs/zagi/pilot-de-rad"> <input> fcs/elevator-cmd-norm </input> <gain> 0.5 </gain> </pure_gain>
      <pure_gain name="fcs/zagi/pilot-da-rad"> <input> fcs/aileron-cmd-norm </input> <gain> 0.3 </gain> </pure_gain>
      <switch name="fcs/zagi/de-cmd-rad">
        <default value="0"/>
        <test logic="AND" value="ap/elevator-cmd-rad"> ap/engage GT 0.5 </test>
        <test logic="AND" value="fcs/zagi/pilot-de-rad"> ap/engage LE 0.5 </test>
      </switch>
      <switch name="fcs/zagi/da-cmd-rad">
        <default value="0"/>
        <test logic="AND" value="ap/aileron-cmd-rad"> ap/engage GT 0.5 </test>
        <test logic="AND" value="fcs/zagi/pilot-da-rad"> ap/engage LE 0.5 </test>
      </switch>
      <summer name="fcs/zagi/left-cmd-rad">
        <input> fcs/zagi/de-cmd-rad </input>
        <input> fcs/zagi/da-cmd-rad </input>
        <clipto> <min> -0.45 </min> <max> 0.45 </max> </clipto>
      </summer>
      <summer name="fcs/zagi/right-cmd-rad">
        <input> fcs/zagi/de-cmd-rad </input>
        <input> -fcs/zagi/da-cmd-rad </input>
        <clipto> <min> -0.45 </min> <max> 0.45 </max> </clipto>
      </summer>
      <!-- hobby servo: 30 ms lag, 400 deg/s, +-0.45 rad (26 deg) of travel -->
      <actuator name="fcs/zagi/left-elevon">
        <input> fcs/zagi/left-cmd-rad </input>
        <lag> 33 </lag>
        <rate_limit> 7.0 </rate_limit>
        <clipto> <min> -0.45 </min> <max> 0.45 </max> </clipto>
        <output> fcs/elevon-left-pos-rad </output>
      </actuator>
      <actuator name="fcs/zagi/right-elevon">
        <input> fcs/zagi/right-cmd-rad </input>
        <lag> 33 </lag>
        <rate_limit> 7.0 </rate_limit>
        <clipto> <min> -0.45 </min> <max> 0.45 </max> </clipto>
        <output> fcs/elevon-right-pos-rad </output>
      </actuator>
      <fcs_function name="fcs/zagi/de-rad">
        <function> <product> <value> 0.5 </value>
          <sum> <property> fcs/elevon-left-pos-rad </property> <property> fcs/elevon-right-pos-rad </property> </sum>
        </product> </function>
      </fcs_function>
      <fcs_function name="fcs/zagi/da-rad">
        <function> <product> <value> 0.5 </value>
          <difference> <property> fcs/elevon-left-pos-rad </property> <property> fcs/elevon-right-pos-rad </property> </difference>
        </product> </function>
      </fcs_function>
      <switch name="fcs/zagi/throttle">
        <default value="0"/>
        <test logic="AND" value="ap/throttle-cmd"> ap/engage GT 0.5 </test>
        <test logic="AND" value="fcs/throttle-cmd-norm"> ap/engage LE 0.5 </test>
        <output> fcs/throttle-pos-norm </output>
      </switch>
    </channel>
  </flight_control>

  <aerodynamics>
    <property value="-0.22"> aero/zagi/CY-beta-winglets </property>
    <property value="0.046"> aero/zagi/Cn-beta-winglets </property>
    <property value="-0.0195"> aero/zagi/Cn-r-winglets </property>
    <!-- eq. 4.10: blending function sigma(alpha), M = 50, alpha0 = 0.4712 rad -->
    <function name="aero/zagi/sigma">
      <quotient>
        <sum>
          <value> 1 </value>
          <exp> <product> <value> -50 </value> <difference> <property> aero/alpha-rad </property> <value> 0.4712 </value> </difference> </product> </exp>
          <exp> <product> <value> 50 </value> <sum> <property> aero/alpha-rad </property> <value> 0.4712 </value> </sum> </product> </exp>
        </sum>
        <product>
          <sum> <value> 1 </value>
            <exp> <product> <value> -50 </value> <difference> <property> aero/alpha-rad </property> <value> 0.4712 </value> </difference> </product> </exp>
          </sum>
          <sum> <value> 1 </value>
            <exp> <product> <value> 50 </value> <sum> <property> aero/alpha-rad </property> <value> 0.4712 </value> </sum> </product> </exp>
          </sum>
        </product>
      </quotient>
    </function>
    <!-- linear lift C_L0 + C_L_alpha alpha: C_L0 = 0.09167, C_L_alpha = 3.5016 -->
    <function name="aero/zagi/CL-lin">
      <sum> <value> 0.09167 </value> <product> <value> 3.5016 </value> <property> aero/alpha-rad </property> </product> </sum>
    </function>
    <!-- eq. 4.9: C_L(alpha) = (1 - sigma)(C_L0 + C_L_alpha alpha) + sigma 2 sign(alpha) sin^2(alpha) cos(alpha) -->
    <function name="aero/zagi/CL-alpha">
      <sum>
        <product>
          <difference> <value> 1 </value> <property> aero/zagi/sigma </property> </difference>
          <property> aero/zagi/CL-lin </property>
        </product>
        <product>
          <property> aero/zagi/sigma </property> <value> 2 </value>
          <sign> <property> aero/alpha-rad </property> </sign>
          <sin> <property> aero/alpha-rad </property> </sin>
          <sin> <property> aero/alpha-rad </property> </sin>
          <cos> <property> aero/alpha-rad </property> </cos>
        </product>
      </sum>
    </function>
    <!-- eq. 4.11: C_D(alpha) = C_Dp + (C_L0 + C_L_alpha alpha)^2 / (pi e AR); C_Dp = 0.0254, e = 0.9,
         AR = b^2/S = 7.8146, pi e AR = 22.096 -->
    <function name="aero/zagi/CD-alpha">
      <sum>
        <value> 0.0254 </value>
        <quotient>
          <product> <property> aero/zagi/CL-lin </property> <property> aero/zagi/CL-lin </property> </product>
          <value> 22.096 </value>
        </quotient>
      </sum>
    </function>

    <axis name="LIFT">
      <function name="aero/force/zagi-L-alpha">
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> aero/zagi/CL-alpha </property> </product>
      </function>
      <function name="aero/force/zagi-L-q">  <!-- C_L_q = 2.8932 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> aero/ci2vel </property> <property> velocities/q-aero-rad_sec </property> <value> 2.8932 </value> </product>
      </function>
      <function name="aero/force/zagi-L-de">  <!-- C_L_de = 0.2724 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> fcs/zagi/de-rad </property> <value> 0.2724 </value> </product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/force/zagi-D-alpha">
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> aero/zagi/CD-alpha </property> </product>
      </function>
      <function name="aero/force/zagi-D-de">  <!-- C_D_de = 0.3045, on |de| (see the header); C_D_q = 0 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <abs> <property> fcs/zagi/de-rad </property> </abs> <value> 0.3045 </value> </product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/force/zagi-Y-beta">  <!-- C_Y_beta = -0.07359; C_Y0 = C_Y_p = C_Y_r = C_Y_da = 0 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> aero/beta-rad </property> <value> -0.07359 </value> </product>
      </function>
      <function name="aero/force/zagi-Y-beta-winglets">  <!-- winglets, see the header: C_Y_beta_w -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> aero/beta-rad </property> <property> aero/zagi/CY-beta-winglets </property> </product>
      </function>
    </axis>

    <axis name="ROLL">  <!-- C_l0 = 0 -->
      <function name="aero/moment/zagi-l-beta">  <!-- C_l_beta = -0.02854 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property> <value> -0.02854 </value> </product>
      </function>
      <function name="aero/moment/zagi-l-p">  <!-- C_l_p = -0.3209 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property> <property> velocities/p-aero-rad_sec </property> <value> -0.3209 </value> </product>
      </function>
      <function name="aero/moment/zagi-l-r">  <!-- C_l_r = 0.03066 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property> <property> velocities/r-aero-rad_sec </property> <value> 0.03066 </value> </product>
      </function>
      <function name="aero/moment/zagi-l-da">  <!-- C_l_da = 0.1682 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> fcs/zagi/da-rad </property> <value> 0.1682 </value> </product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/moment/zagi-m-0-alpha">  <!-- C_m0 = -0.02338, C_m_alpha = -0.5675 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/cbarw-ft </property>
          <sum> <value> -0.02338 </value> <product> <property> aero/alpha-rad </property> <value> -0.5675 </value> </product> </sum>
        </product>
      </function>
      <function name="aero/moment/zagi-m-q">  <!-- C_m_q = -1.3990 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/cbarw-ft </property>
          <property> aero/ci2vel </property> <property> velocities/q-aero-rad_sec </property> <value> -1.3990 </value> </product>
      </function>
      <function name="aero/moment/zagi-m-de">  <!-- C_m_de = -0.3254 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/cbarw-ft </property>
          <property> fcs/zagi/de-rad </property> <value> -0.3254 </value> </product>
      </function>
    </axis>

    <axis name="YAW">  <!-- C_n0 = 0 -->
      <function name="aero/moment/zagi-n-beta">  <!-- C_n_beta = -0.00040 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property> <value> -0.00040 </value> </product>
      </function>
      <function name="aero/moment/zagi-n-p">  <!-- C_n_p = -0.01297 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property> <property> velocities/p-aero-rad_sec </property> <value> -0.01297 </value> </product>
      </function>
      <function name="aero/moment/zagi-n-r">  <!-- C_n_r = -0.00434 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property> <property> velocities/r-aero-rad_sec </property> <value> -0.00434 </value> </product>
      </function>
      <function name="aero/moment/zagi-n-da">  <!-- C_n_da = -0.00328 -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> fcs/zagi/da-rad </property> <value> -0.00328 </value> </product>
      </function>
      <function name="aero/moment/zagi-n-beta-winglets">  <!-- winglets: C_n_beta_w -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property> <property> aero/zagi/Cn-beta-winglets </property> </product>
      </function>
      <function name="aero/moment/zagi-n-r-winglets">  <!-- winglets: C_n_r_w -->
        <product> <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property> <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property> <property> velocities/r-aero-rad_sec </property> <property> aero/zagi/Cn-r-winglets </property> </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
