use fmu_export::{export_fmu, FmuModel};

/// A model with two mistakes: each is reported once, and nothing else (`export_fmu!` included)
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// A counter of the wrong width
    #[variable(causality = parameter)]
    n: u8,
    /// An array of strings, which the derive does not take
    #[variable(causality = parameter)]
    y: [String; 2],
}

export_fmu!(M);

fn main() {}
