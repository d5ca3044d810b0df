use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1", colour = blue)]
    x: f64,
}

fn main() {}
