use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "m")]
    x: f64,
    /// An acceleration nothing would compute
    #[variable(causality = output, unit = "m/s2")]
    a: f64,
}

fn main() {}
