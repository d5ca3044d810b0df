use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, causality = local, state, unit = "1")]
    x: f64,
}

fn main() {}
