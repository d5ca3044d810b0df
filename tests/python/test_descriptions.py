"""model-description on descriptions this project did not write: an FMI 3.0 description with every
variable type of the standard (Float32 to UInt64, Binary, Clock, arrays of fixed and structural
sizes, aliases, type definitions of each kind) and an FMI 2.0 one with every type (Enumeration with
its TypeDefinitions, aliases, display units, vendor annotations), each written here after the
Reference FMUs' Feedthrough, Clocks, StateSpace and BouncingBall. Each is first checked to be
valid by fmpy against the standard's schema; model-description reads it and writes it back (its
example round_trip), and fmpy finds the result valid and the same in every attribute it reads.
(fmpy 0.3.32 refuses a BinaryType with mimeType or maxSize, which the schema allows: the Binary
variable carries them here, and model-description's unit tests the type's.)"""
import pathlib
import subprocess

import attrs
import pytest
from fmpy import read_model_description

from author import ROOT

FMI3 = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EveryType" instantiationToken="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
    description="every FMI 3.0 variable type" generationTool="a test of fmu-export" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="EveryType" canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <CoSimulation modelIdentifier="EveryType" canHandleVariableCommunicationStepSize="true" hasEventMode="true"
      canReturnEarlyAfterIntermediateUpdate="true" providesIntermediateUpdate="true"/>
  <ScheduledExecution modelIdentifier="EveryTypeScheduled" canBeInstantiatedOnlyOncePerProcess="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="ft" factor="0.3048"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Height" quantity="Length" unit="m" min="0"/>
    <Float32Type name="Ratio" relativeQuantity="true" unbounded="false"/>
    <UInt16Type name="Count" max="1000"/>
    <BinaryType name="Blob"/>
    <EnumerationType name="Option">
      <Item name="A" value="1" description="the first"/>
      <Item name="B" value="2"/>
    </EnumerationType>
    <ClockType name="Tick" intervalVariability="constant" intervalDecimal="0.25" priority="0"/>
  </TypeDefinitions>
  <LogCategories><Category name="logEvents" description="events"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.25"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float32 name="Float32_continuous_input" valueReference="1" causality="input" start="1.5"/>
    <Float32 name="Float32_continuous_output" valueReference="2" causality="output" declaredType="Ratio"/>
    <Float64 name="h" valueReference="3" causality="output" declaredType="Height" initial="exact" start="1">
      <Annotations><Annotation type="org.example.layout"><Place x="1" y="2"/></Annotation></Annotations>
      <Alias name="h_ft" description="the same height in feet" displayUnit="ft"/>
    </Float64>
    <Float64 name="der(h)" valueReference="4" causality="local" derivative="3" unit="m">
      <Annotations><Annotation type="org.example.note">the rate of h &amp; more</Annotation></Annotations>
    </Float64>
    <Int8 name="Int8_input" valueReference="5" causality="input" variability="discrete" start="-128"/>
    <UInt8 name="UInt8_input" valueReference="6" causality="input" variability="discrete" start="255"/>
    <Int16 name="Int16_input" valueReference="7" causality="input" variability="discrete" start="-32768"/>
    <UInt16 name="UInt16_input" valueReference="8" causality="input" variability="discrete" declaredType="Count" start="65535"/>
    <Int32 name="Int32_input" valueReference="9" causality="input" variability="discrete" start="-2147483648"/>
    <UInt32 name="UInt32_input" valueReference="10" causality="input" variability="discrete" start="4294967295"/>
    <Int64 name="Int64_input" valueReference="11" causality="input" variability="discrete" start="-9223372036854775808"/>
    <UInt64 name="UInt64_input" valueReference="12" causality="input" variability="discrete" start="18446744073709551615"/>
    <Boolean name="Boolean_input" valueReference="13" causality="input" variability="discrete" start="true">
      <Alias name="switch"/>
    </Boolean>
    <String name="String_parameter" valueReference="14" causality="parameter" variability="fixed">
      <Start value="Set me!"/>
    </String>
    <Binary name="Binary_input" valueReference="15" causality="input" variability="discrete" declaredType="Blob"
        mimeType="application/octet-stream" maxSize="16">
      <Start value="0badcafe"/>
    </Binary>
    <Enumeration name="Enumeration_input" valueReference="16" causality="input" variability="discrete" declaredType="Option" start="2"/>
    <Clock name="inClock" valueReference="17" causality="input" intervalVariability="constant" intervalDecimal="0.25" canBeDeactivated="true"/>
    <Clock name="outClock" valueReference="18" causality="output" intervalVariability="triggered"/>
    <Int32 name="ticks" valueReference="19" causality="output" variability="discrete" clocks="17" initial="exact" start="0"/>
    <UInt64 name="n" valueReference="20" causality="structuralParameter" variability="fixed" start="3"/>
    <Float64 name="x" valueReference="21" causality="output" variability="discrete" initial="exact" start="0 0 0" intermediateUpdate="true">
      <Dimension valueReference="20"/>
    </Float64>
    <Float64 name="A" valueReference="22" causality="parameter" variability="tunable" start="1 0 0 1">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="3"/>
    <Output valueReference="18"/>
    <Output valueReference="19"/>
    <Output valueReference="21" dependencies="20"/>
    <ContinuousStateDerivative valueReference="4"/>
    <InitialUnknown valueReference="2" dependencies="1" dependenciesKind="dependent"/>
  </ModelStructure>
  <Annotations><Annotation type="org.example.tool"><Settings solver="any"/></Annotation></Annotations>
</fmiModelDescription>
"""

FMI2 = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="EveryType2" guid="{1f3c2a4e-0000-4000-8000-000000000002}"
    description="every FMI 2.0 variable type" generationTool="a test of fmu-export" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="EveryType2" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="ft" factor="0.3048"/><DisplayUnit name="mm" factor="1000"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Height"><Real quantity="Length" unit="m" displayUnit="mm" min="0"/></SimpleType>
    <SimpleType name="Option">
      <Enumeration>
        <Item name="A" value="1" description="the first"/>
        <Item name="B" value="2"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="logAll"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.25"/>
  <VendorAnnotations><Tool name="SomeTool"><Anything at="all"/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output" variability="continuous" initial="exact">
      <Real declaredType="Height" start="1"/>
      <Annotations><Tool name="SomeTool"><Place x="1"/></Tool></Annotations>
    </ScalarVariable>
    <ScalarVariable name="height" valueReference="0" description="an alias of h" causality="output" variability="continuous" initial="exact">
      <Real declaredType="Height" displayUnit="ft" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="0" causality="parameter" variability="fixed">
      <Integer start="3" min="0" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="on" valueReference="0" causality="input" variability="discrete">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed">
      <String start="Set me!"/>
    </ScalarVariable>
    <ScalarVariable name="option" valueReference="1" causality="input" variability="discrete">
      <Enumeration declaredType="Option" start="2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="2"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"""

# What fmpy reads of each variable, compared between the original and the written-back copy.
ATTRIBUTES = ["name", "type", "valueReference", "description", "causality", "variability", "initial", "start",
              "declaredType", "unit", "displayUnit", "min", "max", "nominal", "derivative", "relativeQuantity",
              "unbounded", "clocks", "intermediateUpdate", "previous", "mimeType", "maxSize",
              "canBeDeactivated", "priority", "intervalVariability", "intervalDecimal", "shiftDecimal",
              "supportsFraction", "resolution", "intervalCounter", "shiftCounter"]


def described(md):
    """What fmpy read of a description, in comparable values."""
    def value(x, nested=False):
        if attrs.has(type(x)):  # fmpy's classes
            if nested and type(x).__name__ == "ModelVariable":  # a reference: by its name
                return ("variable", x.name)
            return tuple((f.name, value(getattr(x, f.name), True)) for f in attrs.fields(type(x)))
        if isinstance(x, list):
            return tuple(value(v, nested) for v in x)
        return x

    variables = []
    for v in md.modelVariables:
        row = {a: value(getattr(v, a, None), True) for a in ATTRIBUTES}
        row["derivative"] = v.derivative.name if v.derivative is not None else None
        row["dimensions"] = tuple((d.start, d.valueReference) for d in getattr(v, "dimensions", []) or [])
        row["aliases"] = tuple(value(a) for a in getattr(v, "aliases", []) or [])
        variables.append(row)
    types = [value(t) for t in md.typeDefinitions]
    units = [(u.name, value(u.baseUnit), tuple(value(d) for d in u.displayUnits)) for u in md.unitDefinitions]
    structure = [tuple((u.variable.name, tuple(d.name for d in (u.dependencies or [])))
                       for u in part) for part in (md.outputs, md.derivatives, md.initialUnknowns)]
    interfaces = [value(i) for i in (md.modelExchange, md.coSimulation, getattr(md, "scheduledExecution", None))]
    return variables, types, units, structure, interfaces, md.guid, md.modelName


@pytest.fixture(scope="module")
def round_trip():
    subprocess.run(["cargo", "build", "-q", "-p", "model-description", "--example", "round_trip"],
                   cwd=ROOT, check=True)
    program = ROOT / "target" / "debug" / "examples" / "round_trip"

    def run(src, dst):
        r = subprocess.run([str(program), str(src), str(dst)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return r.stdout

    return run


@pytest.mark.parametrize("standard", ["3.0", "2.0"])
def test_a_description_of_every_type_is_read_and_written_back_valid_and_the_same(round_trip, tmp_path, standard):
    original = tmp_path / "modelDescription.xml"
    original.write_text(FMI3 if standard == "3.0" else FMI2)
    before = read_model_description(str(original), validate=True)  # valid by the schema
    written = tmp_path / "written.xml"
    assert round_trip(original, written) == ""  # no rule broken
    after = read_model_description(str(written), validate=True)
    assert described(after) == described(before)
    # The vendor annotations, of the model and of variables, written back as they were read.
    text = written.read_text()
    annotations = (['<Place x="1" y="2"/>', "the rate of h &amp; more", '<Settings solver="any"/>']
                   if standard == "3.0" else ['<Anything at="all"/>', '<Place x="1"/>'])
    for a in annotations:
        assert a in text, (a, text)
    if standard == "3.0":
        kinds = {v.type for v in before.modelVariables}
        assert kinds == {"Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32",
                         "Int64", "UInt64", "Boolean", "String", "Binary", "Enumeration", "Clock"}, kinds


def test_what_the_schema_or_the_rules_forbid_is_named(round_trip, tmp_path):
    cases = [
        # a clock is no array
        (FMI3.replace('intervalDecimal="0.25" canBeDeactivated="true"/>',
                      'intervalDecimal="0.25" canBeDeactivated="true"><Dimension start="2"/></Clock>'),
         "breaks: Clock 'inClock' has Dimension elements: a clock is no array"),
        # an alias's name is a variable's name
        (FMI3.replace('<Alias name="switch"/>', '<Alias name="h"/>'), "breaks: variable name 'h' is used twice"),
        (FMI3.replace('<Start value="0badcafe"/>', '<Start value="0badcaf"/>'),
         "breaks: Binary 'Binary_input': start '0badcaf' is no even number of hex digits"),
        (FMI3.replace('<Alias name="switch"/>', '<Alias name="switch" displayUnit="ft"/>'),
         "breaks: 'Boolean_input': only a float's Alias has a displayUnit"),
    ]
    for k, (xml, message) in enumerate(cases):
        src = tmp_path / f"bad{k}.xml"
        src.write_text(xml)
        out = round_trip(src, tmp_path / f"bad{k}-written.xml")
        assert message in out, (message, out)
    # What cannot be read at all is refused with its line and element named, and the rule.
    program = ROOT / "target" / "debug" / "examples" / "round_trip"
    unreadable = [
        ('start="255"', 'start="256"', "<UInt8 name=\"UInt8_input\">: '256' is no u8"),
        ("<ModelVariables>", '<ModelVariables>\n    <Float99 name="q" valueReference="99"/>',
         '<Float99 name="q">: unknown variant `Float99`, expected one of `Float64`'),
        ('canHandleVariableCommunicationStepSize="true"', 'canHandleVariableCommunicationStepSize="yes"',
         '<CoSimulation>: invalid type: string "yes", expected a boolean'),
        ('valueReference="3"', 'valueReference="-3"', 'invalid type: string "-3", expected u32'),
    ]
    for k, (old, new, message) in enumerate(unreadable):
        xml = FMI3.replace(old, new, 1)
        assert xml != FMI3, old
        line = next(i + 1 for i, text in enumerate(xml.splitlines()) if new.splitlines()[-1] in text)
        src = tmp_path / f"unreadable{k}.xml"
        src.write_text(xml)
        r = subprocess.run([str(program), str(src), str(tmp_path / "x.xml")], capture_output=True, text=True)
        assert r.returncode != 0 and f"modelDescription.xml: line {line}, " in r.stderr and message in r.stderr, \
            (line, r.stderr)
