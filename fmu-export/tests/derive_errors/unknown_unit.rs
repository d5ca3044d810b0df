use fmu_export::{derive::Continuous, FmuModel};
use serde::{Deserialize, Serialize};

/// A model
#[derive(Clone, Default, Serialize, Deserialize, FmuModel)]
pub struct M {
    /// A state whose `der_unit` breaks the syntax
    #[variable(causality = output, state, unit = "m/s", der_unit = "m/s^2")]
    v: f64,
    /// A symbol no unit has
    #[variable(causality = parameter, unit = "furlong")]
    p: f64,
    /// Two symbols run together
    #[variable(causality = parameter, unit = "kWh")]
    energy: f64,
    /// A prefix on a unit that takes none
    #[variable(causality = parameter, unit = "mkg")]
    mass: f64,
    /// Two quotients
    #[variable(causality = parameter, unit = "m/s/s")]
    a: f64,
    /// A display unit of another quantity
    #[variable(causality = parameter, unit = "Pa", display_unit = "degC")]
    pressure: f64,
    /// A display unit that is no unit
    #[variable(causality = parameter, unit = "K", display_unit = "Celsius")]
    temperature: f64,
    /// A display unit on an integer
    #[variable(causality = parameter, variability = fixed, display_unit = "mm")]
    n: i32,
}

impl Continuous for M {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = -self.p * self.v;
    }
}

fn main() {}
