<?xml version="1.0" encoding="UTF-8"?>
<!-- Written for the mannhil tests; scripts/build-test-fmu.sh replaces the markers. Model Exchange only (fmi3_me.c). -->
<fmiModelDescription fmiVersion="3.0" modelName="b747" instantiationToken="@GUID@" description="Boeing-747 longitudinal model with example 1 uncertainty, Model Exchange (mannhil test FMU)" generationTool="mannhil scripts/build-test-fmu.sh" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="b747"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="e_I" valueReference="1" description="integral of the angle-of-attack error, rad s" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="alpha" valueReference="2" description="angle of attack, rad" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="q" valueReference="3" description="pitch rate, rad/s" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="der(e_I)" valueReference="50" causality="local" variability="continuous" derivative="1"/>
    <Float64 name="der(alpha)" valueReference="51" causality="local" variability="continuous" derivative="2"/>
    <Float64 name="der(q)" valueReference="52" causality="local" variability="continuous" derivative="3"/>
    <Float64 name="u" valueReference="10" description="control input" causality="input" variability="continuous" start="0"/>
    <Float64 name="s" valueReference="19" description="command" causality="input" variability="continuous" start="0"/>
    <Float64 name="f" valueReference="20" description="true matched uncertainty" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="C_f0" valueReference="30" description="initial uncertainty coefficient C_f" causality="parameter" variability="fixed" start="0.1"/>
    <Int32 name="substeps" valueReference="40" description="unused in Model Exchange: the importer integrates" causality="parameter" variability="fixed" start="10"/>
    <Int32 name="fail_at_step" valueReference="41" description="completedIntegratorStep returns Error at this integrator step (-1 never)" causality="parameter" variability="fixed" start="-1"/>
    <Int32 name="warn_at_step" valueReference="42" description="completedIntegratorStep returns Warning at this integrator step (-1 never)" causality="parameter" variability="fixed" start="-1"/>
    <Float64 name="terminate_at_s" valueReference="43" description="the FMU asks to terminate at this time, a time event (-1 never)" causality="parameter" variability="fixed" start="-1"/>
    <Float64 name="reset_at_alpha" valueReference="44" description="when alpha rises above this, a state event resets e_I to 0" causality="parameter" variability="fixed" start="1e9"/>
    <Float64 name="z_reset" valueReference="60" description="the event indicator reset_at_alpha - alpha" causality="local" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <Output valueReference="20"/>
    <ContinuousStateDerivative valueReference="50"/>
    <ContinuousStateDerivative valueReference="51"/>
    <ContinuousStateDerivative valueReference="52"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="50"/>
    <InitialUnknown valueReference="51"/>
    <InitialUnknown valueReference="52"/>
    <EventIndicator valueReference="60"/>
  </ModelStructure>
</fmiModelDescription>
