use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "m")]
    x: f64,
    /// The time
    #[variable(causality = independent, unit = "s")]
    time: f64,
    /// The time again
    #[variable(causality = independent, unit = "s")]
    clock: f64,
}

fn main() {}
