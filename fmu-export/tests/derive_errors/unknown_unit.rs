use fmu_export::{derive::Continuous, FmuModel};
use serde::{Deserialize, Serialize};

/// A model
#[derive(Clone, Default, Serialize, Deserialize, FmuModel)]
pub struct M {
    /// A state whose derivative's unit, m/s/s, the exporter does not know
    #[variable(causality = output, state, unit = "m/s")]
    v: f64,
    /// A parameter in a unit the exporter does not know
    #[variable(causality = parameter, unit = "furlong")]
    p: f64,
}

impl Continuous for M {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = -self.p * self.v;
    }
}

fn main() {}
