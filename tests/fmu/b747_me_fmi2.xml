<?xml version="1.0" encoding="UTF-8"?>
<!-- Written for the mannhil tests; scripts/build-test-fmu.sh replaces the markers. Model Exchange only (fmi2_me.c). -->
<fmiModelDescription fmiVersion="2.0" modelName="b747" guid="@GUID@" description="Boeing-747 longitudinal model with example 1 uncertainty, Model Exchange (mannhil test FMU)" generationTool="mannhil scripts/build-test-fmu.sh" variableNamingConvention="structured" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="b747" canNotUseMemoryManagementFunctions="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="e_I" valueReference="1" description="integral of the angle-of-attack error, rad s" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="alpha" valueReference="2" description="angle of attack, rad" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="3" description="pitch rate, rad/s" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(e_I)" valueReference="50" causality="local" variability="continuous"><Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="der(alpha)" valueReference="51" causality="local" variability="continuous"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="der(q)" valueReference="52" causality="local" variability="continuous"><Real derivative="4"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="10" description="control input" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="19" description="command" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="f" valueReference="20" description="true matched uncertainty" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="C_f0" valueReference="30" description="initial uncertainty coefficient C_f" causality="parameter" variability="fixed" initial="exact"><Real start="0.1"/></ScalarVariable>
    <ScalarVariable name="substeps" valueReference="40" description="unused in Model Exchange: the importer integrates" causality="parameter" variability="fixed" initial="exact"><Integer start="10"/></ScalarVariable>
    <ScalarVariable name="fail_at_step" valueReference="41" description="completedIntegratorStep returns Error at this integrator step (-1 never)" causality="parameter" variability="fixed" initial="exact"><Integer start="-1"/></ScalarVariable>
    <ScalarVariable name="warn_at_step" valueReference="42" description="completedIntegratorStep returns Warning at this integrator step (-1 never)" causality="parameter" variability="fixed" initial="exact"><Integer start="-1"/></ScalarVariable>
    <ScalarVariable name="terminate_at_s" valueReference="43" description="the FMU asks to terminate at this time, a time event (-1 never)" causality="parameter" variability="fixed" initial="exact"><Real start="-1"/></ScalarVariable>
    <ScalarVariable name="reset_at_alpha" valueReference="44" description="when alpha rises above this, a state event resets e_I to 0" causality="parameter" variability="fixed" initial="exact"><Real start="1e9"/></ScalarVariable>
    <ScalarVariable name="z_reset" valueReference="60" description="the event indicator reset_at_alpha - alpha" causality="local" variability="continuous"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="10"/>
    </Outputs>
    <Derivatives>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="10"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
