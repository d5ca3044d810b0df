//! A Rust FMI 2.0 host (Co-Simulation and Model Exchange), as an outside user would write one: it unzips a `.fmu`, reads
//! modelDescription.xml, loads the binary with libloading and calls it through the C ABI. The types
//! here are written from the standard's headers, independently of fmu-export's.
//!
//! Used by the integration tests in `tests/tests` and by the examples' masters.

#![allow(non_camel_case_types)] // The standard's C type names.

use model_description::ModelDescription;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// fmi2Status as an int.
pub type fmi2Status = c_int;
/// fmi2OK.
pub const OK: fmi2Status = 0;
/// fmi2Warning.
pub const WARNING: fmi2Status = 1;
/// fmi2Error.
pub const ERROR: fmi2Status = 3;
/// fmi2Fatal.
pub const FATAL: fmi2Status = 4;
/// fmi2Component.
pub type Component = *mut c_void;
/// fmi2FMUstate.
pub type FmuState = *mut c_void;
/// fmi2ValueReference.
pub type Vr = c_uint;

/// fmi2CallbackFunctions, as in fmi2FunctionTypes.h.
#[repr(C)]
pub struct CallbackFunctions {
    /// The variadic logger (the C function `fmu_test_logger`, or NULL).
    pub logger: *const c_void,
    /// calloc.
    pub allocate_memory: *const c_void,
    /// free.
    pub free_memory: *const c_void,
    /// Unused.
    pub step_finished: *const c_void,
    /// Handed back to the logger: here, the instance's log buffer.
    pub component_environment: *mut c_void,
}

extern "C" {
    /// The printf-style logger of tests/c/logger.c, which formats and calls [`fmu_test_log_sink`].
    fn fmu_test_logger();
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// The address of the C logger callback, for tests that build their own callback structs.
pub fn c_logger() -> *const c_void {
    fmu_test_logger as *const c_void
}

/// One logged message.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    /// fmi2Status of the message.
    pub status: fmi2Status,
    /// Its category.
    pub category: String,
    /// Its text.
    pub message: String,
}

/// The messages of one instance.
#[derive(Debug, Default)]
pub struct LogBuffer(pub Mutex<Vec<LogLine>>);

/// Receives every formatted message from the C logger.
///
/// # Safety
/// `env` is NULL or a `LogBuffer` of a live [`Instance`]; the strings are NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmu_test_log_sink(
    env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: non-NULL and NUL-terminated by this function's contract.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: `env` is NULL or the LogBuffer that `Instance` boxed and keeps alive.
    if let Some(buffer) = unsafe { env.cast::<LogBuffer>().as_ref() } {
        let line = LogLine {
            status,
            category: text(category),
            message: text(message),
        };
        if let Ok(mut lines) = buffer.0.lock() {
            lines.push(line);
        }
    }
}

macro_rules! api {
    ($($name:ident: fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// Every FMI 2.0 function of a loaded binary.
        #[allow(non_snake_case, missing_docs)]
        pub struct Api {
            $(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl Api {
            /// Looks every symbol up; a missing one is an error naming it.
            ///
            /// # Safety
            /// The library is an FMI 2.0 binary whose symbols have the standard's signatures.
            unsafe fn load(lib: &libloading::Library) -> Result<Api, String> {
                Ok(Api {
                    $($name: {
                        // SAFETY: by this function's contract the symbol has this signature.
                        let s: libloading::Symbol<unsafe extern "C" fn($($arg),*) $(-> $ret)?> =
                            unsafe { lib.get(concat!(stringify!($name), "\0").as_bytes()) }
                                .map_err(|e| format!("missing symbol {}: {e}", stringify!($name)))?;
                        *s
                    },)*
                })
            }
        }
    };
}

api! {
    fmi2GetTypesPlatform: fn() -> *const c_char;
    fmi2GetVersion: fn() -> *const c_char;
    fmi2SetDebugLogging: fn(Component, c_int, usize, *const *const c_char) -> fmi2Status;
    fmi2Instantiate: fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> Component;
    fmi2FreeInstance: fn(Component);
    fmi2SetupExperiment: fn(Component, c_int, f64, f64, c_int, f64) -> fmi2Status;
    fmi2EnterInitializationMode: fn(Component) -> fmi2Status;
    fmi2ExitInitializationMode: fn(Component) -> fmi2Status;
    fmi2Terminate: fn(Component) -> fmi2Status;
    fmi2Reset: fn(Component) -> fmi2Status;
    fmi2GetReal: fn(Component, *const Vr, usize, *mut f64) -> fmi2Status;
    fmi2GetInteger: fn(Component, *const Vr, usize, *mut c_int) -> fmi2Status;
    fmi2GetBoolean: fn(Component, *const Vr, usize, *mut c_int) -> fmi2Status;
    fmi2GetString: fn(Component, *const Vr, usize, *mut *const c_char) -> fmi2Status;
    fmi2SetReal: fn(Component, *const Vr, usize, *const f64) -> fmi2Status;
    fmi2SetInteger: fn(Component, *const Vr, usize, *const c_int) -> fmi2Status;
    fmi2SetBoolean: fn(Component, *const Vr, usize, *const c_int) -> fmi2Status;
    fmi2SetString: fn(Component, *const Vr, usize, *const *const c_char) -> fmi2Status;
    fmi2GetFMUstate: fn(Component, *mut FmuState) -> fmi2Status;
    fmi2SetFMUstate: fn(Component, FmuState) -> fmi2Status;
    fmi2FreeFMUstate: fn(Component, *mut FmuState) -> fmi2Status;
    fmi2SerializedFMUstateSize: fn(Component, FmuState, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstate: fn(Component, FmuState, *mut c_char, usize) -> fmi2Status;
    fmi2DeSerializeFMUstate: fn(Component, *const c_char, usize, *mut FmuState) -> fmi2Status;
    fmi2GetDirectionalDerivative: fn(Component, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> fmi2Status;
    fmi2SetRealInputDerivatives: fn(Component, *const Vr, usize, *const c_int, *const f64) -> fmi2Status;
    fmi2GetRealOutputDerivatives: fn(Component, *const Vr, usize, *const c_int, *mut f64) -> fmi2Status;
    fmi2DoStep: fn(Component, f64, f64, c_int) -> fmi2Status;
    fmi2CancelStep: fn(Component) -> fmi2Status;
    fmi2GetStatus: fn(Component, c_int, *mut c_int) -> fmi2Status;
    fmi2GetRealStatus: fn(Component, c_int, *mut f64) -> fmi2Status;
    fmi2GetIntegerStatus: fn(Component, c_int, *mut c_int) -> fmi2Status;
    fmi2GetBooleanStatus: fn(Component, c_int, *mut c_int) -> fmi2Status;
    fmi2GetStringStatus: fn(Component, c_int, *mut *const c_char) -> fmi2Status;
    fmi2EnterEventMode: fn(Component) -> fmi2Status;
    fmi2NewDiscreteStates: fn(Component, *mut EventInfo) -> fmi2Status;
    fmi2EnterContinuousTimeMode: fn(Component) -> fmi2Status;
    fmi2CompletedIntegratorStep: fn(Component, c_int, *mut c_int, *mut c_int) -> fmi2Status;
    fmi2SetTime: fn(Component, f64) -> fmi2Status;
    fmi2SetContinuousStates: fn(Component, *const f64, usize) -> fmi2Status;
    fmi2GetDerivatives: fn(Component, *mut f64, usize) -> fmi2Status;
    fmi2GetEventIndicators: fn(Component, *mut f64, usize) -> fmi2Status;
    fmi2GetContinuousStates: fn(Component, *mut f64, usize) -> fmi2Status;
    fmi2GetNominalsOfContinuousStates: fn(Component, *mut f64, usize) -> fmi2Status;
}

/// fmi2EventInfo, as in fmi2FunctionTypes.h.
#[repr(C)]
#[derive(Debug, Default, Clone, Copy)]
pub struct EventInfo {
    /// newDiscreteStatesNeeded.
    pub new_discrete_states_needed: c_int,
    /// terminateSimulation.
    pub terminate_simulation: c_int,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_changed: c_int,
    /// valuesOfContinuousStatesChanged.
    pub values_changed: c_int,
    /// nextEventTimeDefined.
    pub next_event_time_defined: c_int,
    /// nextEventTime.
    pub next_event_time: f64,
}

/// fmi2ModelExchange.
pub const MODEL_EXCHANGE: c_int = 0;
/// fmi2CoSimulation.
pub const CO_SIMULATION: c_int = 1;

/// An unpacked and loaded FMU.
pub struct Fmu {
    /// Every entry point.
    pub api: Api,
    /// The parsed modelDescription.xml.
    pub description: ModelDescription,
    /// The unpacked folder.
    pub dir: tempfile::TempDir,
    /// The binary's path.
    pub binary: PathBuf,
    _lib: libloading::Library,
}

/// valgrind memcheck as the C host tests run it: an error or a definite or indirect leak fails.
pub const VALGRIND: [&str; 5] = [
    "valgrind",
    "--error-exitcode=99",
    "--leak-check=full",
    "--show-leak-kinds=definite,indirect",
    "--errors-for-leak-kinds=definite,indirect",
];

/// Asserts that a C host run under [`VALGRIND`] found no memory error, lost nothing, and that the
/// host's own checks all passed.
pub fn assert_valgrind_clean(out: &std::process::Output) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "valgrind found errors (exit {:?}):\n{stderr}\n{stdout}",
        out.status.code()
    );
    assert!(stderr.contains("ERROR SUMMARY: 0 errors"), "{stderr}");
    assert!(
        stderr.contains("definitely lost: 0 bytes") || stderr.contains("no leaks are possible"),
        "{stderr}"
    );
    assert!(stdout.contains(", 0 failed"), "{stdout}");
}

/// The number a C host printed on the line `name value` (`name` with its trailing space).
pub fn printed_value(stdout: &str, name: &str) -> f64 {
    stdout
        .lines()
        .find_map(|l| {
            l.strip_prefix(name)
                .map(|v| v.trim().parse().expect("a number"))
        })
        .unwrap_or_else(|| panic!("no {name} in {stdout}"))
}

/// The command that runs `exe`, under `runner` (a program and its options, such as [`VALGRIND`])
/// unless it is empty.
pub fn program(exe: &str, runner: &[&str]) -> std::process::Command {
    match runner.split_first() {
        Some((tool, args)) => {
            let mut c = std::process::Command::new(tool);
            c.args(args).arg(exe);
            c
        }
        None => std::process::Command::new(exe),
    }
}

/// The FMI 2.0 C host's command for `fmu` (tests/c/host.c), optionally under `runner` (valgrind
/// and its options).
pub fn c_host(fmu: &Fmu, runner: &[&str]) -> std::process::Command {
    let mut cmd = program(env!("C_HOST"), runner);
    cmd.arg(&fmu.binary)
        .arg(&fmu.description.guid)
        .arg(fmu.resource_uri())
        .arg(fmu.vr("road.z").to_string())
        .arg(fmu.vr("hub.z").to_string())
        .arg(fmu.vr("body.z").to_string());
    cmd
}

/// Where the packager writes the FMUs: `<workspace>/target/fmu`.
pub fn fmu_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu")
}

impl Fmu {
    /// Loads `<target>/fmu/<name>.fmu`, failing with the command that builds it.
    pub fn packaged(name: &str) -> Fmu {
        let path = fmu_dir().join(format!("{name}.fmu"));
        Fmu::load(&path).unwrap_or_else(|e| {
            panic!("{e}\n(build the FMUs first: cargo run --release -p cargo-fmu -- build)")
        })
    }

    /// Unzips and loads an FMU archive.
    pub fn load(path: &Path) -> Result<Fmu, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", path.display()))?;
        let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
        zip.extract(dir.path()).map_err(|e| e.to_string())?;
        let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))
            .map_err(|e| format!("modelDescription.xml: {e}"))?;
        let description = model_description::from_xml(&xml).map_err(|e| e.to_string())?;
        let id = description
            .co_simulation
            .as_ref()
            .ok_or("no CoSimulation element")?
            .model_identifier
            .clone();
        let binary = dir.path().join(format!("binaries/linux64/{id}.so"));
        // SAFETY: loading an FMU binary runs its initializers, which the FMU's author controls; these
        // tests load only this project's FMUs.
        let lib = unsafe { libloading::Library::new(&binary) }
            .map_err(|e| format!("{}: {e}", binary.display()))?;
        // SAFETY: an FMI 2.0 binary exports the standard's functions with the standard's signatures.
        let api = unsafe { Api::load(&lib) }?;
        Ok(Fmu {
            api,
            description,
            dir,
            binary,
            _lib: lib,
        })
    }

    /// The value reference of a variable, by name.
    pub fn vr(&self, name: &str) -> Vr {
        self.description
            .value_reference(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }

    /// The `file:` URI of the unpacked resources folder.
    pub fn resource_uri(&self) -> String {
        format!("file://{}/resources", self.dir.path().display())
    }

    /// Instantiates for Co-Simulation with the right GUID and a capturing logger.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Instance<'_> {
        self.try_instantiate(name, &self.description.guid, CO_SIMULATION, logging_on)
            .expect("instantiation succeeds")
    }

    /// Instantiates for Model Exchange with the right GUID and a capturing logger.
    pub fn instantiate_me(&self, name: &str) -> Instance<'_> {
        self.try_instantiate(name, &self.description.guid, MODEL_EXCHANGE, false)
            .expect("instantiation succeeds")
    }

    /// Instantiates with the given GUID and fmuType; `Err` holds what was logged.
    pub fn try_instantiate(
        &self,
        name: &str,
        guid: &str,
        fmu_type: c_int,
        logging_on: bool,
    ) -> Result<Instance<'_>, Vec<LogLine>> {
        self.try_instantiate_at(name, guid, fmu_type, logging_on, &self.resource_uri())
    }

    /// Instantiates for Co-Simulation with the resource location `uri`.
    pub fn try_instantiate_with_uri(
        &self,
        name: &str,
        uri: &str,
    ) -> Result<Instance<'_>, Vec<LogLine>> {
        self.try_instantiate_at(name, &self.description.guid, CO_SIMULATION, false, uri)
    }

    fn try_instantiate_at(
        &self,
        name: &str,
        guid: &str,
        fmu_type: c_int,
        logging_on: bool,
        uri: &str,
    ) -> Result<Instance<'_>, Vec<LogLine>> {
        let log = Box::new(LogBuffer::default());
        let callbacks = Box::new(CallbackFunctions {
            logger: c_logger(),
            allocate_memory: calloc as *const c_void,
            free_memory: free as *const c_void,
            step_finished: std::ptr::null(),
            component_environment: &*log as *const LogBuffer as *mut c_void,
        });
        let name = CString::new(name).expect("no NUL");
        let guid = CString::new(guid).expect("no NUL");
        let uri = CString::new(uri).expect("no NUL");
        // SAFETY: every pointer is valid for the call; callbacks and log outlive the instance.
        let c = unsafe {
            (self.api.fmi2Instantiate)(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                0,
                c_int::from(logging_on),
            )
        };
        if c.is_null() {
            let lines = log.0.lock().map(|l| l.clone()).unwrap_or_default();
            return Err(lines);
        }
        Ok(Instance {
            fmu: self,
            c,
            log,
            _callbacks: callbacks,
        })
    }
}

/// One live instance; freed on drop.
pub struct Instance<'a> {
    /// The FMU it belongs to.
    pub fmu: &'a Fmu,
    /// The component pointer.
    pub c: Component,
    log: Box<LogBuffer>,
    _callbacks: Box<CallbackFunctions>,
}

impl Instance<'_> {
    /// Everything logged so far.
    pub fn log(&self) -> Vec<LogLine> {
        self.log.0.lock().map(|l| l.clone()).unwrap_or_default()
    }

    /// Forgets the log.
    pub fn clear_log(&self) {
        if let Ok(mut l) = self.log.0.lock() {
            l.clear();
        }
    }

    /// The last message logged.
    pub fn last_message(&self) -> String {
        self.log()
            .last()
            .map(|l| l.message.clone())
            .unwrap_or_default()
    }

    /// fmi2GetDirectionalDerivative of `unknowns` along `seed` over `knowns`, by name.
    pub fn directional_derivative(
        &self,
        unknowns: &[&str],
        knowns: &[&str],
        seed: &[f64],
    ) -> (fmi2Status, Vec<f64>) {
        let u: Vec<Vr> = unknowns.iter().map(|n| self.fmu.vr(n)).collect();
        let k: Vec<Vr> = knowns.iter().map(|n| self.fmu.vr(n)).collect();
        let mut out = vec![f64::NAN; u.len()];
        // SAFETY: the arrays are valid for the lengths given.
        let s = unsafe {
            (self.fmu.api.fmi2GetDirectionalDerivative)(
                self.c,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }

    /// fmi2SetRealInputDerivatives of order 1, by name.
    pub fn set_input_derivatives(&self, values: &[(&str, f64)]) -> fmi2Status {
        let vr: Vec<Vr> = values.iter().map(|(n, _)| self.fmu.vr(n)).collect();
        let v: Vec<f64> = values.iter().map(|(_, x)| *x).collect();
        let order = vec![1; vr.len()];
        // SAFETY: the arrays are valid for the length given.
        unsafe {
            (self.fmu.api.fmi2SetRealInputDerivatives)(
                self.c,
                vr.as_ptr(),
                vr.len(),
                order.as_ptr(),
                v.as_ptr(),
            )
        }
    }

    /// fmi2GetRealOutputDerivatives of order `order`, by name.
    pub fn output_derivatives(&self, names: &[&str], order: c_int) -> (fmi2Status, Vec<f64>) {
        let vr: Vec<Vr> = names.iter().map(|n| self.fmu.vr(n)).collect();
        let orders = vec![order; vr.len()];
        let mut out = vec![f64::NAN; vr.len()];
        // SAFETY: the arrays are valid for the length given.
        let s = unsafe {
            (self.fmu.api.fmi2GetRealOutputDerivatives)(
                self.c,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }

    /// Model Exchange: one of the Real-array calls (states, derivatives, indicators, nominals).
    pub fn me_array(
        &self,
        f: unsafe extern "C" fn(Component, *mut f64, usize) -> fmi2Status,
        n: usize,
    ) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; n];
        // SAFETY: `out` is valid for `n` values.
        let s = unsafe { f(self.c, out.as_mut_ptr(), n) };
        (s, out)
    }

    /// fmi2SetContinuousStates.
    pub fn set_states(&self, x: &[f64]) -> fmi2Status {
        // SAFETY: `x` is valid for its length.
        unsafe { (self.fmu.api.fmi2SetContinuousStates)(self.c, x.as_ptr(), x.len()) }
    }

    /// fmi2NewDiscreteStates.
    pub fn new_discrete_states(&self) -> (fmi2Status, EventInfo) {
        let mut info = EventInfo::default();
        // SAFETY: `info` is valid for writing.
        let s = unsafe { (self.fmu.api.fmi2NewDiscreteStates)(self.c, &mut info) };
        (s, info)
    }

    /// A plain call that takes only the component (fmi2EnterEventMode, ...).
    pub fn call(&self, f: unsafe extern "C" fn(Component) -> fmi2Status) -> fmi2Status {
        // SAFETY: the component is live.
        unsafe { f(self.c) }
    }

    /// setup (start 0, no stop time), enter and exit initialization, all expected OK.
    pub fn initialize(&self) {
        assert_eq!(self.setup(0.0, None), OK);
        assert_eq!(self.enter_init(), OK);
        assert_eq!(self.exit_init(), OK, "{:?}", self.log());
    }

    /// fmi2SetupExperiment.
    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: a live component.
        unsafe {
            (self.fmu.api.fmi2SetupExperiment)(
                self.c,
                0,
                0.0,
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.fmu.api.fmi2EnterInitializationMode)(self.c) }
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.fmu.api.fmi2ExitInitializationMode)(self.c) }
    }

    /// fmi2DoStep.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.fmu.api.fmi2DoStep)(self.c, t, h, 1) }
    }

    /// fmi2Terminate.
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.fmu.api.fmi2Terminate)(self.c) }
    }

    /// fmi2Reset.
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (self.fmu.api.fmi2Reset)(self.c) }
    }

    /// fmi2SetReal of named variables.
    pub fn set_real(&self, values: &[(&str, f64)]) -> fmi2Status {
        let vr: Vec<Vr> = values.iter().map(|(n, _)| self.fmu.vr(n)).collect();
        let v: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
        self.set_real_refs(&vr, &v)
    }

    /// fmi2SetBoolean of named variables.
    pub fn set_boolean(&self, values: &[(&str, bool)]) -> fmi2Status {
        let vr: Vec<Vr> = values.iter().map(|(n, _)| self.fmu.vr(n)).collect();
        let v: Vec<c_int> = values.iter().map(|(_, v)| c_int::from(*v)).collect();
        // SAFETY: a live component; arrays of the given length.
        unsafe { (self.fmu.api.fmi2SetBoolean)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    /// fmi2SetInteger of named variables.
    pub fn set_integer(&self, values: &[(&str, i32)]) -> fmi2Status {
        let vr: Vec<Vr> = values.iter().map(|(n, _)| self.fmu.vr(n)).collect();
        let v: Vec<c_int> = values.iter().map(|(_, v)| *v).collect();
        // SAFETY: a live component; arrays of the given length.
        unsafe { (self.fmu.api.fmi2SetInteger)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    /// fmi2SetReal by value references (no lookup: for a master's inner loop).
    pub fn set_real_refs(&self, vr: &[Vr], values: &[f64]) -> fmi2Status {
        assert_eq!(vr.len(), values.len(), "one value per reference");
        // SAFETY: a live component; arrays of the given (equal) length.
        unsafe { (self.fmu.api.fmi2SetReal)(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) }
    }

    /// fmi2GetReal by value references into `out`.
    pub fn get_real_refs(&self, vr: &[Vr], out: &mut [f64]) -> fmi2Status {
        assert_eq!(vr.len(), out.len(), "one value per reference");
        // SAFETY: a live component; arrays of the given (equal) length.
        unsafe { (self.fmu.api.fmi2GetReal)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) }
    }

    /// fmi2GetReal of named variables; panics on a status other than OK.
    pub fn get_real(&self, names: &[&str]) -> Vec<f64> {
        let (status, values) = self.try_get_real(names);
        assert_eq!(status, OK, "fmi2GetReal {names:?}: {:?}", self.log());
        values
    }

    /// One Real by name.
    pub fn real(&self, name: &str) -> f64 {
        self.get_real(&[name])[0]
    }

    /// fmi2GetReal of named variables, with its status.
    pub fn try_get_real(&self, names: &[&str]) -> (fmi2Status, Vec<f64>) {
        let vr: Vec<Vr> = names.iter().map(|n| self.fmu.vr(n)).collect();
        let mut out = vec![f64::NAN; vr.len()];
        let s = self.get_real_refs(&vr, &mut out);
        (s, out)
    }

    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&self) -> FmuState {
        let mut s: FmuState = std::ptr::null_mut();
        // SAFETY: a live component and a valid out pointer.
        assert_eq!(
            unsafe { (self.fmu.api.fmi2GetFMUstate)(self.c, &mut s) },
            OK
        );
        s
    }

    /// fmi2SetFMUstate.
    #[allow(clippy::not_unsafe_ptr_arg_deref)] // The FMU only compares the pointer with its own.
    pub fn set_state(&self, s: FmuState) -> fmi2Status {
        // SAFETY: a live component; the state pointer is only compared by the FMU.
        unsafe { (self.fmu.api.fmi2SetFMUstate)(self.c, s) }
    }

    /// The serialized bytes of a state.
    #[allow(clippy::not_unsafe_ptr_arg_deref)] // The FMU only compares the pointer with its own.
    pub fn serialize(&self, s: FmuState) -> Vec<u8> {
        let mut size = 0usize;
        // SAFETY: a live component and valid out pointers of the sizes given.
        unsafe {
            assert_eq!(
                (self.fmu.api.fmi2SerializedFMUstateSize)(self.c, s, &mut size),
                OK
            );
            let mut bytes = vec![0u8; size];
            assert_eq!(
                (self.fmu.api.fmi2SerializeFMUstate)(self.c, s, bytes.as_mut_ptr().cast(), size),
                OK
            );
            bytes
        }
    }

    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, FmuState) {
        let mut s: FmuState = std::ptr::null_mut();
        // SAFETY: a live component; `bytes` is readable for its length.
        let status = unsafe {
            (self.fmu.api.fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut s,
            )
        };
        (status, s)
    }

    /// fmi2SetDebugLogging with category names.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).expect("no NUL"))
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: a live component; `ptrs` holds valid strings for the call.
        unsafe {
            (self.fmu.api.fmi2SetDebugLogging)(self.c, c_int::from(on), ptrs.len(), ptrs.as_ptr())
        }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: the component is live and not used after this.
        unsafe { (self.fmu.api.fmi2FreeInstance)(self.c) }
    }
}
