use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
#[fmu(stepper = euler)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
}

fn main() {}
