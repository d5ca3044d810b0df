//! The description is derived from the variable table and refused, with the rule and the variable
//! named, when the table breaks an FMI 2.0 rule.

use fmu_export::bytes::{Reader, Writer};
use fmu_export::describe::{describe, DescribeError};
use fmu_export::{
    Causality, DependencyKind, Experiment, FmuModel, Initial, ModelInfo, ModelResult, Value,
    Variability, Variable,
};
use std::path::Path;
use std::sync::OnceLock;

fn real<M>(
    name: &'static str,
    causality: Causality,
    unit: &'static str,
    start: Option<f64>,
) -> Variable<M> {
    Variable {
        name,
        description: "test variable",
        causality,
        variability: if causality == Causality::Parameter {
            Variability::Fixed
        } else {
            Variability::Continuous
        },
        initial: None,
        value: Value::Real {
            unit,
            start,
            min: None,
            max: None,
            get: |_| 0.0,
            set: None,
        },
        direct_inputs: &[],
    }
}

fn info<M>(variables: Vec<Variable<M>>) -> ModelInfo<M> {
    ModelInfo {
        model_name: "T",
        model_identifier: "T",
        description: "test",
        author: "tests",
        version: "1",
        default_experiment: Experiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
        },
        variables,
        documentation_html: "",
        derived: Default::default(),
    }
}

/// Each model type below has its own table, built once.
macro_rules! model {
    ($name:ident, $vars:expr) => {
        #[derive(Clone)]
        struct $name;
        impl FmuModel for $name {
            fn info() -> &'static ModelInfo<Self> {
                static INFO: OnceLock<ModelInfo<$name>> = OnceLock::new();
                INFO.get_or_init(|| info($vars))
            }
            fn instantiate(_: Option<&Path>) -> ModelResult<Self> {
                Ok($name)
            }
            fn update(&mut self) -> ModelResult {
                Ok(())
            }
            fn do_step(&mut self, _: f64, _: f64) -> ModelResult {
                Ok(())
            }
            fn save(&self, _: &mut Writer) {}
            fn restore(_: &mut Reader<'_>, _: Option<&Path>) -> ModelResult<Self> {
                Ok($name)
            }
        }
    };
}

model!(
    Good,
    vec![
        real("u", Causality::Input, "m", Some(0.0)),
        Variable {
            direct_inputs: &[("u", DependencyKind::Fixed)],
            ..real("y", Causality::Output, "m/s", None)
        },
        real("z", Causality::Output, "N", None),
    ]
);
model!(
    BadUnit,
    vec![real("p", Causality::Parameter, "furlong", Some(1.0))]
);
model!(
    OutputWithStart,
    vec![real("y", Causality::Output, "m", Some(1.0))]
);
model!(
    InputWithInitial,
    vec![Variable {
        initial: Some(Initial::Exact),
        ..real("u", Causality::Input, "m", Some(0.0))
    }]
);
model!(
    UnknownInput,
    vec![Variable {
        direct_inputs: &[("nope", DependencyKind::Fixed)],
        ..real("y", Causality::Output, "m", None)
    }]
);
model!(
    BadName,
    vec![real("a..b", Causality::Parameter, "m", Some(1.0))]
);

#[test]
fn a_good_table_gives_a_valid_description_with_derived_structure() {
    let d = describe::<Good>().unwrap();
    let outputs = d.model_structure.outputs.unwrap().unknowns;
    assert_eq!(outputs.iter().map(|u| u.index).collect::<Vec<_>>(), [2, 3]);
    assert_eq!(outputs[0].dependencies.as_ref().unwrap().0, [1]);
    assert!(outputs[1].dependencies.as_ref().unwrap().0.is_empty());
    let units: Vec<String> = d
        .unit_definitions
        .unwrap()
        .units
        .into_iter()
        .map(|u| u.name)
        .collect();
    assert_eq!(units, ["m", "m/s", "N"]);
    assert!(d.guid.starts_with('{') && d.guid.len() == 38);
}

#[test]
fn broken_tables_are_refused_with_the_rule_and_the_variable() {
    let text = |e: DescribeError| e.to_string();
    let e = text(describe::<BadUnit>().unwrap_err());
    assert!(
        e.contains("variable 'p'") && e.contains("unit 'furlong' is unknown"),
        "{e}"
    );
    let e = text(describe::<OutputWithStart>().unwrap_err());
    assert!(
        e.contains("StartValue") && e.contains("'y'") && e.contains("not allowed"),
        "{e}"
    );
    let e = text(describe::<InputWithInitial>().unwrap_err());
    assert!(e.contains("InitialAllowed") && e.contains("'u'"), "{e}");
    let e = text(describe::<UnknownInput>().unwrap_err());
    assert!(
        e.contains("output 'y' depends on 'nope', which is no input"),
        "{e}"
    );
    let e = text(describe::<BadName>().unwrap_err());
    assert!(e.contains("StructuredName") && e.contains("'a..b'"), "{e}");
}
