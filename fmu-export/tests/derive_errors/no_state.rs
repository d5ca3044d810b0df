use fmu_export::FmuModel;

/// A model with nothing to integrate
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A parameter
    #[variable(causality = parameter, unit = "1")]
    k: f64,
}

fn main() {}
