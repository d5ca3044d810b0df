#![doc = include_str!("../README.md")]
//!
//! # The crate
//!
//! - [`Fmu`] (FMI 2.0) unpacks an archive to a temporary folder, parses modelDescription.xml with
//!   the model-description crate and loads the binary of each declared interface for this platform
//!   with libloading. [`fmi3::Fmu`] does the same for FMI 3.0.
//! - [`Instance`] is one instance: every call returns a `Result`; any status other than OK is an
//!   [`Error::Status`] carrying the lines the FMU logged during that call. Variables are set and
//!   read by name or by value reference, and the host checks the type (and that the reference
//!   exists) before calling: a wrong one is an [`Error`] naming it, and the FMU never sees it.
//! - Messages: every instance keeps what its FMU logged ([`Instance::log`]); a callback of the
//!   host's own ([`Options::on_message`]) sees each line as it comes. FMI 2.0's logger is
//!   variadic (printf-style); the crate formats the message with the C library's `vsnprintf`
//!   through a few instructions of assembly, so no C compiler is needed.
//! - [`simulation`] runs a whole simulation of either standard in any interface (Model
//!   Exchange integrated by the host, Scheduled Execution's partitions activated at their clocks'
//!   ticks, inputs from a table, every output of every type): what
//!   `cargo fmu simulate` is made of.
//! - The raw function table ([`Fmu::api`], [`Instance::raw`]) is there for what the safe API does
//!   not do on purpose: calling out of order, passing NULL, testing an FMU's refusals.
//!
//! The FMI 2.0 logger's assembly exists for x86_64 Linux (System V) and x86_64 Windows; elsewhere
//! the crate does not compile (and says why).

mod archive;
mod error;
pub mod fmi2;
pub mod fmi3;
mod instance;
mod loaded;
mod log;
pub mod simulation;
mod table;
mod variables;

pub use archive::fmi_version_of as fmi_version;
pub use error::Error;
pub use fmi2::{EventInfo, Fmu, Instance, State};
pub use loaded::exit_skipping_finalizers;
pub use log::{LogCallback, LogLine, LogStore, Status, KEPT_LINES};

/// The FMI interface an instance is made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Interface {
    /// Co-Simulation: the FMU integrates itself between communication points.
    CoSimulation,
    /// Model Exchange: the host integrates the FMU's derivatives.
    ModelExchange,
    /// Scheduled Execution (FMI 3.0): the host activates each model partition at its clock's
    /// ticks.
    ScheduledExecution,
}

impl Interface {
    /// The standard's name.
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
            Interface::ScheduledExecution => "Scheduled Execution",
        }
    }
}

/// How an instance is made.
#[derive(Default)]
pub struct Options {
    /// loggingOn: the FMU logs its debug categories (errors are logged regardless).
    pub logging_on: bool,
    /// visible.
    pub visible: bool,
    /// Called with every message the FMU logs, besides keeping it for errors and
    /// [`Instance::log`].
    pub on_message: Option<LogCallback>,
    /// The resource location handed to the FMU: by default the unpacked archive's resources
    /// folder, as a `file:` URI (FMI 2.0) or a path ending in a separator (FMI 3.0).
    pub resources: Option<String>,
    /// The GUID (FMI 2.0) or instantiation token (FMI 3.0): by default the model description's.
    pub token: Option<String>,
    /// FMI 3.0 Co-Simulation: eventModeUsed, the host handles events (and clocks) in Event Mode
    /// between steps.
    pub event_mode: bool,
}

/// A C string, or an error naming a string with an interior NUL.
pub(crate) fn c_string(what: &'static str, value: &str) -> Result<std::ffi::CString, Error> {
    std::ffi::CString::new(value).map_err(|_| Error::NulInString {
        what,
        value: value.to_string(),
    })
}
