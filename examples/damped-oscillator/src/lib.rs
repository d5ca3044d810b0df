//! DampedOscillator.fmu through the derive (ExactOscillator.fmu is the same model, by hand).

use fmu_export::{derive::Continuous, export_fmu, FmuModel};
use serde::{Deserialize, Serialize};

/// A mass on a spring and a damper, driven by a force: m der(v) = F - c v - k x, der(x) = v
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(
    stop_time = 10.0,
    step_size = 1e-2,
    tolerance = 1e-10,
    directional_derivatives
)]
pub struct DampedOscillator {
    /// Displacement of the mass
    #[variable(causality = output, state, unit = "m", depends_on = "v")]
    x: f64,
    /// Velocity of the mass
    #[variable(causality = output, state, unit = "m/s", der_unit = "m/s2", depends_on = "x, v, F")]
    v: f64,
    /// Acceleration of the mass, (F - c v - k x) / m
    #[variable(causality = output, unit = "m/s2", depends_on = "x, v, F")]
    a: f64,
    /// Force applied to the mass, positive along x
    #[variable(causality = input, unit = "N", name = "F")]
    force: f64,
    /// Mass
    #[variable(causality = parameter, unit = "kg", min = 0.0, min_exclusive, start = 1.0)]
    m: f64,
    /// Viscous damping
    #[variable(causality = parameter, unit = "N.s/m", min = 0.0, start = 0.4)]
    c: f64,
    /// Spring stiffness
    #[variable(causality = parameter, unit = "N/m", min = 0.0, start = 4.0)]
    k: f64,
    /// Free text kept with the model
    #[variable(causality = parameter, start = "mass-spring-damper")]
    note: String,
}

impl Continuous for DampedOscillator {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = self.v;
        der[1] = (self.force - self.c * self.v - self.k * self.x) / self.m;
    }
    fn outputs(&mut self) {
        self.a = (self.force - self.c * self.v - self.k * self.x) / self.m;
    }
    fn partial_derivative(&self, unknown: &str, known: &str) -> f64 {
        match (unknown, known) {
            ("x", "x") | ("v" | "der(x)", "v") => 1.0,
            ("a" | "der(v)", "x") => -self.k / self.m,
            ("a" | "der(v)", "v") => -self.c / self.m,
            ("a" | "der(v)", "F") => 1.0 / self.m,
            _ => 0.0,
        }
    }
}

export_fmu!(DampedOscillator);
