use fmu_export::{derive::Continuous, FmuModel};
use serde::{Deserialize, Serialize};

const N: usize = 4;

/// A model
#[derive(Clone, Default, Serialize, Deserialize, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// A length the derive cannot read
    #[variable(causality = parameter, unit = "1")]
    a: [f64; N],
    /// No elements
    #[variable(causality = parameter, unit = "1")]
    b: [f64; 0],
    /// Three dimensions
    #[variable(causality = parameter, unit = "1")]
    c: [[[f64; 2]; 2]; 2],
}

impl Continuous for M {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = -self.x;
    }
}

fn main() {}
