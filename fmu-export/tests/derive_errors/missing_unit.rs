use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state without a unit
    #[variable(causality = output, state)]
    x: f64,
}

fn main() {}
