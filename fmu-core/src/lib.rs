//! Physics and design analysis of the relaxation-type (Zener) quarter car of Thite, Coleman, Doody
//! and Fisher, "Experimentally validated dynamic results of a relaxation-type quarter car suspension
//! with an adjustable damper".
//!
//! The crate knows nothing of FMI: plain types and `Result`s. Layout:
//! - [`params`]: the parameters (Table 1 defaults) and their validation;
//! - [`model`]: the linear state-space model and its outputs;
//! - [`stepper`]: exact zero- and first-order-hold time stepping;
//! - [`damper`], [`contact`], [`piecewise`]: the adjustable nonlinear shock absorber, tyre lift-off
//!   and the travel stops, and their stepping;
//! - [`frequency`]: transfer functions and the paper's closed forms (eqs 5-13, eq 11 corrected);
//! - [`modal`]: eigenvalue modal analysis (eq 14) and the exact optimal damping;
//! - [`analysis`]: the design summary;
//! - [`sim`]: a quarter car in time;
//! - [`road`]: ISO 8608 random road profiles under a car's four wheels.
//!
//! The paper's design question and a step response, from Rust:
//!
//! ```
//! use fmu_core::{Configuration, DesignAnalysis, Input, Output, Params, QuarterCar};
//!
//! // Table 1 on the paper's constrained rig (body fixed).
//! let table_1 = Params::default();
//! let design = DesignAnalysis::new(&table_1, Configuration::BodyFixed).unwrap();
//! // The eigenvalue optimum of the hub damping agrees with its closed form, (k_s + k_tm)
//! // sqrt(w_0 / w_inf^3) = 2478.7 N.s/m; eq 13 overestimates it (2879.7 N.s/m).
//! assert!((design.c_opt_exact / 2478.7 - 1.0).abs() < 1e-4);
//! assert!((design.c_opt_modal_closed_form / design.c_opt_exact - 1.0).abs() < 1e-6);
//! assert!((design.c_opt_closed_form / 2879.7 - 1.0).abs() < 1e-4);
//!
//! // The full quarter car on a 10 mm road step, exact 1 ms steps: after 3 s it rests on the road.
//! let mut car = QuarterCar::new(table_1, Configuration::BodyFree).unwrap();
//! let road = Input::new(0.01, 0.0);
//! for _ in 0..3000 {
//!     car.step_zoh(1e-3, &road).unwrap();
//! }
//! let out = car.outputs(&road);
//! assert!((out[Output::HubZ.index()] - 0.01).abs() < 1e-6);
//! assert!((out[Output::BodyZ.index()] - 0.01).abs() < 1e-6);
//! ```

pub mod analysis;
pub mod contact;
pub mod damper;
pub mod frequency;
pub mod modal;
pub mod model;
pub mod params;
pub mod piecewise;
pub mod road;
pub mod sim;
pub mod stepper;

pub use analysis::DesignAnalysis;
pub use contact::{Contacts, Stop, StopSide};
pub use model::{Input, Output, Outputs, State, StateSpace};
pub use params::{Configuration, ParamError, Params, Rule};
pub use sim::QuarterCar;
pub use stepper::{Discretization, ExactStepper, StepError};
