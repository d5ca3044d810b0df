//! Generic FMI 2.0 and FMI 3.0 Model Exchange and Co-Simulation machinery for any Rust model: the
//! variable table ([`model`]), the modelDescriptions of both standards derived from it
//! ([`describe`]), the instance with its state machines, argument checks and FMU states
//! ([`instance`], [`state_machine`]), logging ([`logging`]), the C entry points of both standards
//! ([`abi`], [`abi::fmi3`], [`export_fmu!`]) and the documentation page ([`docs`]); the packager is
//! the crate cargo-fmu, which no FMU links.
//! It knows nothing of any particular model. `#[derive(FmuModel)]` writes the variable table and
//! the hooks from a plain struct ([`derive`](mod@derive): the attributes, the built-in solver, serde states).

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
