<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Partitions" instantiationToken="{partitions-3}"
    description="Model partitions of a constant, a fixed and a countdown clock, and an output clock (tests/c/scheduled3.c)">
  <ScheduledExecution modelIdentifier="Partitions"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Clock name="fast" valueReference="1" causality="input" intervalVariability="constant" intervalDecimal="0.1" shiftDecimal="0.05" priority="0"/>
    <Clock name="slow" valueReference="2" causality="input" intervalVariability="fixed" priority="1"/>
    <Clock name="later" valueReference="3" causality="input" intervalVariability="countdown" priority="2" clocks="1"/>
    <Clock name="done" valueReference="4" causality="output" intervalVariability="triggered" clocks="3"/>
    <Clock name="never" valueReference="5" causality="input" intervalVariability="triggered" priority="3"/>
    <Int32 name="fast_ticks" valueReference="10" causality="output" variability="discrete" clocks="1"/>
    <Int32 name="slow_ticks" valueReference="11" causality="output" variability="discrete" clocks="2"/>
    <Int32 name="later_ticks" valueReference="12" causality="output" variability="discrete" clocks="3"/>
    <Int32 name="fast_seen" valueReference="13" causality="output" variability="discrete" clocks="2"/>
    <Float64 name="u" valueReference="14" causality="input" variability="discrete" start="0"/>
    <Float64 name="sum" valueReference="15" causality="output" variability="discrete" clocks="1"/>
    <Float64 name="at" valueReference="16" causality="output" variability="discrete"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4"/>
    <Output valueReference="10"/>
    <Output valueReference="11"/>
    <Output valueReference="12"/>
    <Output valueReference="13"/>
    <Output valueReference="15"/>
    <Output valueReference="16"/>
  </ModelStructure>
</fmiModelDescription>
