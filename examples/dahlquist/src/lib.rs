//! Dahlquist.fmu, the test equation of numerical analysis, named as in the Modelica Reference FMUs.

use fmu_export::derive::Continuous;
use fmu_export::{export_fmu, FmuModel};
use serde::{Deserialize, Serialize};

/// The Dahlquist test equation der(x) = -k x
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(stop_time = 10.0, step_size = 0.1)]
pub struct Dahlquist {
    /// The state, x(0) = 1
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// The rate of decay
    #[variable(causality = parameter, unit = "1/s")]
    k: f64,
}

impl Default for Dahlquist {
    fn default() -> Self {
        Dahlquist { x: 1.0, k: 1.0 }
    }
}

impl Continuous for Dahlquist {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = -self.k * self.x;
    }
}

export_fmu!(Dahlquist);
