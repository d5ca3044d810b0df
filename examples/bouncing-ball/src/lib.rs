//! BouncingBall.fmu: state events and a state reset, named and signed as in the Modelica Reference
//! FMUs (`g` is negative: der(v) = g).

use fmu_export::derive::Continuous;
use fmu_export::{export_fmu, FmuModel};
use serde::{Deserialize, Serialize};

/// A ball dropped from 1 m: der(h) = v, der(v) = g; where it reaches the ground falling, v = -e v;
/// it rests once a bounce leaves it slower than v_min
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(stop_time = 3.0, step_size = 1e-2, event_indicators = 1)]
pub struct BouncingBall {
    /// Height of the ball above the ground, h(0) = 1 m
    #[variable(causality = output, state, unit = "m")]
    h: f64,
    /// Velocity of the ball, up positive, v(0) = 0
    #[variable(causality = output, state, unit = "m/s", der_unit = "m/s2")]
    v: f64,
    /// Gravity acting on the ball (negative: down)
    #[variable(causality = parameter, unit = "m/s2")]
    g: f64,
    /// Coefficient of restitution
    #[variable(causality = parameter, variability = tunable, unit = "1", min = 0.0, max = 1.0)]
    e: f64,
    /// Speed below which a bounce leaves the ball at rest
    #[variable(causality = parameter, unit = "m/s", min = 0.0)]
    v_min: f64,
    /// The ball has come to rest.
    resting: bool,
}

impl Default for BouncingBall {
    fn default() -> Self {
        BouncingBall {
            h: 1.0,
            v: 0.0,
            g: -9.81,
            e: 0.7,
            v_min: 0.1,
            resting: false,
        }
    }
}

impl Continuous for BouncingBall {
    fn derivatives(&self, der: &mut [f64]) {
        let moving = if self.resting { 0.0 } else { 1.0 };
        der[0] = moving * self.v;
        der[1] = moving * self.g;
    }

    fn event_indicators(&self, z: &mut [f64]) {
        z[0] = self.h;
    }

    fn on_event(&mut self, _time: f64) -> bool {
        if self.resting || !(self.h <= 0.0 && self.v < 0.0) {
            return false;
        }
        self.h = 0.0;
        self.v *= -self.e;
        if self.v < self.v_min {
            self.v = 0.0;
            self.resting = true;
        }
        true
    }
}

export_fmu!(BouncingBall);
