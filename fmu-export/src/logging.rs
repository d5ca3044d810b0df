//! Log categories, and the filter between the instance and the host's logger.

/// fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
    /// fmi2Pending.
    Pending = 5,
}

/// A log category of LogCategories.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Category {
    /// Messages with status fmi2Warning.
    StatusWarning,
    /// Messages with status fmi2Discard.
    StatusDiscard,
    /// Messages with status fmi2Error.
    StatusError,
    /// Messages with status fmi2Fatal.
    StatusFatal,
    /// Every API call with its arguments.
    Calls,
    /// What the built-in solver did in each communication step.
    Solver,
}

impl Category {
    /// Every category.
    pub const ALL: [Category; 6] = [
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
        Category::Calls,
        Category::Solver,
    ];

    /// Name in LogCategories.
    pub fn name(self) -> &'static str {
        match self {
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::Calls => "logCalls",
            Category::Solver => "logSolver",
        }
    }

    /// Description in LogCategories.
    pub fn description(self) -> &'static str {
        match self {
            Category::StatusWarning => "Warnings (always logged)",
            Category::StatusDiscard => "Discarded steps (always logged)",
            Category::StatusError => "Errors: what was wrong with which value (always logged)",
            Category::StatusFatal => "Fatal errors (always logged)",
            Category::Calls => "Every API call with its arguments (when debug logging is on)",
            Category::Solver => {
                "The built-in solver's work in each step: steps accepted and rejected, \
                 evaluations, events located (when debug logging is on)"
            }
        }
    }

    /// The category of a status message.
    pub fn of_status(status: Status) -> Category {
        match status {
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Fatal => Category::StatusFatal,
            _ => Category::StatusError,
        }
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

/// The name that enables every category.
pub const LOG_ALL: &str = "logAll";

/// Where log lines go: the host's logger, behind the ABI.
pub trait LogSink {
    /// Emits one message.
    fn emit(&self, status: Status, category: &str, message: &str);
}

/// Filters messages by the debug-logging settings and forwards them to the sink.
pub struct Logger {
    sink: Box<dyn LogSink>,
    debug_on: bool,
    enabled: u8,
}

impl Logger {
    /// A logger with debug logging `on` for every category, or off.
    pub fn new(sink: Box<dyn LogSink>, on: bool) -> Self {
        Logger {
            sink,
            debug_on: on,
            enabled: u8::MAX,
        }
    }

    /// fmi2SetDebugLogging: `categories` empty means all of them; an unknown name is refused and
    /// nothing changes.
    pub fn configure(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut enabled = 0u8;
        for name in categories {
            if *name == LOG_ALL {
                enabled = u8::MAX;
                continue;
            }
            match Category::ALL.iter().find(|c| c.name() == *name) {
                Some(c) => enabled |= c.bit(),
                None => {
                    let known: Vec<&str> = Category::ALL.iter().map(|c| c.name()).collect();
                    return Err(format!(
                        "unknown log category '{name}'; known: {}, {LOG_ALL}",
                        known.join(", ")
                    ));
                }
            }
        }
        self.debug_on = on;
        self.enabled = if categories.is_empty() {
            u8::MAX
        } else {
            enabled
        };
        Ok(())
    }

    /// Whether API calls are being logged.
    pub fn logs_calls(&self) -> bool {
        self.logs(Category::Calls)
    }

    /// Whether a debug category is being logged.
    #[inline]
    pub fn logs(&self, category: Category) -> bool {
        self.debug_on && self.enabled & category.bit() != 0
    }

    /// A status message: warnings, discards, errors and fatal errors are always logged.
    pub fn status(&self, status: Status, message: &str) {
        self.sink
            .emit(status, Category::of_status(status).name(), message);
    }

    /// A call trace line, if calls are being logged.
    pub fn call(&self, message: impl FnOnce() -> String) {
        self.debug(Category::Calls, message);
    }

    /// A line of a debug category (calls, solver), if it is being logged.
    pub fn debug(&self, category: Category, message: impl FnOnce() -> String) {
        if self.logs(category) {
            self.sink.emit(Status::Ok, category.name(), &message());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    type Lines = Rc<RefCell<Vec<(Status, String, String)>>>;

    struct Capture(Lines);

    impl LogSink for Capture {
        fn emit(&self, status: Status, category: &str, message: &str) {
            self.0
                .borrow_mut()
                .push((status, category.into(), message.into()));
        }
    }

    fn logger(on: bool) -> (Logger, Lines) {
        let lines: Lines = Rc::default();
        (Logger::new(Box::new(Capture(lines.clone())), on), lines)
    }

    #[test]
    fn errors_always_calls_only_when_enabled() {
        let (mut l, lines) = logger(false);
        l.call(|| "call".into());
        l.status(Status::Error, "bad");
        assert_eq!(lines.borrow().len(), 1);
        assert_eq!(lines.borrow()[0].1, "logStatusError");
        l.configure(true, &["logStatusError"]).unwrap();
        l.call(|| "call".into());
        assert_eq!(lines.borrow().len(), 1);
        l.configure(true, &["logCalls"]).unwrap();
        l.call(|| "call".into());
        assert_eq!(
            lines.borrow()[1],
            (Status::Ok, "logCalls".into(), "call".into())
        );
        l.configure(true, &[LOG_ALL]).unwrap();
        assert!(l.logs_calls());
        l.configure(true, &[]).unwrap();
        assert!(l.logs_calls());
    }

    #[test]
    fn unknown_category_is_refused_and_changes_nothing() {
        let (mut l, _) = logger(true);
        let e = l.configure(false, &["logCalls", "logNope"]).unwrap_err();
        assert!(e.contains("'logNope'"), "{e}");
        assert!(l.logs_calls());
    }
}
