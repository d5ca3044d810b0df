use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A parameter is no state
    #[variable(causality = parameter, state, unit = "1")]
    x: f64,
}

fn main() {}
