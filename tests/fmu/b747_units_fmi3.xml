<?xml version="1.0" encoding="UTF-8"?>
<!-- The B747 FMI 3.0 description as a modelling tool would export it: units, display units,
     nominal values, type definitions, an alias, an enumeration, integer, string and binary
     parameters, arrays and vendor annotations. Same binary as b747_fmi3.xml; the C code
     ignores the parameters from valueReference 50 on. Written for the mannhil tests. -->
<fmiModelDescription fmiVersion="3.0" modelName="b747" instantiationToken="@GUID@" description="Boeing-747 longitudinal model with example 1 uncertainty, with units (mannhil test FMU)" generationTool="mannhil scripts/build-test-fmu.sh" variableNamingConvention="structured" version="1.0">
  <@INTERFACE@ modelIdentifier="b747" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="false" hasEventMode="false">
    <Annotations><Annotation type="com.example.exporter"><Solver name="rk4"/></Annotation></Annotations>
  </@INTERFACE@>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
    <Unit name="rad.s"><BaseUnit s="1" rad="1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Angle" quantity="Angle" unit="rad" displayUnit="deg" nominal="0.1"/>
    <EnumerationType name="FlightPhase">
      <Item name="Cruise" value="1" description="level flight"/>
      <Item name="Climb" value="2"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories><Category name="logAll" description="every message"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="e_I" valueReference="1" description="integral of the angle-of-attack error" causality="output" variability="continuous" initial="exact" start="0" unit="rad.s" nominal="0.01"/>
    <Float64 name="alpha" valueReference="2" description="angle of attack" causality="output" variability="continuous" initial="exact" start="0" declaredType="Angle" min="-0.5" max="0.5">
      <Annotations><Annotation type="com.example.exporter"><Plot color="red"/></Annotation></Annotations>
      <Alias name="angle_of_attack" description="alpha under its long name" displayUnit="deg"/>
    </Float64>
    <Float64 name="q" valueReference="3" description="pitch rate" causality="output" variability="continuous" initial="exact" start="0" unit="rad/s" displayUnit="deg/s" nominal="0.1"/>
    <Float64 name="u" valueReference="10" description="elevator deflection" causality="input" variability="continuous" start="0" declaredType="Angle"/>
    <Float64 name="s" valueReference="19" description="command" causality="input" variability="continuous" start="0" declaredType="Angle"/>
    <Float64 name="f" valueReference="20" description="true matched uncertainty" causality="output" variability="continuous" initial="calculated" unit="rad/s" relativeQuantity="false"/>
    <Float64 name="C_f0" valueReference="30" description="initial uncertainty coefficient C_f" causality="parameter" variability="fixed" start="0.1" unit="1"/>
    <Int32 name="substeps" valueReference="40" description="RK4 sub-steps per communication step" causality="parameter" variability="fixed" start="10" min="1"/>
    <Int32 name="fail_at_step" valueReference="41" description="doStep returns Error at this step (-1 never)" causality="parameter" variability="fixed" start="-1"/>
    <Int32 name="warn_at_step" valueReference="42" description="doStep returns Warning at this step (-1 never)" causality="parameter" variability="fixed" start="-1"/>
    <Enumeration name="flight_phase" valueReference="50" description="unused by the model" causality="parameter" variability="fixed" declaredType="FlightPhase" start="2"/>
    <Int8 name="trim_notch" valueReference="51" causality="parameter" variability="fixed" start="-3"/>
    <UInt64 name="airframe_serial_number_of_this_aircraft" valueReference="52" causality="parameter" variability="fixed" start="18446744073709551615"/>
    <String name="tail" valueReference="53" causality="parameter" variability="fixed"><Start value="N747MA"/></String>
    <Binary name="calibration" valueReference="54" causality="parameter" variability="fixed" mimeType="application/octet-stream"><Start value="0a1b2c"/></Binary>
    <Float64 name="gains" valueReference="55" causality="parameter" variability="fixed" start="1 2 3" unit="1"><Dimension start="3"/></Float64>
    <UInt64 name="n_table" valueReference="56" causality="structuralParameter" variability="fixed" start="2"/>
    <Float64 name="table" valueReference="57" causality="parameter" variability="tunable" start="0.5 0.25"><Dimension valueReference="56"/></Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <Output valueReference="20"/>
    <InitialUnknown valueReference="20"/>
  </ModelStructure>
  <Annotations>
    <Annotation type="com.example.exporter"><Build date="2026-12-21" host="x"/></Annotation>
  </Annotations>
</fmiModelDescription>
