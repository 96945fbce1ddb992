<?xml version="1.0"?>
<!--
  The Zagi's autopilot, as a small UAV's (docs/jsbsim.md, "Autopilot"): it runs inside JSBSim at
  the flight-dynamics rate (120 Hz), so a run is deterministic and needs no outside loop.

  roll:      roll setpoint (limited to +-45 deg) -> P on the roll error -> roll-rate demand
             (limited to +-60 deg/s) -> PID on the roll-rate error -> aileron (elevon
             differential, +-0.25 rad); the rate integrator removes the steady roll error in a turn
             and is held while the aileron saturates.
  altitude:  PI on the altitude error + a bank term k (1/cos(phi) - 1) + the trim pitch ->
             pitch demand (-15..+20 deg) -> PI on the pitch error and damping on the pitch rate
             -> elevator (elevon common mode, +-0.40 rad around the trim).
  airspeed:  PI on the true-airspeed error + the trim throttle -> throttle (0..1).

  Inputs set by the plant (python/flock/jsbsim.py): ap/roll-setpoint-rad,
  ap/altitude-setpoint-m, ap/airspeed-setpoint-mps, the trims ap/*-trim* (pitch, elevator,
  aileron against the propeller torque, throttle: from a settled wings-level flight, see trim()) and ap/engage (0: the pilot's fcs/*-cmd-norm drive the surfaces and every
  integrator is held). Gains are properties (ap/gain/...), so a tuning run can change them.
-->
<system name="zagi-autopilot">
  <property value="0"> ap/engage </property>
  <property value="0"> ap/roll-setpoint-rad </property>
  <property value="200"> ap/altitude-setpoint-m </property>
  <property value="18"> ap/airspeed-setpoint-mps </property>
  <property value="0"> ap/pitch-trim-rad </property>
  <property value="0"> ap/elevator-trim-rad </property>
  <property value="0"> ap/aileron-trim-rad </property>
  <property value="0.5"> ap/throttle-trim </property>

  <property value="5.0"> ap/gain/roll-p </property>        <!-- roll-rate demand per roll error, 1/s -->
  <property value="0.5"> ap/gain/roll-i </property>        <!-- 1/s^2 -->
  <property value="0.20"> ap/gain/rate-p </property>       <!-- aileron per roll-rate error, rad per rad/s -->
  <property value="0.0"> ap/gain/rate-i </property>        <!-- rad per rad -->
  <property value="0.0"> ap/gain/rate-d </property>        <!-- rad per rad/s^2 -->
  <property value="0.03"> ap/gain/alt-p </property>        <!-- pitch demand per altitude error, rad/m -->
  <property value="0.005"> ap/gain/alt-i </property>       <!-- rad/(m s) -->
  <property value="0.1"> ap/gain/turn </property>          <!-- pitch demand per (1/cos(phi) - 1), rad -->
  <property value="0.6"> ap/gain/pitch-p </property>       <!-- elevator per pitch error, rad/rad -->
  <property value="0.2"> ap/gain/pitch-i </property>       <!-- rad/(rad s) -->
  <property value="0.03"> ap/gain/pitch-q </property>      <!-- elevator per pitch rate, rad per rad/s -->
  <property value="0.05"> ap/gain/speed-p </property>      <!-- throttle per airspeed error, 1/(m/s) -->
  <property value="0.02"> ap/gain/speed-i </property>      <!-- 1/m -->

  <channel name="ap-roll">
    <summer name="ap/roll-sp-limited-rad">
      <input> ap/roll-setpoint-rad </input>
      <clipto> <min> -0.7854 </min> <max> 0.7854 </max> </clipto>
    </summer>
    <summer name="ap/roll-error-rad">
      <input> ap/roll-sp-limited-rad </input>
      <input> -attitude/phi-rad </input>
    </summer>
    <pid name="ap/roll-pid">
      <input> ap/roll-error-rad </input>
      <kp> ap/gain/roll-p </kp>
      <ki> ap/gain/roll-i </ki>
      <kd> 0 </kd>
      <trigger> ap/roll-hold </trigger>
    </pid>
    <pure_gain name="ap/roll-rate-demand-rad_sec">
      <input> ap/roll-pid </input>
      <gain> 1 </gain>
      <clipto> <min> -1.0472 </min> <max> 1.0472 </max> </clipto>
    </pure_gain>
    <summer name="ap/roll-rate-error-rad_sec">
      <input> ap/roll-rate-demand-rad_sec </input>
      <input> -velocities/p-rad_sec </input>
    </summer>
    <switch name="ap/roll-hold">   <!-- 1: hold the roll and rate integrators -->
      <default value="0"/>
      <test logic="OR" value="1">
        ap/engage LT 0.5
        ap/roll-pid GT 1.0472
        ap/roll-pid LT -1.0472
        ap/roll-rate-pid GT 0.25
        ap/roll-rate-pid LT -0.25
      </test>
    </switch>
    <pid name="ap/roll-rate-pid">
      <input> ap/roll-rate-error-rad_sec </input>
      <kp> ap/gain/rate-p </kp>
      <ki> ap/gain/rate-i </ki>
      <kd> ap/gain/rate-d </kd>
      <trigger> ap/roll-hold </trigger>
    </pid>
    <summer name="ap/aileron-cmd-rad">
      <input> ap/aileron-trim-rad </input>
      <input> ap/roll-rate-pid </input>
      <clipto> <min> -0.25 </min> <max> 0.25 </max> </clipto>
    </summer>
  </channel>

  <channel name="ap-altitude">
    <pure_gain name="ap/altitude-m">
      <input> position/h-agl-ft </input>
      <gain> 0.3048 </gain>
    </pure_gain>
    <summer name="ap/altitude-error-m">
      <input> ap/altitude-setpoint-m </input>
      <input> -ap/altitude-m </input>
      <clipto> <min> -20 </min> <max> 20 </max> </clipto>
    </summer>
    <switch name="ap/hold">        <!-- 1: hold the altitude and pitch integrators -->
      <default value="0"/>
      <test value="1"> ap/engage LT 0.5 </test>
    </switch>
    <pid name="ap/altitude-pid">
      <input> ap/altitude-error-m </input>
      <kp> ap/gain/alt-p </kp>
      <ki> ap/gain/alt-i </ki>
      <kd> 0 </kd>
      <trigger> ap/hold </trigger>
    </pid>
    <fcs_function name="ap/turn-pitch-rad">
      <function>
        <product>
          <property> ap/gain/turn </property>
          <difference>
            <quotient> <value> 1 </value> <max> <cos> <property> attitude/phi-rad </property> </cos> <value> 0.5 </value> </max> </quotient>
            <value> 1 </value>
          </difference>
        </product>
      </function>
    </fcs_function>
    <summer name="ap/pitch-demand-rad">
      <input> ap/pitch-trim-rad </input>
      <input> ap/altitude-pid </input>
      <input> ap/turn-pitch-rad </input>
      <clipto> <min> -0.2618 </min> <max> 0.3491 </max> </clipto>
    </summer>
    <summer name="ap/pitch-error-rad">
      <input> ap/pitch-demand-rad </input>
      <input> -attitude/theta-rad </input>
    </summer>
    <pid name="ap/pitch-pid">
      <input> ap/pitch-error-rad </input>
      <kp> ap/gain/pitch-p </kp>
      <ki> ap/gain/pitch-i </ki>
      <kd> 0 </kd>
      <trigger> ap/hold </trigger>
    </pid>
    <pure_gain name="ap/pitch-damping-rad">
      <input> velocities/q-rad_sec </input>
      <gain> ap/gain/pitch-q </gain>
    </pure_gain>
    <summer name="ap/elevator-delta-rad">   <!-- positive elevator is trailing edge down, nose down -->
      <input> -ap/pitch-pid </input>
      <input> ap/pitch-damping-rad </input>
      <clipto> <min> -0.40 </min> <max> 0.40 </max> </clipto>
    </summer>
    <summer name="ap/elevator-cmd-rad">
      <input> ap/elevator-trim-rad </input>
      <input> ap/elevator-delta-rad </input>
    </summer>
  </channel>

  <channel name="ap-airspeed">
    <pure_gain name="ap/airspeed-mps">
      <input> velocities/vt-fps </input>
      <gain> 0.3048 </gain>
    </pure_gain>
    <summer name="ap/airspeed-error-mps">
      <input> ap/airspeed-setpoint-mps </input>
      <input> -ap/airspeed-mps </input>
    </summer>
    <switch name="ap/speed-hold">
      <default value="0"/>
      <test logic="OR" value="1">
        ap/engage LT 0.5
        ap/throttle-raw GT 1
        ap/throttle-raw LT 0
      </test>
    </switch>
    <pid name="ap/speed-pid">
      <input> ap/airspeed-error-mps </input>
      <kp> ap/gain/speed-p </kp>
      <ki> ap/gain/speed-i </ki>
      <kd> 0 </kd>
      <trigger> ap/speed-hold </trigger>
    </pid>
    <summer name="ap/throttle-raw">
      <input> ap/throttle-trim </input>
      <input> ap/speed-pid </input>
    </summer>
    <pure_gain name="ap/throttle-cmd">
      <input> ap/throttle-raw </input>
      <gain> 1 </gain>
      <clipto> <min> 0 </min> <max> 1 </max> </clipto>
    </pure_gain>
  </channel>
</system>
