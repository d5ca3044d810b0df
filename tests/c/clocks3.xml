<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Ticker" instantiationToken="{clocks-3}"
    description="A periodic input clock counted, and an output clock at every third of its ticks, in Model Exchange and in Co-Simulation with Event Mode (tests/c/clocks3.c)">
  <ModelExchange modelIdentifier="Ticker"/>
  <CoSimulation modelIdentifier="Ticker" canHandleVariableCommunicationStepSize="true" hasEventMode="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Clock name="tick" valueReference="1" causality="input" intervalVariability="tunable"/>
    <Float64 name="period" valueReference="2" causality="parameter" variability="tunable" start="0.1"/>
    <Float64 name="offset" valueReference="3" causality="parameter" variability="fixed" start="0.05"/>
    <Int32 name="count" valueReference="4" causality="output" variability="discrete" clocks="1" initial="exact" start="0"/>
    <Int32 name="every" valueReference="5" causality="parameter" variability="fixed" start="3"/>
    <Clock name="third" valueReference="6" causality="output" intervalVariability="triggered"/>
    <Int32 name="thirds" valueReference="7" causality="output" variability="discrete" clocks="6" initial="exact" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="6"/>
    <Output valueReference="4"/>
    <Output valueReference="7"/>
    <InitialUnknown valueReference="6"/>
  </ModelStructure>
</fmiModelDescription>
