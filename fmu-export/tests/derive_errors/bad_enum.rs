use fmu_export::{derive::Continuous, FmuEnum, FmuModel};
use serde::{Deserialize, Serialize};

/// An item that carries data
#[derive(Clone, Copy, FmuEnum)]
pub enum WithData {
    /// A plain item
    Plain,
    /// An item with a value inside
    Carrying(i32),
}

/// Some items valued, some not
#[derive(Clone, Copy, FmuEnum)]
pub enum HalfValued {
    /// Valued
    A = 1,
    /// Not valued
    B,
}

/// No items at all
#[derive(Clone, Copy, FmuEnum)]
pub enum Empty {}

/// Not an enum
#[derive(Clone, Copy, FmuEnum)]
pub struct NotAnEnum {
    x: i32,
}

/// A type without #[derive(FmuEnum)]
#[derive(Clone, Copy, Default, Serialize, Deserialize)]
pub struct Plain;

/// A model
#[derive(Clone, Default, Serialize, Deserialize, FmuModel)]
pub struct M {
    /// A state
    #[variable(causality = output, state, unit = "1")]
    x: f64,
    /// A parameter of a type that is no enumeration
    #[variable(causality = parameter)]
    p: Plain,
}

impl Continuous for M {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = -self.x;
    }
}

fn main() {}
