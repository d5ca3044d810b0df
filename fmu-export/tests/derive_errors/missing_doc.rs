use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    #[variable(causality = output, state, unit = "1")]
    x: f64,
}

fn main() {}
