<?xml version="1.0"?>
<!--
  uav20 propulsion motor: brushless outrunner with its controller, 2.0 kW shaft power at full
  throttle (continuous rating of 1 kg class outrunners for 20 kg airframes, about 100 W per kg of
  aircraft). JSBSim's electric engine delivers throttle x power to the propeller.
-->
<electric_engine name="uav20_motor">
  <power unit="WATTS"> 2000.0 </power>
</electric_engine>
