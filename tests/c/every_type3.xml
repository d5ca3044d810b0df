<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EveryType" instantiationToken="{every-type-3}"
    description="Every numeric type, Boolean and Binary, each input fed through to its output (tests/c/every_type3.c)"
    generationTool="the tests of fmu-export" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="EveryType" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.5"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float32 name="Float32_input" valueReference="1" causality="input" start="1.5"/>
    <Float32 name="Float32_output" valueReference="2" causality="output"/>
    <Float64 name="Float64_input" valueReference="3" causality="input" start="2.5"/>
    <Float64 name="Float64_output" valueReference="4" causality="output"/>
    <Int8 name="Int8_input" valueReference="5" causality="input" variability="discrete" start="0"/>
    <Int8 name="Int8_output" valueReference="6" causality="output" variability="discrete"/>
    <UInt8 name="UInt8_input" valueReference="7" causality="input" variability="discrete" start="0"/>
    <UInt8 name="UInt8_output" valueReference="8" causality="output" variability="discrete"/>
    <Int16 name="Int16_input" valueReference="9" causality="input" variability="discrete" start="0"/>
    <Int16 name="Int16_output" valueReference="10" causality="output" variability="discrete"/>
    <UInt16 name="UInt16_input" valueReference="11" causality="input" variability="discrete" start="0"/>
    <UInt16 name="UInt16_output" valueReference="12" causality="output" variability="discrete"/>
    <Int32 name="Int32_input" valueReference="13" causality="input" variability="discrete" start="0"/>
    <Int32 name="Int32_output" valueReference="14" causality="output" variability="discrete"/>
    <UInt32 name="UInt32_input" valueReference="15" causality="input" variability="discrete" start="0"/>
    <UInt32 name="UInt32_output" valueReference="16" causality="output" variability="discrete"/>
    <Int64 name="Int64_input" valueReference="17" causality="input" variability="discrete" start="0"/>
    <Int64 name="Int64_output" valueReference="18" causality="output" variability="discrete"/>
    <UInt64 name="UInt64_input" valueReference="19" causality="input" variability="discrete" start="0"/>
    <UInt64 name="UInt64_output" valueReference="20" causality="output" variability="discrete"/>
    <Boolean name="Boolean_input" valueReference="21" causality="input" variability="discrete" start="true"/>
    <Boolean name="Boolean_output" valueReference="22" causality="output" variability="discrete"/>
    <Binary name="Binary_input" valueReference="23" causality="input" variability="discrete" maxSize="16">
      <Start value="0badcafe"/>
    </Binary>
    <Binary name="Binary_output" valueReference="24" causality="output" variability="discrete" maxSize="16"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="1"/>
    <Output valueReference="4" dependencies="3"/>
    <Output valueReference="6" dependencies="5"/>
    <Output valueReference="8" dependencies="7"/>
    <Output valueReference="10" dependencies="9"/>
    <Output valueReference="12" dependencies="11"/>
    <Output valueReference="14" dependencies="13"/>
    <Output valueReference="16" dependencies="15"/>
    <Output valueReference="18" dependencies="17"/>
    <Output valueReference="20" dependencies="19"/>
    <Output valueReference="22" dependencies="21"/>
    <Output valueReference="24" dependencies="23"/>
  </ModelStructure>
</fmiModelDescription>
