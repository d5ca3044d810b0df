<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Unruly" instantiationToken="{unruly-3}"
    description="der(x) = -x until the time at, then the fault asked for (tests/c/unruly3.c)">
  <ModelExchange modelIdentifier="Unruly"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.05"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" initial="calculated"/>
    <Float64 name="der(x)" valueReference="2" causality="local" derivative="1"/>
    <Int32 name="fault" valueReference="3" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="at" valueReference="4" causality="parameter" variability="fixed" start="0.5"/>
    <Float64 name="scale" valueReference="5" causality="parameter" variability="fixed" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <ContinuousStateDerivative valueReference="2"/>
    <InitialUnknown valueReference="1" dependencies="5"/>
  </ModelStructure>
</fmiModelDescription>
