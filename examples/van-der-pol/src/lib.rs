//! VanDerPol.fmu, the oscillator with nonlinear damping, named as in the Modelica Reference FMUs.

use fmu_export::derive::Continuous;
use fmu_export::{export_fmu, FmuModel};
use serde::{Deserialize, Serialize};

/// The Van der Pol oscillator der(x0) = x1, der(x1) = mu (1 - x0^2) x1 - x0
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(stop_time = 20.0, step_size = 1e-2)]
pub struct VanDerPol {
    /// The first state, x0(0) = 2
    #[variable(causality = output, state, unit = "1")]
    x0: f64,
    /// The second state, der(x0), x1(0) = 0
    #[variable(causality = output, state, unit = "1")]
    x1: f64,
    /// The strength of the nonlinear damping
    #[variable(causality = parameter, unit = "1")]
    mu: f64,
}

impl Default for VanDerPol {
    fn default() -> Self {
        VanDerPol {
            x0: 2.0,
            x1: 0.0,
            mu: 1.0,
        }
    }
}

impl Continuous for VanDerPol {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = self.x1;
        der[1] = self.mu * (1.0 - self.x0 * self.x0) * self.x1 - self.x0;
    }
}

export_fmu!(VanDerPol);
