use fmu_export::FmuModel;

/// A model
#[derive(Clone, Default, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "m")]
    x: f64,
    /// Its rate, computed from a name the model does not have
    #[variable(causality = output, unit = "m/s", depends_on = "x, speed")]
    v: f64,
}

fn main() {}
