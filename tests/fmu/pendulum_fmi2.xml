<?xml version="1.0" encoding="UTF-8"?>
<!-- Written for the mannhil tests; scripts/build-test-fmu.sh replaces the markers. -->
<fmiModelDescription fmiVersion="2.0" modelName="pendulum" guid="@GUID@" description="Damped torque-driven pendulum (mannhil test FMU, nonlinear)" generationTool="mannhil scripts/build-test-fmu.sh" variableNamingConvention="flat" numberOfEventIndicators="0">
  <@INTERFACE@ modelIdentifier="pendulum" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="e_I" valueReference="1" description="integral of the angle error, rad s" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="theta" valueReference="2" description="angle, rad" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="omega" valueReference="3" description="angular rate, rad/s" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="10" description="control input" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="19" description="command" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="f" valueReference="20" description="true matched uncertainty" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="g_over_l" valueReference="30" description="g / l, 1/s^2" causality="parameter" variability="fixed" initial="exact"><Real start="9.81"/></ScalarVariable>
    <ScalarVariable name="damping" valueReference="31" description="damping d, 1/s" causality="parameter" variability="fixed" initial="exact"><Real start="0.5"/></ScalarVariable>
    <ScalarVariable name="gain" valueReference="32" description="input gain k" causality="parameter" variability="fixed" initial="exact"><Real start="1.0"/></ScalarVariable>
    <ScalarVariable name="substeps" valueReference="40" description="RK4 sub-steps per communication step" causality="parameter" variability="fixed" initial="exact"><Integer start="10"/></ScalarVariable>
    <ScalarVariable name="fail_at_step" valueReference="41" description="doStep returns Error at this step (-1 never)" causality="parameter" variability="fixed" initial="exact"><Integer start="-1"/></ScalarVariable>
    <ScalarVariable name="warn_at_step" valueReference="42" description="doStep returns Warning at this step (-1 never)" causality="parameter" variability="fixed" initial="exact"><Integer start="-1"/></ScalarVariable>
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
