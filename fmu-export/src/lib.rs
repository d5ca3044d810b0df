//! Generic FMI 2.0 and FMI 3.0 Model Exchange and Co-Simulation machinery for any Rust model: the
//! variable table ([`model`]), the modelDescriptions of both standards derived from it
//! ([`describe`]), the instance with its state machines, argument checks and FMU states
//! ([`instance`], [`state_machine`]), logging ([`logging`]), the C entry points of both standards
//! ([`abi`], [`abi::fmi3`], [`export_fmu!`]) and the documentation page ([`docs`]); the packager is
//! the crate cargo-fmu, which no FMU links.
//! It knows nothing of any particular model. `#[derive(FmuModel)]` writes the variable table and
//! the hooks from a plain struct ([`derive`](mod@derive): the attributes, the built-in solver, serde states).
//!
//! A model in a few lines, run here as Rust; `cargo fmu build` in its crate (a `cdylib`, made by
//! `cargo fmu new`) packages the same code as FMI 2.0 and FMI 3.0 FMUs:
//!
//! ```
//! use fmu_export::derive::Continuous;
//! use fmu_export::{export_fmu, FmuModel};
//! use serde::{Deserialize, Serialize};
//!
//! /// A first-order lag: der(y) = (u - y) / tau
//! #[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
//! pub struct Lag {
//!     /// The output, which follows the input
//!     #[variable(causality = output, state, unit = "1", start = 0.0)]
//!     y: f64,
//!     /// The input
//!     #[variable(causality = input, unit = "1", start = 1.0)]
//!     u: f64,
//!     /// The time constant
//!     #[variable(causality = parameter, unit = "s", min = 0.0, min_exclusive, start = 0.5)]
//!     tau: f64,
//! }
//!
//! impl Continuous for Lag {
//!     fn derivatives(&self, der: &mut [f64]) {
//!         der[0] = (self.u - self.y) / self.tau;
//!     }
//! }
//!
//! // Both standards' C entry points, for the FMU's binary.
//! export_fmu!(Lag);
//!
//! # fn main() {
//! // The description is written from the variable table the derive made: der(y) is a row too.
//! let xml = fmu_export::describe::description_xml::<Lag>().unwrap();
//! assert!(xml.contains(r#"name="der(y)""#) && xml.contains(r#"unit="s""#));
//! // One Co-Simulation step of 1 s by the built-in solver against y = 1 - exp(-t / tau).
//! let mut lag = Lag::instantiate(None).unwrap();
//! lag.do_step(0.0, 1.0, &[]).unwrap();
//! assert!((lag.y - (1.0 - (-2.0f64).exp())).abs() < 1e-6);
//! # }
//! ```

pub mod abi;
pub mod bytes;
pub mod derive;
pub mod describe;
pub mod docs;
mod export;
pub mod instance;
pub mod logging;
pub mod model;
pub mod resources;
pub mod stamp;
pub mod state_machine;

/// `#[derive(FmuEnum)]`: a fieldless enum as an FMI enumeration (see [`FmuEnum`]).
pub use fmu_derive::FmuEnum;
/// `#[derive(FmuModel)]`: see [`derive`](mod@derive).
pub use fmu_derive::FmuModel;
pub use model::{
    BaseType, Capabilities, EnumItem, EnumType, Experiment, FmuEnum, FmuModel, Lower, ModelError,
    ModelInfo, ModelResult, Once, SolverMemory, SolverStatistics, Value, Variable,
};
pub use model_description::{Causality, DependencyKind, Initial, Variability};
