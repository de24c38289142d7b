<?xml version="1.0" encoding="UTF-8"?>
<!-- Written for the mannhil tests; scripts/build-test-fmu.sh replaces the markers. -->
<fmiModelDescription fmiVersion="3.0" modelName="b747_airframe" instantiationToken="@GUID@" description="Boeing-747 short-period airframe without the integrator, example 1 uncertainty (mannhil test FMU)" generationTool="mannhil scripts/build-test-fmu.sh" variableNamingConvention="flat">
  <@INTERFACE@ modelIdentifier="b747_airframe" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="alpha" valueReference="1" description="angle of attack, rad" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="q" valueReference="2" description="pitch rate, rad/s" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="u" valueReference="10" description="control input" causality="input" variability="continuous" start="0"/>
    <Float64 name="s" valueReference="19" description="command (ignored: the airframe has no integrator)" causality="input" variability="continuous" start="0"/>
    <Float64 name="f" valueReference="20" description="true matched uncertainty" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="C_f0" valueReference="30" description="initial uncertainty coefficient C_f" causality="parameter" variability="fixed" start="0.1"/>
    <Int32 name="substeps" valueReference="40" description="RK4 sub-steps per communication step" causality="parameter" variability="fixed" start="10"/>
    <Int32 name="fail_at_step" valueReference="41" description="doStep returns Error at this step (-1 never)" causality="parameter" variability="fixed" start="-1"/>
    <Int32 name="warn_at_step" valueReference="42" description="doStep returns Warning at this step (-1 never)" causality="parameter" variability="fixed" start="-1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="2"/>
    <Output valueReference="20"/>
    <InitialUnknown valueReference="20"/>
  </ModelStructure>
</fmiModelDescription>
