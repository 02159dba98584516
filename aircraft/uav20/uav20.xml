<?xml version="1.0"?>
<!--
  uav20: a generic 20 kg, 3 m span, electric fixed-wing UAV with a fixed tricycle gear, written for
  gearmon's touchdown runs (gearmon/touchdown.py). JSBSim-ML 2.0, metric units throughout.

  It is not a model of a particular aircraft: every value is either a design choice of a typical
  20 kg class UAV (stated as such) or derived from those choices with a textbook estimate, cited
  inline. Symbols: b span, S wing area, c chord, A aspect ratio, V_h / V_v tail volume
  coefficients, l_h / l_v tail arms from the CG, eta tail dynamic-pressure ratio.

  References
    [Raymer]    D. P. Raymer, Aircraft Design: A Conceptual Approach, 6th ed., AIAA 2018.
    [Anderson]  J. D. Anderson, Fundamentals of Aerodynamics, 6th ed., McGraw-Hill 2017
                (thin-airfoil flap effectiveness, Helmbold lifting-surface slope).
    [McCormick] B. W. McCormick, Aerodynamics, Aeronautics and Flight Mechanics, 2nd ed., Wiley 1995
                (ground effect on induced drag).
    [Phillips]  W. F. Phillips, Mechanics of Flight, 2nd ed., Wiley 2010 (roll damping, yaw and
                roll rate derivatives from lifting-line and strip theory).
    [Hoerner]   S. F. Hoerner, Fluid-Dynamic Drag, 1965 (flat plates, wheels).

  Design point: MTOW 20.0 kg (W = 196.1 N), b = 3.00 m, S = 0.90 m^2 (c = 0.30 m, A = 10),
  wing loading 218 N/m^2; landing with the airbrakes out at 22 m/s = 1.3 x their stall speed.
-->
<fdm_config name="uav20" version="2.0" release="ALPHA"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

    <fileheader>
        <author> gearmon </author>
        <filecreationdate> 2024-01-01 </filecreationdate>
        <version> 1.0 </version>
        <description> Generic 20 kg electric fixed-wing UAV, tricycle gear (gearmon touchdown studies) </description>
    </fileheader>

    <!--
      Structural frame: x aft from the nose, y right, z up from the fuselage datum, metres.
      Fuselage 2.0 m long. Rectangular high wing, leading edge at x = 0.625 m: quarter chord at
      x = 0.70 m, 0.10 m above the datum. The design CG (x = 0.70 m, on the datum) sits at the wing
      quarter chord; the static margin comes from the tail (Cm_alpha below).
      Tail: V_h = 0.5 and V_v = 0.04 ([Raymer] ch. 6, tail volume coefficients of homebuilt and general-aviation aircraft)
      on arms l_h = l_v = 1.0 m: S_h = V_h S c / l_h = 0.135 m^2 (A_h = 4.5, b_h = 0.78 m),
      S_v = V_v S b / l_v = 0.108 m^2 (A_v = 1.5).
    -->
    <metrics>
        <wingarea unit="M2"> 0.90 </wingarea>
        <wingspan unit="M"> 3.00 </wingspan>
        <chord unit="M"> 0.30 </chord>
        <htailarea unit="M2"> 0.135 </htailarea>
        <htailarm unit="M"> 1.00 </htailarm>
        <vtailarea unit="M2"> 0.108 </vtailarea>
        <vtailarm unit="M"> 1.00 </vtailarm>
        <!-- wing quarter chord at the design CG station: lift makes no moment about the CG, the
             drag of the high wing (0.10 m above it) a small nose-up one -->
        <location name="AERORP" unit="M">
            <x> 0.70 </x>
            <y> 0.00 </y>
            <z> 0.10 </z>
        </location>
        <location name="EYEPOINT" unit="M">
            <x> 0.15 </x>
            <y> 0.00 </y>
            <z> 0.05 </z>
        </location>
        <location name="VRP" unit="M">
            <x> 0.70 </x>
            <y> 0.00 </y>
            <z> 0.00 </z>
        </location>
    </metrics>

    <!--
      Empty mass 17.0 kg (everything but the payload), a design breakdown: structure 8.0 kg (0.40 of
      MTOW, composite small-UAV structural fraction 0.35-0.45), battery 6.0 kg (1.1 kWh at 180 Wh/kg),
      motor, controller and propeller 1.35 kg, avionics and servos 1.65 kg; placed at the design CG.
      Inertia of the empty aircraft from the nondimensional radii of gyration of a single-engine
      propeller aircraft, R_x = 0.25, R_y = 0.38, R_z = 0.39 ([Raymer] ch. 16, typical nondimensional radii of gyration):
        Ixx = m (b R_x / 2)^2 = 17.0 (3.0 x 0.25 / 2)^2 = 2.39 kg m^2
        Iyy = m (L R_y / 2)^2 = 17.0 (2.0 x 0.38 / 2)^2 = 2.45 kg m^2  (L = 2.0 m fuselage)
        Izz = m ((b + L) / 2 x R_z / 2)^2 = 17.0 (2.5 x 0.39 / 2)^2 = 4.04 kg m^2
      Ixz = 0 (symmetric, no product of inertia estimate at this level).
      Payload 3.0 kg point mass at the CG: gross mass 20.0 kg at the default loading. gearmon reaches
      other masses by scaling this point mass, so the CG does not move.
    -->
    <mass_balance>
        <ixx unit="KG*M2"> 2.39 </ixx>
        <iyy unit="KG*M2"> 2.45 </iyy>
        <izz unit="KG*M2"> 4.04 </izz>
        <ixz unit="KG*M2"> 0.0 </ixz>
        <emptywt unit="KG"> 17.0 </emptywt>
        <location name="CG" unit="M">
            <x> 0.70 </x>
            <y> 0.00 </y>
            <z> 0.00 </z>
        </location>
        <pointmass name="PAYLOAD">
            <weight unit="KG"> 3.0 </weight>
            <location unit="M">
                <x> 0.70 </x>
                <y> 0.00 </y>
                <z> 0.00 </z>
            </location>
        </pointmass>
    </mass_balance>

    <!--
      Fixed tricycle gear; each contact lumps leg and tyre into one spring and damper.
      Mains 0.10 m aft of the CG: nose-wheel share of the static weight 0.10 / 0.70 = 14 %
      ([Raymer] ch. 11: 8-15 %). Track 0.80 m, CG 0.35 m above the uncompressed main contacts.
      Static loads at 20 kg: each main 0.857 x 196.1 / 2 = 84.0 N, nose 28.0 N.
      Springs for a 25 mm static deflection: k_main = 84.0 / 0.025 = 3360 N/m, k_nose = 28.0 / 0.025
      = 1120 N/m. Dampers at 0.25 of critical on the static mass of each leg (spring leg with a
      pneumatic tyre; below 0.5, so that the contact force rises from c v0 to a peak after impact):
      c = 2 x 0.25 x sqrt(k m): main 0.5 sqrt(3360 x 8.57) = 85 N s/m, nose 0.5 sqrt(1120 x 2.86)
      = 28 N s/m. Compression at a 3 m/s touchdown about 0.11 m.
      The nose contact sits 0.037 m higher than the mains (0.70 m x tan 3 deg): with equal static
      deflections the aircraft stands 3 deg nose-down, so the wing makes no lift on the ground run
      (alpha -2.5 deg) and the aircraft does not skip after touchdown; the main wheels touch first
      at any pitch attitude above -3 deg, and the approach attitudes are -2 to +5 deg. Tip-back
      angle at rest atan(0.10 / 0.32) = 17 deg (at least 15 deg, [Raymer] ch. 11).
      Friction: rubber on asphalt, static 0.8, dynamic 0.5; rolling 0.03 for small pneumatic tyres.
    -->
    <ground_reactions>
        <contact type="BOGEY" name="NOSE">
            <location unit="M">
                <x> 0.10 </x>
                <y> 0.00 </y>
                <z> -0.313 </z>
            </location>
            <static_friction> 0.8 </static_friction>
            <dynamic_friction> 0.5 </dynamic_friction>
            <rolling_friction> 0.03 </rolling_friction>
            <spring_coeff unit="N/M"> 1120 </spring_coeff>
            <damping_coeff unit="N/M/SEC"> 28 </damping_coeff>
            <max_steer unit="DEG"> 30 </max_steer>
            <brake_group> NONE </brake_group>
            <retractable> 0 </retractable>
        </contact>
        <contact type="BOGEY" name="LEFT_MAIN">
            <location unit="M">
                <x> 0.80 </x>
                <y> -0.40 </y>
                <z> -0.35 </z>
            </location>
            <static_friction> 0.8 </static_friction>
            <dynamic_friction> 0.5 </dynamic_friction>
            <rolling_friction> 0.03 </rolling_friction>
            <spring_coeff unit="N/M"> 3360 </spring_coeff>
            <damping_coeff unit="N/M/SEC"> 85 </damping_coeff>
            <max_steer unit="DEG"> 0 </max_steer>
            <brake_group> LEFT </brake_group>
            <retractable> 0 </retractable>
        </contact>
        <contact type="BOGEY" name="RIGHT_MAIN">
            <location unit="M">
                <x> 0.80 </x>
                <y> 0.40 </y>
                <z> -0.35 </z>
            </location>
            <static_friction> 0.8 </static_friction>
            <dynamic_friction> 0.5 </dynamic_friction>
            <rolling_friction> 0.03 </rolling_friction>
            <spring_coeff unit="N/M"> 3360 </spring_coeff>
            <damping_coeff unit="N/M/SEC"> 85 </damping_coeff>
            <max_steer unit="DEG"> 0 </max_steer>
            <brake_group> RIGHT </brake_group>
            <retractable> 0 </retractable>
        </contact>
    </ground_reactions>

    <!--
      2.0 kW electric motor (static thrust about 105 N, T/W 0.54) turning a 20x10 fixed-pitch tractor
      propeller on the datum line; both files are in Engines/ beside this one. No fuel: the battery
      is part of the empty mass.
    -->
    <propulsion>
        <engine file="uav20_motor">
            <thruster file="uav20_prop">
                <location unit="M">
                    <x> -0.05 </x>
                    <y> 0.00 </y>
                    <z> 0.00 </z>
                </location>
                <orient unit="DEG">
                    <roll> 0.0 </roll>
                    <pitch> 0.0 </pitch>
                    <yaw> 0.0 </yaw>
                </orient>
                <sense> 1 </sense>
            </thruster>
        </engine>
    </propulsion>

    <!--
      Controls: elevator +-25 deg, ailerons +-20 deg, rudder +-25 deg (positive trailing edge down /
      left, JSBSim convention), direct from the command plus trim. Airbrakes (speed brakes) deploy
      in 1 s. No flaps.
    -->
    <flight_control name="FCS: uav20">
        <channel name="Pitch">
            <summer name="Pitch Trim Sum">
                <input>fcs/elevator-cmd-norm</input>
                <input>fcs/pitch-trim-cmd-norm</input>
                <clipto>
                    <min>-1</min>
                    <max>1</max>
                </clipto>
            </summer>
            <aerosurface_scale name="Elevator Control">
                <input>fcs/pitch-trim-sum</input>
                <range>
                    <min>-0.436</min>
                    <max>0.436</max>
                </range>
                <output>fcs/elevator-pos-rad</output>
            </aerosurface_scale>
        </channel>
        <channel name="Roll">
            <summer name="Roll Trim Sum">
                <input>fcs/aileron-cmd-norm</input>
                <input>fcs/roll-trim-cmd-norm</input>
                <clipto>
                    <min>-1</min>
                    <max>1</max>
                </clipto>
            </summer>
            <aerosurface_scale name="Left Aileron Control">
                <input>fcs/roll-trim-sum</input>
                <range>
                    <min>-0.349</min>
                    <max>0.349</max>
                </range>
                <output>fcs/left-aileron-pos-rad</output>
            </aerosurface_scale>
        </channel>
        <channel name="Yaw">
            <summer name="Yaw Trim Sum">
                <input>fcs/rudder-cmd-norm</input>
                <input>fcs/yaw-trim-cmd-norm</input>
                <clipto>
                    <min>-1</min>
                    <max>1</max>
                </clipto>
            </summer>
            <aerosurface_scale name="Rudder Control">
                <input>fcs/yaw-trim-sum</input>
                <range>
                    <min>-0.436</min>
                    <max>0.436</max>
                </range>
                <output>fcs/rudder-pos-rad</output>
            </aerosurface_scale>
        </channel>
        <channel name="Airbrakes">
            <kinematic name="Airbrake Control">
                <input>fcs/speedbrake-cmd-norm</input>
                <traverse>
                    <setting>
                        <position>0</position>
                        <time>0</time>
                    </setting>
                    <setting>
                        <position>1</position>
                        <time>1</time>
                    </setting>
                </traverse>
                <output>fcs/speedbrake-pos-norm</output>
            </kinematic>
        </channel>
    </flight_control>

    <!--
      Aerodynamics, body angle of attack alpha, coefficients on S, c (pitch) and b (roll, yaw);
      rates nondimensional on c/2V (aero/ci2vel) and b/2V (aero/bi2vel).
      Lift slope: wing CL_a,w = 2 pi A / (2 + sqrt(A^2 + 4)) = 5.15 /rad (Helmbold, [Anderson] ch. 5);
      tail CL_a,h = 4.08 /rad (same formula, A_h = 4.5), downwash d(eps)/d(alpha) = 2 CL_a,w / (pi A)
      = 0.33, eta = 0.9: tail share eta (S_h/S) CL_a,h (1 - 0.33) = 0.37; total CL_a = 5.5 /rad.
      CL0 = 0.25: wing incidence 0.5 deg on a NACA 2412-class section (alpha_0L = -2.3 deg),
      CL_a,w x 2.8 deg = 0.25. C_Lmax = 1.35 at 13 deg (low-Reynolds-number section, Re ~ 4e5).
    -->
    <aerodynamics>

        <!-- ground effect, x = h/b with h the AERORP height (aero/h_b-mac-ft):
             induced drag factor phi = (16 x)^2 / (1 + (16 x)^2) ([McCormick] ch. 4);
             lift factor 1 + (1 - phi) CL_a / (pi e A) = 1 + 0.231 (1 - phi): the downwash the image
             vortex removes raises the effective angle of attack -->
        <function name="aero/function/kCDge">
            <description>Induced drag factor in ground effect</description>
            <table>
                <independentVar>aero/h_b-mac-ft</independentVar>
                <tableData>
                    0.00    0.000
                    0.05    0.390
                    0.10    0.719
                    0.15    0.852
                    0.20    0.911
                    0.30    0.958
                    0.50    0.985
                    0.80    0.994
                    1.10    1.000
                </tableData>
            </table>
        </function>
        <function name="aero/function/kCLge">
            <description>Lift factor in ground effect</description>
            <table>
                <independentVar>aero/h_b-mac-ft</independentVar>
                <tableData>
                    0.00    1.231
                    0.05    1.141
                    0.10    1.065
                    0.15    1.034
                    0.20    1.021
                    0.30    1.010
                    0.50    1.003
                    0.80    1.001
                    1.10    1.000
                </tableData>
            </table>
        </function>

        <axis name="LIFT">
            <function name="aero/coefficient/CLalpha">
                <description>Lift due to alpha (CL0 0.25, slope 5.5 /rad, C_Lmax 1.35 at 13 deg)</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>aero/function/kCLge</property>
                    <table>
                        <independentVar>aero/alpha-rad</independentVar>
                        <tableData>
                            -0.30   -0.70
                            -0.20   -0.80
                            -0.10   -0.30
                             0.00    0.25
                             0.10    0.80
                             0.16    1.13
                             0.20    1.30
                             0.23    1.35
                             0.26    1.28
                             0.30    1.05
                             0.40    0.85
                             0.80    0.60
                        </tableData>
                    </table>
                </product>
            </function>
            <function name="aero/coefficient/CLde">
                <description>Lift due to elevator: eta (S_h/S) CL_a,h tau_e = 0.9 x 0.15 x 4.08 x 0.70 (tau_e of a
                    35 % chord elevator, thin-airfoil theory, [Anderson] ch. 4)</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>fcs/elevator-pos-rad</property>
                    <value>0.39</value>
                </product>
            </function>
            <function name="aero/coefficient/CLq">
                <description>Lift due to pitch rate: 2 eta V_h CL_a,h = 2 x 0.9 x 0.5 x 4.08</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>aero/ci2vel</property>
                    <property>velocities/q-aero-rad_sec</property>
                    <value>3.7</value>
                </product>
            </function>
            <function name="aero/coefficient/CLadot">
                <description>Lift due to alpha rate: CL_q x d(eps)/d(alpha) = 3.7 x 0.33</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>aero/ci2vel</property>
                    <property>aero/alphadot-rad_sec</property>
                    <value>1.2</value>
                </product>
            </function>
            <function name="aero/coefficient/CLsb">
                <description>Lift lost behind the airbrakes: about a quarter of the span spoiled, local -0.4</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>fcs/speedbrake-pos-norm</property>
                    <value>-0.10</value>
                </product>
            </function>
        </axis>

        <axis name="DRAG">
            <function name="aero/coefficient/CD0">
                <description>Zero-lift drag of the clean airframe: component build-up, skin friction 0.0055 on
                    S_wet / S = 4.5 ([Raymer] ch. 12) plus 30 % for antennas, payload window and gaps</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <value>0.035</value>
                </product>
            </function>
            <function name="aero/coefficient/CDgear">
                <description>Fixed gear: three wheels and legs, 0.012 m^2 frontal at CD 0.7 ([Hoerner] ch. 13), on S</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <value>0.010</value>
                </product>
            </function>
            <function name="aero/coefficient/CDi">
                <description>Induced drag k CL^2, k = 1 / (pi e A) = 0.042 with e = 1.78 (1 - 0.045 A^0.68) - 0.64
                    = 0.757 ([Raymer] ch. 12, straight wings), reduced in ground effect</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>aero/cl-squared</property>
                    <property>aero/function/kCDge</property>
                    <value>0.042</value>
                </product>
            </function>
            <function name="aero/coefficient/CDstall">
                <description>Separation drag past the stall</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <table>
                        <independentVar>aero/alpha-rad</independentVar>
                        <tableData>
                            -0.30   0.20
                            -0.20   0.00
                             0.23   0.00
                             0.30   0.10
                             0.60   0.40
                             1.57   1.20
                        </tableData>
                    </table>
                </product>
            </function>
            <function name="aero/coefficient/CDsb">
                <description>Airbrakes: two upper-surface plates 0.40 x 0.06 m at 90 deg (0.048 m^2), flat plate
                    CD 1.1 in the boundary layer ([Hoerner] ch. 3): 1.1 x 0.048 / 0.90</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>fcs/speedbrake-pos-norm</property>
                    <value>0.060</value>
                </product>
            </function>
            <function name="aero/coefficient/CDbeta">
                <description>Drag due to sideslip (fuselage and fin at incidence)</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>aero/mag-beta-rad</property>
                    <value>0.10</value>
                </product>
            </function>
        </axis>

        <axis name="SIDE">
            <function name="aero/coefficient/CYb">
                <description>Side force due to beta: fin -eta (S_v/S) CL_a,v = -0.9 x 0.12 x 2.09 (A_v = 1.5),
                    plus -0.07 fuselage</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>aero/beta-rad</property>
                    <value>-0.30</value>
                </product>
            </function>
            <function name="aero/coefficient/CYdr">
                <description>Side force due to rudder: eta (S_v/S) CL_a,v tau_r = 0.9 x 0.12 x 2.09 x 0.55</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>fcs/rudder-pos-rad</property>
                    <value>0.12</value>
                </product>
            </function>
        </axis>

        <axis name="ROLL">
            <function name="aero/coefficient/Clb">
                <description>Dihedral effect of a 3 deg dihedral high wing, a typical small-UAV value</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>aero/beta-rad</property>
                    <value>-0.10</value>
                </product>
            </function>
            <function name="aero/coefficient/Clp">
                <description>Roll damping of an elliptic-loaded wing, -pi A / (4 (A + 4)) (lifting-line theory, [Phillips] ch. 9)</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>aero/bi2vel</property>
                    <property>velocities/p-aero-rad_sec</property>
                    <value>-0.56</value>
                </product>
            </function>
            <function name="aero/coefficient/Clr">
                <description>Roll due to yaw rate, strip theory CL / 4 at the approach CL of 0.72</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>aero/bi2vel</property>
                    <property>velocities/r-aero-rad_sec</property>
                    <value>0.18</value>
                </product>
            </function>
            <function name="aero/coefficient/Clda">
                <description>Roll due to aileron: strip theory 2 CL_a,w tau c (y2^2 - y1^2) / (2 S b) = 0.43 for
                    25 % chord ailerons from 60 to 95 % of the semispan (tau 0.61), times 0.7 for 3-D losses</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>fcs/left-aileron-pos-rad</property>
                    <value>0.30</value>
                </product>
            </function>
            <function name="aero/coefficient/Cldr">
                <description>Roll due to rudder: CY_dr x fin centre height 0.25 m / b</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>fcs/rudder-pos-rad</property>
                    <value>0.010</value>
                </product>
            </function>
        </axis>

        <axis name="PITCH">
            <function name="aero/coefficient/Cm0">
                <description>Pitching moment at zero alpha, set so the aircraft trims at CL 0.5 (28 m/s cruise)
                    with the elevator neutral: -Cm_a x (0.5 - CL0) / CL_a</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/cbarw-ft</property>
                    <value>0.025</value>
                </product>
            </function>
            <function name="aero/coefficient/Cmalpha">
                <description>Static stability: static margin 0.10 c, Cm_a = -0.10 CL_a</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/cbarw-ft</property>
                    <property>aero/alpha-rad</property>
                    <value>-0.55</value>
                </product>
            </function>
            <function name="aero/coefficient/Cmq">
                <description>Pitch damping of the tail: -2 eta V_h CL_a,h l_h / c = -2 x 0.9 x 0.5 x 4.08 x 3.33</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/cbarw-ft</property>
                    <property>aero/ci2vel</property>
                    <property>velocities/q-aero-rad_sec</property>
                    <value>-12.0</value>
                </product>
            </function>
            <function name="aero/coefficient/Cmadot">
                <description>Pitch due to alpha rate: Cm_q x d(eps)/d(alpha) = -12.2 x 0.33</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/cbarw-ft</property>
                    <property>aero/ci2vel</property>
                    <property>aero/alphadot-rad_sec</property>
                    <value>-4.0</value>
                </product>
            </function>
            <function name="aero/coefficient/Cmde">
                <description>Elevator power: -CL_de l_h / c = -0.39 x 3.33</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/cbarw-ft</property>
                    <property>fcs/elevator-pos-rad</property>
                    <value>-1.29</value>
                </product>
            </function>
        </axis>

        <axis name="YAW">
            <function name="aero/coefficient/Cnb">
                <description>Weathercock stability: fin eta V_v CL_a,v = 0.9 x 0.04 x 2.09 = 0.075, less 0.015
                    for the fuselage ahead of the CG</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>aero/beta-rad</property>
                    <value>0.060</value>
                </product>
            </function>
            <function name="aero/coefficient/Cnp">
                <description>Yaw due to roll rate, strip theory -CL / 8 at the approach CL of 0.72</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>aero/bi2vel</property>
                    <property>velocities/p-aero-rad_sec</property>
                    <value>-0.09</value>
                </product>
            </function>
            <function name="aero/coefficient/Cnr">
                <description>Yaw damping: fin -2 eta V_v CL_a,v l_v / b = -0.050, plus -0.01 from the wing</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>aero/bi2vel</property>
                    <property>velocities/r-aero-rad_sec</property>
                    <value>-0.060</value>
                </product>
            </function>
            <function name="aero/coefficient/Cnda">
                <description>Adverse aileron yaw, about -0.1 CL Cl_da at the approach CL</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>fcs/left-aileron-pos-rad</property>
                    <value>-0.02</value>
                </product>
            </function>
            <function name="aero/coefficient/Cndr">
                <description>Rudder power: -eta V_v CL_a,v tau_r = -0.9 x 0.04 x 2.09 x 0.55</description>
                <product>
                    <property>aero/qbar-psf</property>
                    <property>metrics/Sw-sqft</property>
                    <property>metrics/bw-ft</property>
                    <property>fcs/rudder-pos-rad</property>
                    <value>-0.040</value>
                </product>
            </function>
        </axis>
    </aerodynamics>
</fdm_config>
