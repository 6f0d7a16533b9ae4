<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Trolley"
  guid="{7d4e2a91-5b3c-4f80-9e16-2a8c4b6d0f31}"
  description="A trolley pinned at the drawbar eye H, which a tug moves straight or into a turn; one degree of freedom, its yaw, with a fixed axle; it carries two swivel casters, whose loads at their king pins are its inputs and to which it gives their pins' motion"
  author="CasterWheel FMU developers"
  copyright="Copyright (c) 2026 The CasterWheel FMU developers"
  license="MIT OR Apache-2.0, at your option: documentation/licenses/LICENSE-MIT and LICENSE-APACHE"
  version="0.1.0"
  generationTool="trolley build.rs"
  variableNamingConvention="flat">

  <CoSimulation
    modelIdentifier="Trolley"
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
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="1/m"><BaseUnit m="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Events (the trolley has none)"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Steps that return fmi2Discard"/>
    <Category name="logStatusError" description="Calls that return fmi2Error: illegal call sequence, bad value, unknown variable"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal"/>
    <Category name="logStatistics" description="What fmi2Instantiate made of its arguments; the work at fmi2Terminate"/>
    <Category name="logAll" description="Every call and its arguments (on only when named: debug logging without names leaves it off)"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="1e-3" tolerance="1e-9"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="m_b" valueReference="0" causality="parameter" variability="fixed" initial="exact"
      description="Mass of the trolley">
      <Real unit="kg" min="0" start="100"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="b" valueReference="1" causality="parameter" variability="fixed" initial="exact"
      description="Distance of the trolley's centre of mass behind the drawbar eye H, on its axis">
      <Real unit="m" start="1.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="I_b" valueReference="2" causality="parameter" variability="fixed" initial="exact"
      description="Moment of inertia of the trolley about its centre of mass">
      <Real unit="kg.m2" min="0" start="30"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="c" valueReference="3" causality="parameter" variability="fixed" initial="exact"
      description="Distance of the fixed axle behind H">
      <Real unit="m" start="0.8"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="C_a" valueReference="4" causality="parameter" variability="fixed" initial="exact"
      description="Cornering stiffness of the axle: its lateral force is -C_a times the axle centre's lateral over forward velocity in trolley axes">
      <Real unit="N" min="0" start="20000"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="d" valueReference="5" causality="parameter" variability="fixed" initial="exact"
      description="Distance of the casters' king pins behind H">
      <Real unit="m" start="1.6"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="w" valueReference="6" causality="parameter" variability="fixed" initial="exact"
      description="Lateral offset of each king pin: caster 1 at +w (left), caster 2 at -w">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="speed" valueReference="7" causality="parameter" variability="fixed" initial="exact"
      description="Speed of the tug, which moves H along its path">
      <Real unit="m/s" start="1.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="turn_curvature" valueReference="8" causality="parameter" variability="fixed" initial="exact"
      description="Curvature 1/R of the turn the tug enters (0: straight along X; positive: to the left)">
      <Real unit="1/m" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="turn_start" valueReference="9" causality="parameter" variability="fixed" initial="exact"
      description="When the tug starts to turn">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="turn_ramp" valueReference="10" causality="parameter" variability="fixed" initial="exact"
      description="How long the path's yaw rate takes to ramp from 0 to V/R (smootherstep)">
      <Real unit="s" min="0" start="1.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="F_x_1" valueReference="11" causality="input" variability="continuous"
      description="Force of caster 1 on the trolley at its king pin, along X">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="F_y_1" valueReference="12" causality="input" variability="continuous"
      description="Force of caster 1 on the trolley at its king pin, along Y">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="T_z_1" valueReference="13" causality="input" variability="continuous"
      description="Torque of caster 1 on the trolley about its king pin">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="F_x_2" valueReference="14" causality="input" variability="continuous"
      description="Force of caster 2 on the trolley at its king pin, along X">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="F_y_2" valueReference="15" causality="input" variability="continuous"
      description="Force of caster 2 on the trolley at its king pin, along Y">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="T_z_2" valueReference="16" causality="input" variability="continuous"
      description="Torque of caster 2 on the trolley about its king pin">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="theta" valueReference="17" causality="output" variability="continuous" initial="exact"
      description="Yaw of the trolley; settable before initialization as initial condition">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="theta_dot" valueReference="18" causality="output" variability="continuous" initial="exact"
      description="Yaw rate of the trolley; settable before initialization as initial condition">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="V_1" valueReference="19" causality="output" variability="continuous" initial="calculated"
      description="Velocity of king pin 1 along X (caster 1's input V)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="V_y_1" valueReference="20" causality="output" variability="continuous" initial="calculated"
      description="Velocity of king pin 1 along Y">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="a_x_1" valueReference="21" causality="output" variability="continuous" initial="calculated"
      description="Acceleration of king pin 1 along X, fed directly through from the loads">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="a_y_1" valueReference="22" causality="output" variability="continuous" initial="calculated"
      description="Acceleration of king pin 1 along Y, fed directly through from the loads">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="theta_1" valueReference="23" causality="output" variability="continuous" initial="calculated"
      description="Yaw of the trolley, for caster 1's input theta">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="theta_dot_1" valueReference="24" causality="output" variability="continuous" initial="calculated"
      description="Yaw rate of the trolley, for caster 1's input theta_dot">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="V_2" valueReference="25" causality="output" variability="continuous" initial="calculated"
      description="Velocity of king pin 2 along X (caster 2's input V)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="V_y_2" valueReference="26" causality="output" variability="continuous" initial="calculated"
      description="Velocity of king pin 2 along Y">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="a_x_2" valueReference="27" causality="output" variability="continuous" initial="calculated"
      description="Acceleration of king pin 2 along X, fed directly through from the loads">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="a_y_2" valueReference="28" causality="output" variability="continuous" initial="calculated"
      description="Acceleration of king pin 2 along Y, fed directly through from the loads">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="theta_2" valueReference="29" causality="output" variability="continuous" initial="calculated"
      description="Yaw of the trolley, for caster 2's input theta">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="theta_dot_2" valueReference="30" causality="output" variability="continuous" initial="calculated"
      description="Yaw rate of the trolley, for caster 2's input theta_dot">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="F_a" valueReference="31" causality="output" variability="continuous" initial="calculated"
      description="Lateral force of the axle on the trolley, along its lateral axis">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="x_H" valueReference="32" causality="output" variability="continuous" initial="calculated"
      description="Position of the drawbar eye H along X">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="y_H" valueReference="33" causality="output" variability="continuous" initial="calculated"
      description="Position of the drawbar eye H along Y">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies="12 13 14 15 16 17"/>
      <Unknown index="23" dependencies="12 13 14 15 16 17"/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies="12 13 14 15 16 17"/>
      <Unknown index="29" dependencies="12 13 14 15 16 17"/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="20" dependencies="6 7 8 9 10 11 18 19"/>
      <Unknown index="21" dependencies="6 7 8 9 10 11 18 19"/>
      <Unknown index="22" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19"/>
      <Unknown index="23" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19"/>
      <Unknown index="24" dependencies="18"/>
      <Unknown index="25" dependencies="19"/>
      <Unknown index="26" dependencies="6 7 8 9 10 11 18 19"/>
      <Unknown index="27" dependencies="6 7 8 9 10 11 18 19"/>
      <Unknown index="28" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19"/>
      <Unknown index="29" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19"/>
      <Unknown index="30" dependencies="18"/>
      <Unknown index="31" dependencies="19"/>
      <Unknown index="32" dependencies="4 5 8 9 10 11 18 19"/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
