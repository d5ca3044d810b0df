use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "m")]
    x: f64,
    /// An output computed from the state, wrongly given a start value
    #[variable(causality = output, unit = "m", initial = exact)]
    y: f64,
}

fn main() {}
