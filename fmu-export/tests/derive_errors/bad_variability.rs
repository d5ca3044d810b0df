use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// An input cannot be fixed
    #[variable(causality = input, variability = fixed, unit = "N")]
    f: f64,
}

fn main() {}
