<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Sized" instantiationToken="{sized-3}"
    description="y[i] = i t and dot = the sum of i u[i] for i = 1 to n, n a structural parameter (tests/c/sized3.c)">
  <CoSimulation modelIdentifier="Sized" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.25"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="3" min="1" max="8"/>
    <Float64 name="y" valueReference="2" causality="output" variability="continuous">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="u" valueReference="3" causality="input" variability="continuous" start="0 0 0">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="dot" valueReference="4" causality="output" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="4"/>
  </ModelStructure>
</fmiModelDescription>
