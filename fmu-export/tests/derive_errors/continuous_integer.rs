use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// An integer input cannot be continuous
    #[variable(causality = input, variability = continuous)]
    gear: i32,
}

fn main() {}
