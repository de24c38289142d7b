<?xml version="1.0" encoding="UTF-8"?>
<!-- Written for the mannhil tests; scripts/build-test-fmu.sh replaces the markers. -->
<fmiModelDescription fmiVersion="3.0" modelName="pendulum" instantiationToken="@GUID@" description="Damped torque-driven pendulum (mannhil test FMU, nonlinear)" generationTool="mannhil scripts/build-test-fmu.sh" variableNamingConvention="flat">
  <@INTERFACE@ modelIdentifier="pendulum" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="e_I" valueReference="1" description="integral of the angle error, rad s" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="theta" valueReference="2" description="angle, rad" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="omega" valueReference="3" description="angular rate, rad/s" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="u" valueReference="10" description="control input" causality="input" variability="continuous" start="0"/>
    <Float64 name="s" valueReference="19" description="command" causality="input" variability="continuous" start="0"/>
    <Float64 name="f" valueReference="20" description="true matched uncertainty" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="g_over_l" valueReference="30" description="g / l, 1/s^2" causality="parameter" variability="fixed" start="9.81"/>
    <Float64 name="damping" valueReference="31" description="damping d, 1/s" causality="parameter" variability="fixed" start="0.5"/>
    <Float64 name="gain" valueReference="32" description="input gain k" causality="parameter" variability="fixed" start="1.0"/>
    <Int32 name="substeps" valueReference="40" description="RK4 sub-steps per communication step" causality="parameter" variability="fixed" start="10"/>
    <Int32 name="fail_at_step" valueReference="41" description="doStep returns Error at this step (-1 never)" causality="parameter" variability="fixed" start="-1"/>
    <Int32 name="warn_at_step" valueReference="42" description="doStep returns Warning at this step (-1 never)" causality="parameter" variability="fixed" start="-1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <Output valueReference="20"/>
    <InitialUnknown valueReference="20"/>
  </ModelStructure>
</fmiModelDescription>
