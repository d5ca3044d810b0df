//! What an FMU logs, kept per instance: the lines an error carries and the host's own callback.

use std::collections::VecDeque;
use std::fmt;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

/// The status of an FMI call or of a logged message (fmi2Status, fmi3Status).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// fmi2OK / fmi3OK.
    Ok,
    /// fmi2Warning / fmi3Warning.
    Warning,
    /// fmi2Discard / fmi3Discard.
    Discard,
    /// fmi2Error / fmi3Error.
    Error,
    /// fmi2Fatal / fmi3Fatal.
    Fatal,
    /// fmi2Pending (FMI 2.0 asynchronous steps only).
    Pending,
    /// A number the standard does not define.
    Other(i32),
}

impl Status {
    /// The status of an fmi2Status or fmi3Status number.
    pub fn from_raw(raw: i32, fmi3: bool) -> Status {
        match (raw, fmi3) {
            (0, _) => Status::Ok,
            (1, _) => Status::Warning,
            (2, _) => Status::Discard,
            (3, _) => Status::Error,
            (4, _) => Status::Fatal,
            (5, false) => Status::Pending,
            (n, _) => Status::Other(n),
        }
    }

    /// The number FMI gives it.
    pub fn raw(self) -> i32 {
        match self {
            Status::Ok => 0,
            Status::Warning => 1,
            Status::Discard => 2,
            Status::Error => 3,
            Status::Fatal => 4,
            Status::Pending => 5,
            Status::Other(n) => n,
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("OK"),
            Status::Warning => f.write_str("Warning"),
            Status::Discard => f.write_str("Discard"),
            Status::Error => f.write_str("Error"),
            Status::Fatal => f.write_str("Fatal"),
            Status::Pending => f.write_str("Pending"),
            Status::Other(n) => write!(f, "status {n} (not defined by FMI)"),
        }
    }
}

/// One message an FMU logged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    /// The message's status.
    pub status: Status,
    /// Its category (one of the model description's log categories, or the FMU's own).
    pub category: String,
    /// The text, formatted (FMI 2.0 passes a printf format and its arguments).
    pub message: String,
}

impl fmt::Display for LogLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}] {}: {}", self.status, self.category, self.message)
    }
}

/// The host's own handler of log messages: called for every line, on the thread the FMU logs from.
pub type LogCallback = Box<dyn Fn(&LogLine) + Send + Sync>;

/// How many lines an instance keeps; older ones are dropped (an instance logging every call for a
/// long run would otherwise grow without bound). The lines of a failed call are the newest.
pub const KEPT_LINES: usize = 4096;

/// The log an instance's logger callback writes to: every [`crate::Instance`] has one. For a raw
/// fmi2Instantiate of your own, make one and pass [`LogStore::environment`] as the callbacks'
/// componentEnvironment with [`crate::fmi2::abi::logger`] as their logger. Boxed, so that address
/// stays fixed; it must outlive the instance.
pub struct LogStore {
    lines: Mutex<VecDeque<LogLine>>,
    /// Lines ever received: read before each call, so a failed call's lines are those after it
    /// (one relaxed load on the path that succeeds, no lock).
    received: AtomicU64,
    callback: Option<LogCallback>,
    /// Set by an FMI 3.0 Scheduled Execution FMU's fmi3ClockUpdateCallback (its environment is
    /// this store): an output clock ticked or a countdown clock's interval is known.
    clock_update: AtomicBool,
}

impl LogStore {
    /// A new empty log; `callback` sees every line as it arrives.
    pub fn new(callback: Option<LogCallback>) -> Box<LogStore> {
        Box::new(LogStore {
            lines: Mutex::new(VecDeque::new()),
            received: AtomicU64::new(0),
            callback,
            clock_update: AtomicBool::new(false),
        })
    }

    /// Takes one message; never panics (it runs inside the FMU's call, behind the C ABI).
    pub(crate) fn receive(&self, line: LogLine) {
        if let Some(callback) = &self.callback {
            // A panicking handler must not unwind into the FMU: the line is still kept.
            let _ = catch_unwind(AssertUnwindSafe(|| callback(&line)));
        }
        let mut lines = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        if lines.len() == KEPT_LINES {
            lines.pop_front();
        }
        lines.push_back(line);
        self.received.fetch_add(1, Ordering::Release);
    }

    /// A mark to pass to [`LogStore::since`].
    pub(crate) fn mark(&self) -> u64 {
        self.received.load(Ordering::Acquire)
    }

    /// Makes an FMI call: a status other than OK (0) is an error carrying the lines logged
    /// during the call.
    pub(crate) fn call(
        &self,
        call: &'static str,
        fmi3: bool,
        f: impl FnOnce() -> std::ffi::c_int,
    ) -> Result<(), crate::Error> {
        let mark = self.mark();
        let status = f();
        if status == 0 {
            Ok(())
        } else {
            Err(crate::Error::Status {
                call,
                status: Status::from_raw(status, fmi3),
                log: self.since(mark),
            })
        }
    }

    /// The lines received after `mark` (as many as are still kept).
    pub(crate) fn since(&self, mark: u64) -> Vec<LogLine> {
        let lines = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        let new = self.received.load(Ordering::Acquire).saturating_sub(mark);
        let new = usize::try_from(new).unwrap_or(usize::MAX).min(lines.len());
        lines.iter().skip(lines.len() - new).cloned().collect()
    }

    /// Records the FMU's clock update (fmi3ClockUpdateCallback).
    pub(crate) fn clock_update(&self) {
        self.clock_update.store(true, Ordering::Release);
    }

    /// Whether the FMU called fmi3ClockUpdateCallback since the last time this was asked.
    pub(crate) fn take_clock_update(&self) -> bool {
        self.clock_update.swap(false, Ordering::AcqRel)
    }

    /// The componentEnvironment pointer that makes the logger write here.
    pub fn environment(&self) -> *mut std::ffi::c_void {
        self as *const LogStore as *mut std::ffi::c_void
    }

    /// Every line kept (the newest [`KEPT_LINES`]).
    pub fn all(&self) -> Vec<LogLine> {
        let lines = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        lines.iter().cloned().collect()
    }

    /// Forgets the kept lines.
    pub fn clear(&self) {
        self.lines.lock().unwrap_or_else(|p| p.into_inner()).clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: usize) -> LogLine {
        LogLine {
            status: Status::Ok,
            category: "c".into(),
            message: n.to_string(),
        }
    }

    #[test]
    fn a_calls_lines_are_those_after_its_mark_and_old_lines_are_dropped() {
        let store = LogStore::new(None);
        store.receive(line(0));
        let mark = store.mark();
        store.receive(line(1));
        store.receive(line(2));
        let since: Vec<String> = store.since(mark).into_iter().map(|l| l.message).collect();
        assert_eq!(since, ["1", "2"]);
        for n in 3..KEPT_LINES + 10 {
            store.receive(line(n));
        }
        assert_eq!(store.all().len(), KEPT_LINES);
        assert_eq!(store.since(0).len(), KEPT_LINES, "only what is kept");
        assert_eq!(store.all()[0].message, "10");
    }

    #[test]
    fn a_panicking_callback_loses_no_line() {
        let store = LogStore::new(Some(Box::new(|_| panic!("handler bug"))));
        store.receive(line(7));
        assert_eq!(store.all(), [line(7)]);
    }

    #[test]
    fn statuses_round_trip() {
        for raw in 0..7 {
            assert_eq!(Status::from_raw(raw, false).raw(), raw);
            assert_eq!(Status::from_raw(raw, true).raw(), raw);
        }
        assert_eq!(Status::from_raw(5, true), Status::Other(5));
    }
}
