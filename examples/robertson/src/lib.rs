//! Robertson.fmu: the stiff test problem of chemical kinetics (H. H. Robertson, 1966), stepped in
//! Co-Simulation by the implicit built-in solver.

use fmu_export::{derive::Continuous, export_fmu, FmuModel};
use serde::{Deserialize, Serialize};

/// Robertson's three reactions, stiff (rates 0.04 to 3e7): der(y1) = -k1 y1 + k3 y2 y3,
/// der(y2) = k1 y1 - k3 y2 y3 - k2 y2^2, der(y3) = k2 y2^2
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(stop_time = 40.0, step_size = 0.4, solver = radau5)]
pub struct Robertson {
    /// Concentration of the first species, y1(0) = 1
    #[variable(causality = output, state, unit = "1", start = 1.0)]
    y1: f64,
    /// Concentration of the second, fast species (at most about 3.6e-5), y2(0) = 0
    #[variable(causality = output, state, unit = "1", nominal = 1e-5)]
    y2: f64,
    /// Concentration of the third species, y3(0) = 0
    #[variable(causality = output, state, unit = "1")]
    y3: f64,
    /// The sum of the three, which the reactions keep at 1
    #[variable(causality = output, unit = "1")]
    total: f64,
    /// Rate of the reaction y1 -> y2
    #[variable(causality = parameter, unit = "1/s", min = 0.0, start = 0.04)]
    k1: f64,
    /// Rate of the reaction 2 y2 -> y2 + y3
    #[variable(causality = parameter, unit = "1/s", min = 0.0, start = 3e7)]
    k2: f64,
    /// Rate of the reaction y2 + y3 -> y1 + y3
    #[variable(causality = parameter, unit = "1/s", min = 0.0, start = 1e4)]
    k3: f64,
}

impl Continuous for Robertson {
    fn derivatives(&self, der: &mut [f64]) {
        let (slow, fast, back) = (
            self.k1 * self.y1,
            self.k2 * self.y2 * self.y2,
            self.k3 * self.y2 * self.y3,
        );
        der[0] = -slow + back;
        der[1] = slow - back - fast;
        der[2] = fast;
    }
    fn outputs(&mut self) {
        self.total = self.y1 + self.y2 + self.y3;
    }
}

export_fmu!(Robertson);
