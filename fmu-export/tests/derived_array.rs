//! Array fields through the derive: one row per element, named `x[1]` ... and `A[1,2]` (1-based,
//! row by row), each with the field's attributes; an array state fills consecutive entries of the
//! state vector; `depends_on` may name a whole array.

use fmu_export::derive::Continuous;
use fmu_export::describe::describe;
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::state_machine::Interface;
use fmu_export::FmuModel;
use model_description::VariableKind;
use serde::{Deserialize, Serialize};

/// Two masses on springs, their stiffness matrix a parameter: der(x) = v, der(v) = -K x
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
pub struct Chain {
    /// Positions
    #[variable(causality = output, state, unit = "m", start = [0.1, 0.0])]
    x: [f64; 2],
    /// Speeds
    #[variable(causality = output, state, unit = "m/s", start = [0.0; 2])]
    v: [f64; 2],
    /// Stiffness per mass
    #[variable(causality = parameter, unit = "1/s2", start = [[2.0, -1.0], [-1.0, 2.0]])]
    k: [[f64; 2]; 2],
    /// Spring energy
    #[variable(causality = output, unit = "m2/s2", depends_on = "x")]
    energy: f64,
    /// Counts
    #[variable(causality = parameter, start = [3, 4, 5])]
    n: [i32; 3],
    /// Flags
    #[variable(causality = parameter, start = [true, false])]
    flags: [bool; 2],
}

impl Continuous for Chain {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = self.v[0];
        der[1] = self.v[1];
        for i in 0..2 {
            der[2 + i] = -(self.k[i][0] * self.x[0] + self.k[i][1] * self.x[1]);
        }
    }

    fn outputs(&mut self) {
        let kx = [
            self.k[0][0] * self.x[0] + self.k[0][1] * self.x[1],
            self.k[1][0] * self.x[0] + self.k[1][1] * self.x[1],
        ];
        self.energy = 0.5 * (self.x[0] * kx[0] + self.x[1] * kx[1]);
    }
}

struct Quiet;
impl LogSink for Quiet {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

#[test]
fn each_element_is_a_row_named_by_the_fmi2_convention() {
    let d = describe::<Chain>().unwrap();
    let rows: Vec<(&str, &str, u32)> = d
        .model_variables
        .variables
        .iter()
        .map(|v| (v.name.as_str(), v.kind.type_name(), v.value_reference))
        .collect();
    assert_eq!(
        rows,
        [
            ("x[1]", "Real", 0),
            ("x[2]", "Real", 1),
            ("v[1]", "Real", 2),
            ("v[2]", "Real", 3),
            ("k[1,1]", "Real", 4),
            ("k[1,2]", "Real", 5),
            ("k[2,1]", "Real", 6),
            ("k[2,2]", "Real", 7),
            ("energy", "Real", 8),
            ("n[1]", "Integer", 0),
            ("n[2]", "Integer", 1),
            ("n[3]", "Integer", 2),
            ("flags[1]", "Boolean", 0),
            ("flags[2]", "Boolean", 1),
            ("der(x[1])", "Real", 9),
            ("der(x[2])", "Real", 10),
            ("der(v[1])", "Real", 11),
            ("der(v[2])", "Real", 12),
        ]
    );
    let start = |name: &str| match &d.variable(name).unwrap().1.kind {
        VariableKind::Real(r) => r.start.map(|s| s.to_string()),
        VariableKind::Integer(i) => i.start.map(|s| s.to_string()),
        VariableKind::Boolean(b) => b.start.map(|s| s.to_string()),
        _ => None,
    };
    assert_eq!(start("x[1]").as_deref(), Some("0.1"));
    assert_eq!(start("k[1,2]").as_deref(), Some("-1"));
    assert_eq!(start("n[3]").as_deref(), Some("5"));
    assert_eq!(start("flags[2]").as_deref(), Some("false"));
    let unit = |name: &str| match &d.variable(name).unwrap().1.kind {
        VariableKind::Real(r) => r.unit.clone().unwrap(),
        _ => panic!("{name} is a Real"),
    };
    assert_eq!(unit("der(v[2])"), "m/s2");
    // `depends_on = "x"` is both elements of x (and the parameters): 1-based indices 1 and 2.
    let outputs = &d.model_structure.outputs.as_ref().unwrap().unknowns;
    let energy = outputs.iter().find(|u| u.index == 9).unwrap();
    let deps = &energy.dependencies.as_ref().unwrap().0;
    assert!(deps.starts_with(&[1, 2]) && !deps.contains(&3), "{deps:?}");
    assert_eq!(model_description::validate(&d), Ok(()));
}

#[test]
fn an_array_state_fills_consecutive_entries_of_the_state_vector() {
    let mut i = Instance::<Chain>::new(
        Logger::new(Box::new(Quiet), false),
        None,
        Interface::ModelExchange,
    )
    .unwrap();
    i.set_real(&[1, 5], &[0.2, -0.5]).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    let mut x = [0.0; 4];
    i.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.1, 0.2, 0.0, 0.0]);
    let mut der = [0.0; 4];
    i.get_derivatives(&mut der).unwrap();
    // der(v) = -K x with K = [[2, -0.5], [-1, 2]].
    assert_eq!(
        der,
        [0.0, 0.0, -(2.0 * 0.1 - 0.5 * 0.2), -(-0.1 + 2.0 * 0.2)]
    );
    let mut energy = [0.0];
    i.get_real(&[8], &mut energy).unwrap();
    let e = 0.5 * (0.1 * (0.2 - 0.1) + 0.2 * (-0.1 + 0.4));
    assert!((energy[0] - e).abs() < 1e-15, "{}", energy[0]);
}
