use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "m")]
    x: f64,
    /// The time, wrongly given a start value
    #[variable(causality = independent, unit = "s", start = 1.0)]
    time: f64,
}

fn main() {}
