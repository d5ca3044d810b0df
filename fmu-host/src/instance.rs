//! What an instance is the same way in both standards: the component pointer with its log, the
//! calls made through it turned into `Result`s, the FMU states, the Real arrays of Model
//! Exchange, and fmi2FreeInstance / fmi3FreeInstance on drop.

use crate::log::{LogLine, LogStore};
use crate::Error;
use std::cell::RefCell;
use std::ffi::{c_int, c_void};

/// A function that takes the component only (enter a mode, terminate, reset).
pub(crate) type Plain = unsafe extern "C" fn(*mut c_void) -> c_int;
/// A Model Exchange function that fills or reads an array of Reals.
pub(crate) type RealArray = unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> c_int;

/// The FMU state functions of a binary, with their names in its standard.
#[derive(Clone, Copy)]
pub(crate) struct StateFunctions {
    pub(crate) get: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int,
    pub(crate) set: unsafe extern "C" fn(*mut c_void, *mut c_void) -> c_int,
    pub(crate) free: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int,
    pub(crate) size: unsafe extern "C" fn(*mut c_void, *mut c_void, *mut usize) -> c_int,
    pub(crate) serialize: unsafe extern "C" fn(*mut c_void, *mut c_void, *mut u8, usize) -> c_int,
    pub(crate) deserialize:
        unsafe extern "C" fn(*mut c_void, *const u8, usize, *mut *mut c_void) -> c_int,
    /// get, set, size, serialize, deserialize.
    pub(crate) names: [&'static str; 5],
}

/// One live instance of either standard.
pub(crate) struct Core<'a> {
    pub(crate) component: *mut c_void,
    log: Box<LogStore>,
    fmi3: bool,
    states: StateFunctions,
    free_instance: unsafe extern "C" fn(*mut c_void),
    /// The call that returned Fatal, after which the standards allow no other call to the FMU,
    /// not even the one that frees the instance (FMI 2.0 section 2.1.3, FMI 3.0 section 2.2.3):
    /// the host refuses every later call itself and leaves the instance allocated.
    fatal: std::cell::Cell<Option<&'static str>>,
    /// The FMU (and so the binary) the instance borrows.
    _fmu: std::marker::PhantomData<&'a ()>,
}

/// A saved FMU state, freed on drop.
pub struct State<'i, 'a> {
    core: &'i Core<'a>,
    pointer: *mut c_void,
}

impl State<'_, '_> {
    /// The FMU's pointer, for raw calls.
    pub fn as_raw(&self) -> *mut c_void {
        self.pointer
    }

    /// The FMU's pointer; the state is no longer freed on drop (free it with
    /// fmi2FreeFMUstate / fmi3FreeFMUState, or let the instance's end free it).
    pub fn into_raw(self) -> *mut c_void {
        let pointer = self.pointer;
        std::mem::forget(self);
        pointer
    }
}

impl Drop for State<'_, '_> {
    fn drop(&mut self) {
        if self.core.fatal.get().is_some() {
            return;
        }
        let mut pointer = self.pointer;
        // SAFETY: the instance is live (borrowed) and the state is its own, freed only here.
        unsafe { (self.core.states.free)(self.core.component, &mut pointer) };
    }
}

impl std::fmt::Debug for State<'_, '_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("State")
            .field("pointer", &self.pointer)
            .finish_non_exhaustive()
    }
}

impl<'a> Core<'a> {
    /// Takes ownership of a component the binary returned (not NULL).
    pub(crate) fn new(
        component: *mut c_void,
        log: Box<LogStore>,
        fmi3: bool,
        states: StateFunctions,
        free_instance: unsafe extern "C" fn(*mut c_void),
    ) -> Core<'a> {
        Core {
            component,
            log,
            fmi3,
            states,
            free_instance,
            fatal: std::cell::Cell::new(None),
            _fmu: std::marker::PhantomData,
        }
    }

    /// The log store the FMU's callbacks write to.
    pub(crate) fn store(&self) -> &LogStore {
        &self.log
    }

    pub(crate) fn log(&self) -> Vec<LogLine> {
        self.log.all()
    }

    pub(crate) fn clear_log(&self) {
        self.log.clear()
    }

    /// Makes a call: a status other than OK is an error with the lines logged during it. After a
    /// call returned Fatal, none is made: each is an error naming that call.
    pub(crate) fn check(&self, call: &'static str, f: impl FnOnce() -> c_int) -> Result<(), Error> {
        if let Some(earlier) = self.fatal.get() {
            return Err(Error::AfterFatal { call, earlier });
        }
        let result = self.log.call(call, self.fmi3, f);
        if let Err(Error::Status {
            status: crate::log::Status::Fatal,
            ..
        }) = &result
        {
            self.fatal.set(Some(call));
        }
        result
    }

    pub(crate) fn plain(&self, call: &'static str, f: Plain) -> Result<(), Error> {
        // SAFETY: a live component; the function takes only it.
        self.check(call, || unsafe { f(self.component) })
    }

    pub(crate) fn array(
        &self,
        call: &'static str,
        f: RealArray,
        out: &mut [f64],
    ) -> Result<(), Error> {
        // SAFETY: a live component; `out` is writable for its length.
        self.check(call, || unsafe {
            f(self.component, out.as_mut_ptr(), out.len())
        })
    }

    pub(crate) fn set_array(
        &self,
        call: &'static str,
        f: unsafe extern "C" fn(*mut c_void, *const f64, usize) -> c_int,
        values: &[f64],
    ) -> Result<(), Error> {
        // SAFETY: a live component; `values` is readable for its length.
        self.check(call, || unsafe {
            f(self.component, values.as_ptr(), values.len())
        })
    }

    pub(crate) fn get_state(&self) -> Result<State<'_, 'a>, Error> {
        let mut pointer = std::ptr::null_mut();
        // SAFETY: a live component and a writable state pointer.
        self.check(self.states.names[0], || unsafe {
            (self.states.get)(self.component, &mut pointer)
        })?;
        Ok(State {
            core: self,
            pointer,
        })
    }

    fn own(&self, call: &'static str, state: &State<'_, '_>) -> Result<(), Error> {
        if state.core.component == self.component {
            Ok(())
        } else {
            Err(Error::ForeignState { call })
        }
    }

    pub(crate) fn set_state(&self, state: &State<'_, '_>) -> Result<(), Error> {
        let call = self.states.names[1];
        self.own(call, state)?;
        // SAFETY: a live component and one of its own states.
        self.check(call, || unsafe {
            (self.states.set)(self.component, state.pointer)
        })
    }

    pub(crate) fn serialize(&self, state: &State<'_, '_>) -> Result<Vec<u8>, Error> {
        self.own(self.states.names[3], state)?;
        let mut size = 0usize;
        // SAFETY: a live component, its own state and a writable size.
        self.check(self.states.names[2], || unsafe {
            (self.states.size)(self.component, state.pointer, &mut size)
        })?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` is writable for the size the FMU gave.
        self.check(self.states.names[3], || unsafe {
            (self.states.serialize)(self.component, state.pointer, bytes.as_mut_ptr(), size)
        })?;
        Ok(bytes)
    }

    pub(crate) fn deserialize(&self, bytes: &[u8]) -> Result<State<'_, 'a>, Error> {
        let mut pointer = std::ptr::null_mut();
        // SAFETY: a live component; `bytes` is readable for its length.
        self.check(self.states.names[4], || unsafe {
            (self.states.deserialize)(self.component, bytes.as_ptr(), bytes.len(), &mut pointer)
        })?;
        Ok(State {
            core: self,
            pointer,
        })
    }
}

impl Drop for Core<'_> {
    fn drop(&mut self) {
        if self.fatal.get().is_some() {
            // The standards forbid even fmiXFreeInstance after Fatal: the instance is leaked.
            return;
        }
        // SAFETY: the component is live and not used after this; its states borrowed it and are gone.
        unsafe { (self.free_instance)(self.component) }
    }
}

thread_local! {
    /// The raw values of Boolean reads (FMI 2.0's ints, FMI 3.0's C bools), kept between calls.
    static RAW_BOOLEANS: RefCell<Vec<c_int>> = const { RefCell::new(Vec::new()) };
}

/// `f` with a scratch buffer of at least `words` elements, this thread's from an earlier call:
/// a Boolean read into the caller's slice allocates nothing once the buffer has grown. (A call
/// made inside `f`, from a log callback, gets a buffer of its own.)
pub(crate) fn with_raw_booleans<R>(words: usize, f: impl FnOnce(&mut [c_int]) -> R) -> R {
    RAW_BOOLEANS.with(|cell| match cell.try_borrow_mut() {
        Ok(mut raw) => {
            if raw.len() < words {
                raw.resize(words, 0);
            }
            f(&mut raw[..words])
        }
        Err(_) => f(&mut vec![0; words]),
    })
}
