<?xml version="1.0" encoding="UTF-8"?>
<!-- The B747 FMI 2.0 description as a modelling tool would export it: units, display units,
     nominal values, type definitions, an alias, an enumeration and a string parameter, vendor
     annotations. Same binary as b747_fmi2.xml; the C code ignores valueReference 50 on.
     Written for the mannhil tests. -->
<fmiModelDescription fmiVersion="2.0" modelName="b747" guid="@GUID@" description="Boeing-747 longitudinal model with example 1 uncertainty, with units (mannhil test FMU)" generationTool="mannhil scripts/build-test-fmu.sh" variableNamingConvention="structured" numberOfEventIndicators="0">
  <@INTERFACE@ modelIdentifier="b747" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad" displayUnit="deg" nominal="0.1"/></SimpleType>
    <SimpleType name="FlightPhase">
      <Enumeration><Item name="Cruise" value="1"/><Item name="Climb" value="2"/></Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <VendorAnnotations>
    <Tool name="com.example.exporter"><Build date="2026-12-21"/></Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real unit="s"/></ScalarVariable>
    <ScalarVariable name="e_I" valueReference="1" description="integral of the angle-of-attack error, rad s" causality="output" variability="continuous" initial="exact"><Real start="0" nominal="0.01"/></ScalarVariable>
    <ScalarVariable name="alpha" valueReference="2" description="angle of attack" causality="output" variability="continuous" initial="exact"><Real declaredType="Angle" start="0" min="-0.5" max="0.5"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="3" description="pitch rate" causality="output" variability="continuous" initial="exact"><Real start="0" unit="rad/s" displayUnit="deg/s" nominal="0.1"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="10" description="elevator deflection" causality="input" variability="continuous"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="19" description="command" causality="input" variability="continuous"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <ScalarVariable name="f" valueReference="20" description="true matched uncertainty" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" relativeQuantity="false"/></ScalarVariable>
    <ScalarVariable name="C_f0" valueReference="30" description="initial uncertainty coefficient C_f" causality="parameter" variability="fixed" initial="exact"><Real start="0.1"/></ScalarVariable>
    <ScalarVariable name="substeps" valueReference="40" description="RK4 sub-steps per communication step" causality="parameter" variability="fixed" initial="exact"><Integer start="10" min="1"/></ScalarVariable>
    <ScalarVariable name="fail_at_step" valueReference="41" description="doStep returns Error at this step (-1 never)" causality="parameter" variability="fixed" initial="exact"><Integer start="-1"/></ScalarVariable>
    <ScalarVariable name="warn_at_step" valueReference="42" description="doStep returns Warning at this step (-1 never)" causality="parameter" variability="fixed" initial="exact"><Integer start="-1"/></ScalarVariable>
    <ScalarVariable name="flight_phase" valueReference="50" description="unused by the model" causality="parameter" variability="fixed" initial="exact"><Enumeration declaredType="FlightPhase" start="2"/></ScalarVariable>
    <ScalarVariable name="tail" valueReference="53" causality="parameter" variability="fixed" initial="exact"><String start="N747MA"/></ScalarVariable>
    <ScalarVariable name="angle_of_attack" valueReference="2" description="alpha under its long name" causality="local" variability="continuous"><Real declaredType="Angle" displayUnit="deg"/><Annotations><Tool name="com.example.exporter"><Plot color="red"/></Tool></Annotations></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="7"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
