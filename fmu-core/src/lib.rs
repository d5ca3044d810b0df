//! Physics and design analysis of the relaxation-type (Zener) quarter car of Thite, Coleman, Doody
//! and Fisher, "Experimentally validated dynamic results of a relaxation-type quarter car suspension
//! with an adjustable damper".
//!
//! The crate knows nothing of FMI: plain types and `Result`s. Layout:
//! - [`params`]: the parameters (Table 1 defaults) and their validation;
//! - [`model`]: the linear state-space model and its outputs;
//! - [`stepper`]: exact zero- and first-order-hold time stepping;
//! - [`damper`], [`piecewise`]: the adjustable nonlinear shock absorber and its stepping;
//! - [`frequency`]: transfer functions and the paper's closed forms (eqs 5-13, eq 11 corrected);
//! - [`modal`]: eigenvalue modal analysis (eq 14) and the exact optimal damping;
//! - [`analysis`]: the design summary;
//! - [`sim`]: a quarter car in time.

pub mod analysis;
pub mod damper;
pub mod frequency;
pub mod modal;
pub mod model;
pub mod params;
pub mod piecewise;
pub mod sim;
pub mod stepper;

pub use analysis::DesignAnalysis;
pub use model::{Input, Output, Outputs, State, StateSpace};
pub use params::{Configuration, ParamError, Params, Rule};
pub use sim::QuarterCar;
pub use stepper::{Discretization, ExactStepper, StepError};
