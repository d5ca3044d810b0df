//! Everything that can go wrong between a host and an FMU, each case naming the value and the rule.

use crate::log::{LogLine, Status};
use std::fmt;
use std::path::PathBuf;

/// An FMU that could not be loaded, a call the host refused before making it, or a call the FMU
/// answered with a status other than OK.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// The archive could not be read or unpacked.
    Archive {
        /// The `.fmu` file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// modelDescription.xml is missing or not a valid description of the FMI version it declares.
    Description {
        /// The file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// The FMU does not offer the interface asked for.
    NoInterface {
        /// The model's name.
        model: String,
        /// "Co-Simulation" or "Model Exchange".
        interface: &'static str,
    },
    /// No binary for this platform, or the binary would not load.
    Binary {
        /// The binary looked for.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// The binary lacks a function the standard requires for the interface it declares.
    MissingFunction {
        /// The binary.
        path: PathBuf,
        /// The function.
        function: &'static str,
    },
    /// No variable of that name in the model description.
    UnknownVariable {
        /// The name asked for.
        name: String,
        /// The model's name.
        model: String,
    },
    /// A value reference that no variable of the type asked for has.
    UnknownReference {
        /// The value reference.
        value_reference: u32,
        /// The type asked for ("Real", "Float64", ...).
        expected: &'static str,
        /// The model's name.
        model: String,
    },
    /// A variable used as a type it does not have.
    WrongType {
        /// The variable.
        name: String,
        /// The type asked for.
        expected: &'static str,
        /// The variable's type.
        actual: &'static str,
    },
    /// A value slice whose length is not the number of values the references stand for (one
    /// per scalar, one per element of an FMI 3.0 array).
    LengthMismatch {
        /// The call.
        call: &'static str,
        /// How many references.
        references: usize,
        /// How many values they stand for.
        expected: usize,
        /// How many values were given (or room made for).
        values: usize,
    },
    /// An FMI 3.0 array used as a scalar, or an array whose size the host cannot tell.
    ArrayVariable {
        /// The variable.
        name: String,
        /// Its number of elements; `None` when a structural parameter the description does not
        /// resolve holds a dimension.
        elements: Option<usize>,
    },
    /// A string with an interior NUL byte, which C cannot receive.
    NulInString {
        /// What the string was for.
        what: &'static str,
        /// The string.
        value: String,
    },
    /// An FMU state used with an instance other than the one that made it.
    ForeignState {
        /// The call.
        call: &'static str,
    },
    /// The instantiation function returned NULL.
    Instantiation {
        /// The instance name.
        name: String,
        /// What the FMU logged while refusing.
        log: Vec<LogLine>,
    },
    /// A call that returned a status other than OK.
    Status {
        /// The FMI function.
        call: &'static str,
        /// Its status.
        status: Status,
        /// What the FMU logged during the call (the newest lines, see [`crate::KEPT_LINES`]).
        log: Vec<LogLine>,
    },
    /// A call not made because an earlier one returned Fatal: the standards allow no other call
    /// to the FMU after that (the instance is not freed either).
    AfterFatal {
        /// The call not made.
        call: &'static str,
        /// The call that returned Fatal.
        earlier: &'static str,
    },
    /// A simulation that cannot run as asked (see [`crate::simulation`]): a start value or input
    /// that is no value of its variable, a span or tolerance out of range, the solver failing.
    Simulation(String),
}

impl Error {
    /// The FMU's status, for [`Error::Status`].
    pub fn status(&self) -> Option<Status> {
        match self {
            Error::Status { status, .. } => Some(*status),
            _ => None,
        }
    }

    /// What the FMU logged about the failure (empty for errors found by the host).
    pub fn log(&self) -> &[LogLine] {
        match self {
            Error::Status { log, .. } | Error::Instantiation { log, .. } => log,
            _ => &[],
        }
    }
}

/// "an Integer", "a Real".
fn article(word: &str) -> &'static str {
    if word.starts_with(['A', 'E', 'I', 'O', 'U']) {
        "an"
    } else {
        "a"
    }
}

fn lines(f: &mut fmt::Formatter<'_>, log: &[LogLine]) -> fmt::Result {
    if log.is_empty() {
        return f.write_str(" (the FMU logged nothing)");
    }
    for line in log {
        write!(f, "\n  {line}")?;
    }
    Ok(())
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Archive { path, reason } => {
                write!(f, "{}: not a readable FMU archive: {reason}", path.display())
            }
            Error::Description { path, reason } => write!(f, "{}: {reason}", path.display()),
            Error::NoInterface { model, interface } => {
                write!(f, "{model} has no {interface} interface in its model description")
            }
            Error::Binary { path, reason } => write!(f, "{}: {reason}", path.display()),
            Error::MissingFunction { path, function } => write!(
                f,
                "{}: the binary does not export {function}, which its interface requires",
                path.display()
            ),
            Error::UnknownVariable { name, model } => {
                write!(f, "{model} has no variable named {name:?}")
            }
            Error::UnknownReference {
                value_reference,
                expected,
                model,
            } => write!(
                f,
                "{model} has no {expected} variable with value reference {value_reference}"
            ),
            Error::WrongType {
                name,
                expected,
                actual,
            } => write!(
                f,
                "{name} is {} {actual} variable, not {} {expected} one",
                article(actual),
                article(expected)
            ),
            Error::LengthMismatch {
                call,
                references,
                expected,
                values,
            } if expected == references => write!(
                f,
                "{call}: {references} value references but {values} values (one value per reference)"
            ),
            Error::LengthMismatch {
                call,
                references,
                expected,
                values,
            } => write!(
                f,
                "{call}: {references} value reference{} stand{} for {expected} values (an \
                 array's reference for each of its elements), but {values} values were given",
                if *references == 1 { "" } else { "s" },
                if *references == 1 { "s" } else { "" },
            ),
            Error::ArrayVariable {
                name,
                elements: Some(n),
            } => write!(
                f,
                "{name} is an array of {n} elements, not a scalar: read and set it whole (the \
                 *_array functions)"
            ),
            Error::ArrayVariable {
                name,
                elements: None,
            } => write!(
                f,
                "{name} is an array whose size a structural parameter holds that the model \
                 description does not resolve; this host cannot tell its number of values"
            ),
            Error::NulInString { what, value } => {
                write!(f, "{what} {value:?} contains a NUL byte, which C strings cannot")
            }
            Error::ForeignState { call } => write!(
                f,
                "{call}: the FMU state belongs to another instance (serialize it and deserialize it into this one)"
            ),
            Error::Instantiation { name, log } => {
                write!(f, "instantiating {name:?} failed (NULL instance)")?;
                lines(f, log)
            }
            Error::Status { call, status, log } => {
                write!(f, "{call} returned {status}")?;
                lines(f, log)
            }
            Error::AfterFatal { call, earlier } => write!(
                f,
                "{call} not called: {earlier} returned Fatal, after which the standard allows no \
                 other call to the FMU (the instance is left allocated)"
            ),
            Error::Simulation(reason) => f.write_str(reason),
        }
    }
}

impl std::error::Error for Error {}

impl Error {
    /// The error of an FMU that broke a call's contract (a value the standard does not define),
    /// as the host's own log line of that call.
    pub(crate) fn broken(call: &'static str, message: String) -> Error {
        Error::Status {
            call,
            status: Status::Error,
            log: vec![LogLine {
                status: Status::Error,
                category: "fmu-host".into(),
                message,
            }],
        }
    }
}
