<?xml version="1.0"?>
<!-- JSBSim 1.3.3 data file engine/DJI_E305.xml (LGPL-2.1, the JSBSim project), copied unchanged
     but for this comment: a 960 Kv brushless outrunner on a 4S battery (14.63 V). -->
<!--bldc_engine name="DJI E305"-->
  <brushless_dc_motor name="DJI E305">
  <velocityconstant> 960 </velocityconstant>
  <coilresistance>0.117</coilresistance>
  <noloadcurrent>0.45</noloadcurrent>
  <maxvolts> 14.63 </maxvolts>
</brushless_dc_motor>
