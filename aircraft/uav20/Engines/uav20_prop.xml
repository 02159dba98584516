<?xml version="1.0"?>
<!--
  uav20 propeller: 20x10 two-blade fixed-pitch (pitch/diameter 0.50).
  Coefficients: the APC 18x8E PER3 data bundled with JSBSim (engine/APC_18x8E.xml, at 10000 RPM)
  with the advance ratio J stretched by the pitch-ratio ratio (10/20) / (8/18) = 1.125, the usual
  first-order scaling between propellers of one family; past zero thrust the curves are continued
  linearly into windmilling (negative thrust and power).
  ixx: shaft inertia of the blade pair, (1/12) m D^2 = (1/12) x 0.10 kg x 0.508^2 = 2.2e-3 kg m^2
  (100 g composite 20x10), plus the outrunner bell, hub and spinner (0.35 kg at 35 mm: 0.4e-3),
  rounded to 3.0e-3 kg m^2. (JSBSim's steady-state thrust search, FGPropulsion::GetSteadyState,
  which the trim uses, diverges with this motor for shaft inertias below about 2.5e-3 kg m^2.)
-->
<propeller name="uav20_prop">
  <ixx unit="KG*M2"> 3.0e-03 </ixx>
  <diameter unit="IN"> 20 </diameter>
  <numblades> 2 </numblades>
  <constspeed> 0 </constspeed>

  <table name="C_THRUST" type="internal">
    <tableData>
        0.0000     0.0836
        0.0227     0.0822
        0.0456     0.0806
        0.0683     0.0789
        0.0910     0.0771
        0.1138     0.0753
        0.1366     0.0732
        0.1593     0.0711
        0.1821     0.0688
        0.2049     0.0665
        0.2276     0.0640
        0.2504     0.0613
        0.2732     0.0586
        0.2959     0.0557
        0.3187     0.0527
        0.3414     0.0496
        0.3642     0.0464
        0.3870     0.0430
        0.4097     0.0397
        0.4325     0.0362
        0.4553     0.0327
        0.4780     0.0291
        0.5007     0.0254
        0.5236     0.0218
        0.5463     0.0181
        0.5690     0.0144
        0.5917     0.0107
        0.6146     0.0071
        0.6373     0.0035
        0.6600    -0.0001
        0.7600    -0.0150
        0.9600    -0.0450
    </tableData>
  </table>

  <table name="C_POWER" type="internal">
    <tableData>
        0.0000     0.0250
        0.0227     0.0253
        0.0456     0.0255
        0.0683     0.0257
        0.0910     0.0258
        0.1138     0.0259
        0.1366     0.0259
        0.1593     0.0259
        0.1821     0.0258
        0.2049     0.0257
        0.2276     0.0254
        0.2504     0.0251
        0.2732     0.0247
        0.2959     0.0242
        0.3187     0.0236
        0.3414     0.0229
        0.3642     0.0222
        0.3870     0.0213
        0.4097     0.0203
        0.4325     0.0192
        0.4553     0.0181
        0.4780     0.0168
        0.5007     0.0155
        0.5236     0.0141
        0.5463     0.0126
        0.5690     0.0110
        0.5917     0.0093
        0.6146     0.0076
        0.6373     0.0058
        0.6600     0.0040
        0.7600    -0.0039
        0.9600    -0.0118
    </tableData>
  </table>
</propeller>
