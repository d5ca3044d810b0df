use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// A counter of the wrong width
    #[variable(causality = parameter)]
    n: u8,
}

fn main() {}
