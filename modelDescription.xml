<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="CasterWheel"
  guid="{8c3f7a52-1d4e-4b6a-9f20-6e5b3c2a1d07}"
  description="Towed caster wheel with a semi-stationary (stretched-string) tyre whose force and aligning torque have higher-order discontinuities, after the Nonlinear Dynamics paper Nonlinear analysis of a shimmying wheel with contact-force characteristics featuring higher-order discontinuities"
  author="CasterWheel FMU developers"
  copyright="Copyright (c) 2026 The CasterWheel FMU developers"
  license="MIT OR Apache-2.0, at your option: documentation/licenses/LICENSE-MIT and LICENSE-APACHE"
  version="0.1.0"
  generationTool="caster-wheel build.rs"
  variableNamingConvention="flat"
  numberOfEventIndicators="6">

  <ModelExchange
    modelIdentifier="CasterWheel"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <CoSimulation
    modelIdentifier="CasterWheel"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="1"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <UnitDefinitions>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N/rad"><BaseUnit kg="1" m="1" s="-2" rad="-1"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N/m2"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="N/m3"><BaseUnit kg="1" m="-2" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Located switching-surface crossings: time, surface and new tyre region"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Steps that return fmi2Discard (the model left its domain)"/>
    <Category name="logStatusError" description="Calls that return fmi2Error: illegal call sequence, bad value, unknown variable"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal"/>
    <Category name="logStatistics" description="What fmi2Instantiate made of its arguments; the integrator's work at fmi2Terminate: right-hand-side evaluations, steps, events"/>
    <Category name="logAll" description="Every call and its arguments (on only when named: debug logging without names leaves it off)"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="40.0" stepSize="1e-3" tolerance="1e-9"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="m" valueReference="0" causality="parameter" variability="fixed" initial="exact"
      description="Mass of the caster-wheel system (Table 1)">
      <Real unit="kg" min="0" start="5.236"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="J_C" valueReference="1" causality="parameter" variability="fixed" initial="exact"
      description="Moment of inertia about the centre of gravity C (Table 1)">
      <Real unit="kg.m2" min="0" start="0.164"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="k_t" valueReference="2" causality="parameter" variability="fixed" initial="exact"
      description="Torsional stiffness at the king pin (Table 1)">
      <Real unit="N.m/rad" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="d_t" valueReference="3" causality="parameter" variability="fixed" initial="exact"
      description="Torsional damping at the king pin (Table 1)">
      <Real unit="N.m.s/rad" min="0" start="0.61"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="a" valueReference="4" causality="parameter" variability="fixed" initial="exact"
      description="Half-length of the contact patch (Table 1)">
      <Real unit="m" min="0" start="0.04"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="sigma" valueReference="5" causality="parameter" variability="fixed" initial="exact"
      description="Relaxation length of the tyre (Table 1)">
      <Real unit="m" min="0" start="0.12"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="f1" valueReference="6" causality="parameter" variability="fixed" initial="exact"
      description="Linear coefficient of the lateral force characteristic, eq. (5)">
      <Real unit="N/m" min="0" start="1502.64"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="f2" valueReference="7" causality="parameter" variability="fixed" initial="exact"
      description="Quadratic coefficient of the lateral force characteristic, eq. (5)">
      <Real unit="N/m2" min="0" start="4181.35"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="f3" valueReference="8" causality="parameter" variability="fixed" initial="exact"
      description="Cubic coefficient of the lateral force characteristic, eq. (5)">
      <Real unit="N/m3" min="0" start="3878.44"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="m1" valueReference="9" causality="parameter" variability="fixed" initial="exact"
      description="Linear coefficient of the aligning-torque characteristic, eq. (6)">
      <Real unit="N" min="0" start="19.78"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="m2" valueReference="10" causality="parameter" variability="fixed" initial="exact"
      description="Quadratic coefficient of the aligning-torque characteristic, eq. (6)">
      <Real unit="N/m" min="0" start="165.16"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="m3" valueReference="11" causality="parameter" variability="fixed" initial="exact"
      description="Cubic coefficient of the aligning-torque characteristic, eq. (6)">
      <Real unit="N/m2" min="0" start="459.60"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="m4" valueReference="12" causality="parameter" variability="fixed" initial="exact"
      description="Quartic coefficient of the aligning-torque characteristic, eq. (6)">
      <Real unit="N/m3" min="0" start="426.30"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="l" valueReference="13" causality="parameter" variability="fixed" initial="exact"
      description="Caster length, king pin J to the wheel centre (fixed in the paper from section 3 on)">
      <Real unit="m" start="0.069"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="l_C" valueReference="14" causality="parameter" variability="fixed" initial="exact"
      description="Distance from the king pin J to the centre of gravity C (the paper takes C at the wheel centre)">
      <Real unit="m" start="0.069"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="V" valueReference="15" causality="input" variability="continuous"
      description="Velocity of the king pin J along the ground X axis (the paper's towing speed, the bifurcation parameter); the wheel's rolling speed V cos(psi) + V_y sin(psi) must stay positive">
      <Real unit="m/s" start="1.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="psi" valueReference="16" causality="output" variability="continuous" initial="exact"
      description="Yaw angle of the caster from the ground X axis, counter-clockwise seen from above (x forward, y left, z up); state, settable before initialization as initial condition (default 0.01 rad: set 0 to start straight)">
      <Real unit="rad" nominal="0.1" displayUnit="deg" start="0.01"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="Omega" valueReference="17" causality="output" variability="continuous" initial="exact"
      description="Yaw rate d(psi)/dt (state); settable before initialization as initial condition">
      <Real unit="rad/s" nominal="1" start="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="qL" valueReference="18" causality="output" variability="continuous" initial="exact"
      description="Lateral tyre deformation at the leading edge of the contact patch, positive to the left of the wheel plane (along e_n; state, eq. 4); settable before initialization">
      <Real unit="m" nominal="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="F" valueReference="19" causality="output" variability="continuous" initial="calculated"
      description="Lateral tyre force F(qL) on the wheel along its left normal e_n, eq. (5): positive with qL">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="M" valueReference="20" causality="output" variability="continuous" initial="calculated"
      description="Aligning torque M(qL) on the wheel, counter-clockwise, eq. (6): opposite in sign to F (the force acts behind the contact centre)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="alpha" valueReference="21" causality="output" variability="continuous" initial="calculated"
      description="Side slip angle atan(qL/sigma)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="regime" valueReference="22" causality="output" variability="discrete" initial="calculated"
      description="Tyre region of eqs. (5)-(6): -2 sliding (qL &lt; -q_crit), -1 adhesion (-q_crit &lt;= qL &lt; 0), 1 adhesion (0 &lt;= qL &lt; q_crit), 2 sliding (q_crit &lt;= qL)">
      <Integer/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="q_crit" valueReference="23" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Leading-edge deformation at which the whole contact patch slides: f2/(3 f3)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="muFz" valueReference="24" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Saturated lateral force mu*Fz = F(q_crit)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="der(psi)" valueReference="25" causality="local" variability="continuous" initial="calculated"
      description="Time derivative of psi (equals Omega)">
      <Real unit="rad/s" derivative="17"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="der(Omega)" valueReference="26" causality="local" variability="continuous" initial="calculated"
      description="Yaw acceleration from the moment balance, paper eq. (1)">
      <Real unit="rad/s2" derivative="18"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="der(qL)" valueReference="27" causality="local" variability="continuous" initial="calculated"
      description="Rate of the leading-edge tyre deformation, paper eq. (4)">
      <Real unit="m/s" derivative="19"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="V_y" valueReference="28" causality="input" variability="continuous"
      description="Velocity of the king pin J along the ground Y axis (positive to the left of X)">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="a_x" valueReference="29" causality="input" variability="continuous"
      description="Acceleration of the king pin J along the ground X axis">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="a_y" valueReference="30" causality="input" variability="continuous"
      description="Acceleration of the king pin J along the ground Y axis">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="theta" valueReference="31" causality="input" variability="continuous"
      description="Yaw angle of the carrier from X, counter-clockwise (a car's heading phi); the king-pin spring k_t and damper d_t act on the articulation psi - theta">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="theta_dot" valueReference="32" causality="input" variability="continuous"
      description="Yaw rate of the carrier, counter-clockwise">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="F_x" valueReference="33" causality="output" variability="continuous" initial="calculated"
      description="Force of the caster on the carrier at the king pin, along the ground X axis: F e_n - m a_C">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="F_y" valueReference="34" causality="output" variability="continuous" initial="calculated"
      description="Force of the caster on the carrier at the king pin, along the ground Y axis: F e_n - m a_C">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="T_z" valueReference="35" causality="output" variability="continuous" initial="calculated"
      description="Torque of the caster on the carrier about the king pin, counter-clockwise: k_t (psi - theta) + d_t (Omega - theta_dot)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="psi_rel" valueReference="36" causality="output" variability="continuous" initial="calculated"
      description="Articulation: yaw of the caster relative to the carrier, psi - theta, counter-clockwise (behind a car turning left, a trailer's is negative)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="psi_max" valueReference="37" causality="output" variability="discrete" initial="calculated"
      description="Shimmy monitor: the latest maximum of the articulation psi - theta (where Omega - theta_dot turns negative; psi itself on a carrier that does not yaw), located on the integrator's dense output; 0 before the first (t_psi_max then shows the start time)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="t_psi_max" valueReference="38" causality="output" variability="discrete" initial="calculated"
      description="Shimmy monitor: the time of psi_max; the start time before the first maximum (an extremum lies after it)">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="psi_min" valueReference="39" causality="output" variability="discrete" initial="calculated"
      description="Shimmy monitor: the latest minimum of psi - theta (where Omega - theta_dot turns positive); 0 before the first (t_psi_min then shows the start time)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="t_psi_min" valueReference="40" causality="output" variability="discrete" initial="calculated"
      description="Shimmy monitor: the time of psi_min; the start time before the first minimum (an extremum lies after it)">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="shimmy_amplitude" valueReference="41" causality="output" variability="discrete" initial="calculated"
      description="Shimmy monitor: max |psi - theta| over the last complete period, between the last two upward crossings of qL = 0; 0 before the first period completes (shimmy_periods = 0)">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="shimmy_period" valueReference="42" causality="output" variability="discrete" initial="calculated"
      description="Shimmy monitor: the time between the last two upward crossings of qL = 0; 0 before the first period completes (shimmy_periods = 0)">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="shimmy_growth" valueReference="43" causality="output" variability="discrete" initial="calculated"
      description="Shimmy monitor: shimmy_amplitude over the period before's, minus 1; 0 before the second period completes (shimmy_periods &lt; 2)">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="shimmy_periods" valueReference="44" causality="output" variability="discrete" initial="calculated"
      description="Shimmy monitor: the number of complete periods (upward crossings of qL = 0 after the first); the other monitors are defined from 1 (growth from 2)">
      <Integer/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="C_alpha" valueReference="45" causality="parameter" variability="fixed" initial="exact"
      description="Cornering stiffness C of the brush model, dF/dalpha at alpha = 0; used where tyre_input = 1 (f1 = C/sigma ...: docs/model.md, The brush parameterisation)">
      <Real unit="N/rad" min="0" start="180.3"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="F_slide" valueReference="46" causality="parameter" variability="fixed" initial="exact"
      description="Sliding force mu*Fz of the brush model, the lateral force when the whole patch slides; used where tyre_input = 1">
      <Real unit="N" min="0" start="180.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="tyre_input" valueReference="47" causality="parameter" variability="fixed" initial="exact"
      description="How the tyre is given: 0 by the coefficients f1-f3, m1-m4 of eqs. (5)-(6); 1 by the brush model's C_alpha, F_slide, a and sigma (which then replace f1-m4); 2 the brush tyre with contact memory, a rigid carcass whose patch sticks and slides (C_alpha, F_slide, a, patch_cells; sigma and qL unused; Co-Simulation only: docs/memory.md)">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="V_hopf_lower" valueReference="48" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Towing speed at which straight running loses stability as V grows (a Hopf bifurcation: shimmy sets in), from the linearisation; 0 where there is none">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="V_hopf_upper" valueReference="49" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Towing speed at which straight running regains stability as V grows (the shimmy band's end), from the linearisation; 0 where there is none">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="loads_a_x" valueReference="50" causality="output" variability="continuous" initial="calculated"
      description="The carrier's acceleration along X the loads F_x, F_y are computed with (the input a_x as it is): with dFx_da_x ... dFy_da_y the loads' linear model in the king pin's acceleration, for a carrier that solves the hitch's loop inside its own step (a car's hitch_loads = 1)">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="loads_a_y" valueReference="51" causality="output" variability="continuous" initial="calculated"
      description="The carrier's acceleration along Y the loads F_x, F_y are computed with (the input a_y as it is); see loads_a_x">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="dFx_da_x" valueReference="52" causality="output" variability="continuous" initial="calculated"
      description="dF_x/da_x at the present state: minus the caster's effective mass at the king pin, -m (1 - kappa sin^2 psi), kappa = m l_C^2 / (J_C + m l_C^2) (docs/coupling.md)">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="dFx_da_y" valueReference="53" causality="output" variability="continuous" initial="calculated"
      description="dF_x/da_y: -m kappa sin psi cos psi">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="dFy_da_x" valueReference="54" causality="output" variability="continuous" initial="calculated"
      description="dF_y/da_x: -m kappa sin psi cos psi">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="dFy_da_y" valueReference="55" causality="output" variability="continuous" initial="calculated"
      description="dF_y/da_y: -m (1 - kappa cos^2 psi)">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="patch_cells" valueReference="56" causality="parameter" variability="fixed" initial="exact"
      description="The memory tyre's resolution (tyre_input = 2): cells along the contact patch, a bristle laid every 2a/patch_cells of rolling; the cost per simulated second grows as its square (docs/memory.md, Resolution)">
      <Integer min="2" max="2000" start="40"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="sliding_fraction" valueReference="57" causality="output" variability="continuous" initial="calculated"
      description="The part of the contact patch's length that slides: with tyre_input = 2 the patch's own; with 0 and 1 that of the steady brush patch at the slip qL/sigma, min(|qL|/q_crit, 1)">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="F_z" valueReference="58" causality="input" variability="continuous"
      description="Vertical load on the wheel: with tyre_input = 1 and 2 the brush parameters C_alpha, F_slide, a and sigma, given at F_z0, follow it by the load law (docs/load.md; with tyre_input = 2 the contact patch is reloaded at each new load: its tips kept on the ground, its length and limit the new load's); in Co-Simulation with tyre_input = 0 and 1 an input derivative ramps the load inside the step, the surfaces |qL| = q_crit moving with it; below 0.001 F_z0 the wheel is lifted: F = M = 0 and qL held, with any tyre_input">
      <Real unit="N" start="180.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="F_z0" valueReference="59" causality="parameter" variability="fixed" initial="exact"
      description="Nominal load of the load law: the load at which C_alpha, F_slide, a and sigma are given (mu = F_slide/F_z0); the default 180 N makes mu = 1">
      <Real unit="N" min="0" start="180.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="p_Ky2" valueReference="60" causality="parameter" variability="fixed" initial="exact"
      description="The load law's Magic Formula p_Ky2: the load of the greatest cornering stiffness, in nominal loads F_z0 (docs/load.md)">
      <Real unit="1" min="0" start="1.7"/>
    </ScalarVariable>
    <ScalarVariable name="own_loads" valueReference="61" causality="parameter" variability="fixed" initial="exact"
      description="The trailer's own loads: 0 the tyre at the input F_z; 1 at the axle load of the caster's quasi-static pitch about the king pin, m (g l_C + a_t (h_C - h_H)) / l with a_t the centre of gravity's acceleration along the heading, taken at each communication point and held over the step (Co-Simulation with tyre_input 0 or 1; the input F_z is not read: docs/load.md)">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="h_C" valueReference="62" causality="parameter" variability="fixed" initial="exact"
      description="Height of the centre of gravity C above the ground, for own_loads = 1">
      <Real unit="m" min="0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="h_H" valueReference="63" causality="parameter" variability="fixed" initial="exact"
      description="Height of the king pin's hitch point J above the ground, for own_loads = 1">
      <Real unit="m" min="0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="64" causality="parameter" variability="fixed" initial="exact"
      description="Gravity, for own_loads = 1">
      <Real unit="m/s2" min="0" start="9.80665"/>
    </ScalarVariable>
    <ScalarVariable name="F_hz" valueReference="65" causality="output" variability="continuous" initial="calculated"
      description="With own_loads = 1 the caster's vertical load on the carrier at J, downwards: m g less the axle load (the nose load a car's hitch carries); 0 with own_loads = 0">
      <Real unit="N"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="17" dependencies="17"/>
      <Unknown index="18" dependencies="18"/>
      <Unknown index="19" dependencies="19"/>
      <Unknown index="20" dependencies="19 59"/>
      <Unknown index="21" dependencies="19 59"/>
      <Unknown index="22" dependencies="19 59"/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="34" dependencies="17 18 19 30 31 32 33 59"/>
      <Unknown index="35" dependencies="17 18 19 30 31 32 33 59"/>
      <Unknown index="36" dependencies="17 18 32 33"/>
      <Unknown index="37" dependencies="17 32"/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="51" dependencies="30"/>
      <Unknown index="52" dependencies="31"/>
      <Unknown index="53" dependencies="17"/>
      <Unknown index="54" dependencies="17"/>
      <Unknown index="55" dependencies="17"/>
      <Unknown index="56" dependencies="17"/>
      <Unknown index="58" dependencies="19 59"/>
      <Unknown index="66" dependencies="17 18 30 31"/>
    </Outputs>
    <Derivatives>
      <Unknown index="26" dependencies="18"/>
      <Unknown index="27" dependencies="17 18 19 30 31 32 33 59"/>
      <Unknown index="28" dependencies="16 17 18 19 29 59"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="20" dependencies="6 7 8 9 19 46 47 48 59 60 61"/>
      <Unknown index="21" dependencies="5 6 8 9 10 11 12 13 19 46 47 48 59 60 61"/>
      <Unknown index="22" dependencies="6 19 48 59 60 61"/>
      <Unknown index="23" dependencies="6 8 9 19 46 47 48 59 60"/>
      <Unknown index="24" dependencies="6 8 9 46 47 48"/>
      <Unknown index="25" dependencies="7 8 9 47 48"/>
      <Unknown index="26" dependencies="18"/>
      <Unknown index="27" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 17 18 19 30 31 32 33 46 47 48 59 60 61"/>
      <Unknown index="28" dependencies="5 6 14 16 17 18 19 29 48 59 60 61"/>
      <Unknown index="34" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 17 18 19 30 31 32 33 46 47 48 59 60 61"/>
      <Unknown index="35" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 17 18 19 30 31 32 33 46 47 48 59 60 61"/>
      <Unknown index="36" dependencies="3 4 17 18 32 33"/>
      <Unknown index="37" dependencies="17 32"/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="49" dependencies="1 2 3 4 5 6 7 10 14 15 46 48"/>
      <Unknown index="50" dependencies="1 2 3 4 5 6 7 10 14 15 46 48"/>
      <Unknown index="51" dependencies="30"/>
      <Unknown index="52" dependencies="31"/>
      <Unknown index="53" dependencies="1 2 15 17"/>
      <Unknown index="54" dependencies="1 2 15 17"/>
      <Unknown index="55" dependencies="1 2 15 17"/>
      <Unknown index="56" dependencies="1 2 15 17"/>
      <Unknown index="58" dependencies="6 8 9 19 46 47 48 59 60"/>
      <Unknown index="66" dependencies="1 14 15 17 18 30 31 62 63 64 65"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
