<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Strut"
  guid="{3b1f6e0a-9c2d-4e7b-8a55-1d2c3e4f5a60}"
  description="Laterally flexible mount of a king pin: m_s y'' + c_s y' + k_s y = F_y, exact within each communication step (the force held, or ramping with its input derivative)"
  author="CasterWheel FMU developers"
  copyright="Copyright (c) 2026 The CasterWheel FMU developers"
  license="MIT OR Apache-2.0, at your option: documentation/licenses/LICENSE-MIT and LICENSE-APACHE"
  version="0.1.0"
  generationTool="strut build.rs"
  variableNamingConvention="flat">

  <CoSimulation
    modelIdentifier="Strut"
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
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Events (the strut has none)"/>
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
    <ScalarVariable name="m_s" valueReference="0" causality="parameter" variability="fixed" initial="exact"
      description="Mass of the strut's moving part">
      <Real unit="kg" min="0" start="50"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="k_s" valueReference="1" causality="parameter" variability="fixed" initial="exact"
      description="Lateral stiffness of the strut">
      <Real unit="N/m" min="0" start="20000"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="c_s" valueReference="2" causality="parameter" variability="fixed" initial="exact"
      description="Lateral damping of the strut">
      <Real unit="N.s/m" min="0" start="30"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="speed" valueReference="3" causality="parameter" variability="fixed" initial="exact"
      description="Towing speed of the strut along X, passed on as the output V">
      <Real unit="m/s" start="1.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="F_y" valueReference="4" causality="input" variability="continuous"
      description="Lateral force on the strut (the caster's load on the king pin)">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="y" valueReference="5" causality="output" variability="continuous" initial="exact"
      description="Lateral displacement of the king pin; settable before initialization as initial condition">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="V_y" valueReference="6" causality="output" variability="continuous" initial="exact"
      description="Lateral velocity y'; settable before initialization as initial condition">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="a_y" valueReference="7" causality="output" variability="continuous" initial="calculated"
      description="Lateral acceleration y'' = (F_y - c_s y' - k_s y)/m_s, fed directly through from F_y">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="V" valueReference="8" causality="output" variability="continuous" initial="calculated"
      description="Towing speed along X (the parameter speed)">
      <Real unit="m/s"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies="5"/>
      <Unknown index="9" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8" dependencies="1 2 3 5 6 7"/>
      <Unknown index="9" dependencies="4"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
