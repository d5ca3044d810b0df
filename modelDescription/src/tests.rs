use super::*;

/// The items of the samples' enumeration `Mode` (both standards).
pub(crate) fn mode_items() -> Vec<Item> {
    vec![
        Item {
            name: "Off".into(),
            value: 1,
            description: None,
        },
        Item {
            name: "On".into(),
            value: 2,
            description: Some("running".into()),
        },
    ]
}

fn real(name: &str, vr: u32, c: Causality, v: Variability, start: Option<f64>) -> ScalarVariable {
    ScalarVariable {
        name: name.into(),
        value_reference: vr,
        description: Some(format!("the {name}")),
        causality: Some(c),
        variability: Some(v),
        initial: None,
        kind: VariableKind::Real(RealAttributes {
            unit: Some("m".into()),
            start,
            ..Default::default()
        }),
    }
}

/// A small valid Co-Simulation description: a parameter, an input, two outputs, a Boolean.
fn sample() -> ModelDescription {
    use Causality::*;
    use Variability::*;
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "Sample".into(),
        guid: "{x}".into(),
        description: Some("a <sample> & more".into()),
        author: None,
        version: Some("1".into()),
        generation_tool: Some("test".into()),
        variable_naming_convention: Some(NamingConvention::Structured),
        number_of_event_indicators: None,
        model_exchange: None,
        co_simulation: Some(CoSimulation {
            model_identifier: "Sample".into(),
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            can_handle_variable_communication_step_size: true,
            ..Default::default()
        }),
        unit_definitions: Some(UnitDefinitions {
            units: vec![Unit {
                name: "m".into(),
                base_unit: Some(BaseUnit {
                    m: 1,
                    ..Default::default()
                }),
                display_units: vec![DisplayUnit {
                    name: "mm".into(),
                    factor: 1000.0,
                    offset: 0.0,
                }],
            }],
        }),
        type_definitions: Some(TypeDefinitions {
            types: vec![SimpleType {
                name: "Mode".into(),
                description: Some("on or off".into()),
                kind: SimpleTypeKind::Enumeration(EnumerationType {
                    quantity: None,
                    items: mode_items(),
                }),
            }],
        }),
        log_categories: Some(LogCategories {
            categories: vec![Category {
                name: "logAll".into(),
                description: None,
            }],
        }),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(2.0),
            tolerance: None,
            step_size: Some(1e-3),
        }),
        model_variables: ModelVariables {
            variables: vec![
                real("p.k", 0, Parameter, Fixed, Some(1.5)),
                real("u", 1, Input, Continuous, Some(0.0)),
                real("y", 2, Output, Continuous, None),
                real("y2[1]", 3, Output, Continuous, None),
                ScalarVariable {
                    name: "flag".into(),
                    value_reference: 0,
                    description: None,
                    causality: Some(Parameter),
                    variability: Some(Fixed),
                    initial: None,
                    kind: VariableKind::Boolean(BooleanAttributes {
                        start: Some(false),
                        ..Default::default()
                    }),
                },
                ScalarVariable {
                    name: "mode".into(),
                    value_reference: 1,
                    description: None,
                    causality: Some(Parameter),
                    variability: Some(Fixed),
                    initial: None,
                    kind: VariableKind::Enumeration(EnumerationAttributes {
                        declared_type: "Mode".into(),
                        start: Some(2),
                        ..Default::default()
                    }),
                },
            ],
        },
        model_structure: ModelStructure {
            outputs: Some(UnknownList {
                unknowns: vec![
                    Unknown {
                        index: 3,
                        dependencies: Some(SpaceList(vec![2])),
                        dependencies_kind: Some(SpaceList(vec![DependencyKind::Fixed])),
                    },
                    Unknown {
                        index: 4,
                        dependencies: Some(SpaceList(vec![])),
                        dependencies_kind: None,
                    },
                ],
            }),
            derivatives: None,
            initial_unknowns: Some(UnknownList {
                unknowns: vec![
                    Unknown {
                        index: 3,
                        dependencies: None,
                        dependencies_kind: None,
                    },
                    Unknown {
                        index: 4,
                        dependencies: None,
                        dependencies_kind: None,
                    },
                ],
            }),
        },
        annotations: Default::default(),
    }
}

#[test]
fn sample_is_valid_and_round_trips() {
    let md = sample();
    assert_eq!(validate(&md), Ok(()));
    let xml = to_xml(&md).unwrap();
    assert!(xml.starts_with(r#"<?xml version="1.0" encoding="UTF-8"?>"#));
    assert!(
        xml.contains(r#"description="a &lt;sample&gt; &amp; more""#),
        "{xml}"
    );
    assert!(
        xml.contains(r#"dependencies="2" dependenciesKind="fixed""#),
        "{xml}"
    );
    assert!(xml.contains(r#"<Boolean start="false"/>"#), "{xml}");
    let back = from_xml(&xml).unwrap();
    assert_eq!(back, md);
    assert_eq!(back.value_reference("u"), Some(1));
    assert_eq!(back.variable("y").map(|(i, _)| i), Some(3));
}

#[test]
fn elements_are_in_schema_order() {
    let xml = to_xml(&sample()).unwrap();
    let order = [
        "<CoSimulation",
        "<UnitDefinitions",
        "<LogCategories",
        "<DefaultExperiment",
        "<ModelVariables",
        "<ModelStructure",
    ];
    let positions: Vec<usize> = order
        .iter()
        .map(|t| xml.find(t).unwrap_or_else(|| panic!("{t}")))
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{positions:?}");
    let cs = ["<Outputs", "<InitialUnknowns"];
    assert!(xml.find(cs[0]) < xml.find(cs[1]));
}

#[test]
fn guid_is_stable_and_content_derived() {
    let a = derive_guid(&sample()).unwrap();
    assert_eq!(a, derive_guid(&sample()).unwrap());
    let mut other = sample();
    other.guid = "{something else}".into();
    assert_eq!(
        a,
        derive_guid(&other).unwrap(),
        "the guid field itself does not count"
    );
    other.model_variables.variables[0].description = Some("changed".into());
    assert_ne!(a, derive_guid(&other).unwrap());
    assert_eq!(a.len(), 38);
    assert_eq!(&a[15..16], "8", "version nibble: {a}");
}

/// The content digest tells apart what a stream without names and lengths would not: which of two
/// optional fields holds a value when the other is left out, and where one string of a sequence
/// ends and the next begins.
#[test]
fn the_content_digest_tells_apart_what_serializes_apart() {
    use crate::guid::content_digest;
    #[derive(serde::Serialize)]
    struct Two {
        #[serde(skip_serializing_if = "Option::is_none")]
        a: Option<String>,
        #[serde(skip_serializing_if = "Option::is_none")]
        b: Option<String>,
    }
    let digest = |a: Option<&str>, b: Option<&str>| {
        content_digest(&Two {
            a: a.map(Into::into),
            b: b.map(Into::into),
        })
        .unwrap()
    };
    assert_ne!(digest(Some("x"), None), digest(None, Some("x")));
    assert_ne!(digest(None, None), digest(Some(""), None));
    assert_eq!(digest(Some("x"), None), digest(Some("x"), None));
    let split = |parts: &[&str]| content_digest(parts).unwrap();
    assert_ne!(split(&["ab", "c"]), split(&["a", "bc"]));
    assert_ne!(split(&["ab"]), split(&["ab", ""]));
    assert_ne!(
        content_digest(&1.0f64).unwrap(),
        content_digest(&1u64).unwrap()
    );
}

/// Every part of a description counts: the model name, the units, the order of the variables.
#[test]
fn the_guid_follows_every_part_of_the_description() {
    let a = derive_guid(&sample()).unwrap();
    let mut md = sample();
    md.model_variables.variables.swap(0, 1);
    assert_ne!(a, derive_guid(&md).unwrap());
    let mut md = sample();
    md.model_name.push('2');
    assert_ne!(a, derive_guid(&md).unwrap());
    let mut md = sample();
    md.unit_definitions = None;
    assert_ne!(a, derive_guid(&md).unwrap());
}

fn vars(md: &mut ModelDescription) -> &mut Vec<ScalarVariable> {
    &mut md.model_variables.variables
}

/// FMI 2.0's aliases: variables of one base type that share a value reference.
#[test]
fn aliases_are_allowed_where_their_starts_agree() {
    let mut md = sample();
    // y2[1] becomes another name of y: neither has a start.
    vars(&mut md)[3].value_reference = 2;
    assert_eq!(validate(&md).map_err(|v| v.to_string()), Ok(()));
}

/// Breaks one rule at a time and expects that rule, for that variable.
#[test]
fn each_broken_rule_is_named() {
    type Breaker = fn(&mut ModelDescription);
    let cases: Vec<(Breaker, Rule, Option<&str>)> = vec![
        (|md| md.fmi_version = "3.0".into(), Rule::Header, None),
        (
            |md| md.co_simulation.as_mut().unwrap().model_identifier = "9bad".into(),
            Rule::ModelIdentifier,
            None,
        ),
        (
            |md| vars(md)[3].name = "y".into(),
            Rule::UniqueName,
            Some("y"),
        ),
        (
            |md| vars(md)[3].name = "y..z".into(),
            Rule::StructuredName,
            Some("y..z"),
        ),
        (
            // An alias of p.k (start 1.5) whose own start differs.
            |md| vars(md)[1].value_reference = 0,
            Rule::UniqueValueReference,
            Some("u"),
        ),
        (
            |md| vars(md)[0].variability = Some(Variability::Continuous),
            Rule::CausalityVariability,
            Some("p.k"),
        ),
        (
            |md| vars(md)[4].variability = Some(Variability::Continuous),
            Rule::ContinuousReal,
            Some("flag"),
        ),
        (
            |md| vars(md)[0].initial = Some(Initial::Calculated),
            Rule::InitialAllowed,
            Some("p.k"),
        ),
        (
            |md| vars(md)[1].initial = Some(Initial::Exact),
            Rule::InitialAllowed,
            Some("u"),
        ),
        (
            |md| {
                if let VariableKind::Real(r) = &mut vars(md)[1].kind {
                    r.start = None
                }
            },
            Rule::StartValue,
            Some("u"),
        ),
        (
            |md| {
                if let VariableKind::Real(r) = &mut vars(md)[2].kind {
                    r.start = Some(1.0)
                }
            },
            Rule::StartValue,
            Some("y"),
        ),
        (
            |md| {
                if let VariableKind::Real(r) = &mut vars(md)[0].kind {
                    r.max = Some(1.0)
                }
            },
            Rule::Bounds,
            Some("p.k"),
        ),
        (
            |md| {
                if let VariableKind::Real(r) = &mut vars(md)[0].kind {
                    r.unit = Some("furlong".into())
                }
            },
            Rule::UnitDeclared,
            Some("p.k"),
        ),
        (
            |md| {
                if let VariableKind::Real(r) = &mut vars(md)[0].kind {
                    r.display_unit = Some("km".into())
                }
            },
            Rule::UnitDeclared,
            Some("p.k"),
        ),
        (
            |md| {
                if let VariableKind::Enumeration(e) = &mut vars(md)[5].kind {
                    e.start = Some(3)
                }
            },
            Rule::DeclaredType,
            Some("mode"),
        ),
        (
            |md| {
                if let VariableKind::Enumeration(e) = &mut vars(md)[5].kind {
                    e.declared_type = "Gear".into()
                }
            },
            Rule::DeclaredType,
            Some("mode"),
        ),
        (
            |md| {
                md.model_structure.outputs.as_mut().unwrap().unknowns.pop();
            },
            Rule::Outputs,
            Some("y2[1]"),
        ),
        (
            |md| {
                md.model_structure
                    .outputs
                    .as_mut()
                    .unwrap()
                    .unknowns
                    .reverse()
            },
            Rule::Outputs,
            None,
        ),
        (
            |md| {
                md.model_structure
                    .initial_unknowns
                    .as_mut()
                    .unwrap()
                    .unknowns
                    .remove(0);
            },
            Rule::InitialUnknowns,
            Some("y"),
        ),
        (
            |md| {
                md.model_structure.outputs.as_mut().unwrap().unknowns[0].dependencies =
                    Some(SpaceList(vec![1]))
            },
            Rule::Dependencies,
            Some("y"),
        ),
        (
            |md| {
                md.model_structure.outputs.as_mut().unwrap().unknowns[0].dependencies =
                    Some(SpaceList(vec![99]))
            },
            Rule::Dependencies,
            Some("y"),
        ),
        (
            |md| {
                md.model_structure.outputs.as_mut().unwrap().unknowns[0].dependencies_kind =
                    Some(SpaceList(vec![]))
            },
            Rule::Dependencies,
            Some("y"),
        ),
        (
            |md| md.co_simulation.as_mut().unwrap().can_get_and_set_fmu_state = false,
            Rule::Capabilities,
            None,
        ),
        (
            |md| md.default_experiment.as_mut().unwrap().stop_time = Some(-1.0),
            Rule::DefaultExperiment,
            None,
        ),
    ];
    for (i, (breaker, rule, variable)) in cases.into_iter().enumerate() {
        let mut md = sample();
        breaker(&mut md);
        let found = check(&md);
        assert!(
            found
                .iter()
                .any(|v| v.rule == rule && v.variable.as_deref() == variable),
            "case {i}: want {rule:?} for {variable:?}, got {found:#?}"
        );
        let text = Violations(found).to_string();
        assert!(text.contains(&format!("{rule:?}")), "{text}");
        if let Some(v) = variable {
            assert!(text.contains(&format!("'{v}'")), "{text}");
        }
    }
}

#[test]
fn structured_names() {
    for ok in [
        "a",
        "hub.z",
        "a_b.c1",
        "x[1]",
        "x[1,2].y",
        "der(hub.z)",
        "der(x,2)",
        "_p",
    ] {
        assert!(rules::is_structured_name(ok), "{ok}");
    }
    for bad in [
        "", "1a", "a.", ".a", "a..b", "x[]", "x[a]", "der()", "a b", "a-b",
    ] {
        assert!(!rules::is_structured_name(bad), "{bad}");
    }
}

#[test]
fn reader_reports_malformed_xml() {
    assert!(from_xml("<fmiModelDescription").is_err());
    let e = from_xml("<other/>").unwrap_err();
    assert!(e.to_string().starts_with("modelDescription.xml:"), "{e}");
}

/// Type definitions as other tools write them (the Modelica Reference FMUs' shape): every kind of
/// SimpleType in FMI 2.0, every *Type element in FMI 3.0, read and kept.
#[test]
fn foreign_type_definitions_are_read() {
    let fmi2 = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{x}">
  <CoSimulation modelIdentifier="M"/>
  <TypeDefinitions>
    <SimpleType name="Position"><Real quantity="Position" unit="m" relativeQuantity="false"/></SimpleType>
    <SimpleType name="Count"><Integer min="0"/></SimpleType>
    <SimpleType name="Flag"><Boolean/></SimpleType>
    <SimpleType name="Text"><String/></SimpleType>
    <SimpleType name="Mode" description="m"><Enumeration><Item name="A" value="1"/><Item name="B" value="2" description="b"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="2"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;
    let md = from_xml(fmi2).unwrap();
    let types = &md.type_definitions.as_ref().unwrap().types;
    assert_eq!(types.len(), 5);
    assert!(matches!(&types[0].kind, SimpleTypeKind::Real(r) if r.unit.as_deref() == Some("m")));
    assert!(matches!(&types[4].kind, SimpleTypeKind::Enumeration(e) if e.items.len() == 2));
    assert_eq!(validate(&md), Ok(()));
    let fmi3 = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{x}">
  <CoSimulation modelIdentifier="M"/>
  <TypeDefinitions>
    <Float64Type name="Position" quantity="Position" unit="m"/>
    <Int8Type name="Small" min="-3"/>
    <UInt64Type name="Big"/>
    <BinaryType name="Blob"/>
    <ClockType name="Tick"/>
    <EnumerationType name="Mode"><Item name="A" value="1"/><Item name="B" value="2"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Enumeration name="mode" valueReference="1" declaredType="Mode" causality="parameter" variability="fixed" start="1"/>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;
    let md3 = crate::fmi3::from_xml3(fmi3).unwrap();
    let types3 = &md3.type_definitions.as_ref().unwrap().types;
    assert_eq!(types3.len(), 6);
    assert!(
        matches!(&types3[5], crate::fmi3::TypeDefinition3::EnumerationType(e) if e.items.len() == 2)
    );
    assert!(
        crate::fmi3::check3(&md3).is_empty(),
        "{:?}",
        crate::fmi3::check3(&md3)
    );
}
