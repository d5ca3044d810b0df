use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// A parameter, misspelt
    #[variable(causality = paramter, unit = "1")]
    k: f64,
}

fn main() {}
