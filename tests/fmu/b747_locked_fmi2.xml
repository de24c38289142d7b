<?xml version="1.0" encoding="UTF-8"?>
<!-- Written for the mannhil tests: the b747 built with the LOCKED_STATES define, whose states refuse being set (initial="calculated", no start); scripts/build-test-fmu.sh replaces the markers. -->
<fmiModelDescription fmiVersion="2.0" modelName="b747" guid="@GUID@" description="Boeing-747 longitudinal model with example 1 uncertainty (mannhil test FMU)" generationTool="mannhil scripts/build-test-fmu.sh" variableNamingConvention="flat" numberOfEventIndicators="0">
  <@INTERFACE@ modelIdentifier="b747" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="e_I" valueReference="1" description="integral of the angle-of-attack error, rad s" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="alpha" valueReference="2" description="angle of attack, rad" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="q" valueReference="3" description="pitch rate, rad/s" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="u" valueReference="10" description="control input" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="19" description="command" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="f" valueReference="20" description="true matched uncertainty" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="C_f0" valueReference="30" description="initial uncertainty coefficient C_f" causality="parameter" variability="fixed" initial="exact"><Real start="0.1"/></ScalarVariable>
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
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="7"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
