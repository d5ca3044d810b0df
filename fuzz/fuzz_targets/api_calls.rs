//! Random sequences of FMI 2.0 and FMI 3.0 calls, with random arguments, into ZenerQuarterCar's C
//! entry points, for both interfaces of both standards (and the functions of one standard on an
//! instance of the other). Pointers are valid or NULL (a host that passes garbage memory breaks the
//! contract itself), lengths may disagree with what the FMU expects, values are arbitrary (NaN,
//! infinities, wrong value references, invalid fmi2Booleans, foreign FMU-state pointers). The
//! property: no call crashes, none reports fmi2Fatal (that would mean a panic inside), and every
//! call returns a defined status.
#![no_main]
// The FMI logger is variadic; defining one in Rust needs this (fuzzing is on nightly anyway).
#![feature(c_variadic)]

use arbitrary::Arbitrary;
use fmu_export::abi::fmi3::{fmi3Boolean, fmi3FMUState};
use fmu_export::abi::*;
use libfuzzer_sys::fuzz_target;
use std::ffi::{c_char, c_int, c_void, CString};
use zener_quarter_car::fmi2_entry_points as fmi;
use zener_quarter_car::fmi3_entry_points as fmi3;

type Component = *mut c_void;

/// A logger that formats nothing (the FMU's messages are not checked here, only its statuses).
unsafe extern "C" fn logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: c_int,
    _category: *const c_char,
    _message: *const c_char,
    _args: ...
) {
}

#[derive(Arbitrary, Debug)]
enum Uri {
    Valid,
    Null,
    Http,
    Malformed,
    Nowhere,
}

#[derive(Arbitrary, Debug)]
enum Op {
    Instantiate {
        me: bool,
        guid_ok: bool,
        callbacks: u8,
        uri: Uri,
        logging: c_int,
    },
    Free,
    SetDebugLogging {
        on: c_int,
        categories: Vec<String>,
    },
    SetupExperiment {
        tol_defined: c_int,
        tol: f64,
        start: f64,
        stop_defined: c_int,
        stop: f64,
    },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    GetReal {
        vrs: Vec<u8>,
        null: bool,
    },
    SetReal {
        vrs: Vec<u8>,
        values: Vec<f64>,
        null: bool,
    },
    GetInteger {
        vrs: Vec<u8>,
    },
    SetInteger {
        vrs: Vec<u8>,
        values: Vec<i32>,
    },
    GetBoolean {
        vrs: Vec<u8>,
    },
    SetBoolean {
        vrs: Vec<u8>,
        values: Vec<c_int>,
    },
    GetString {
        vrs: Vec<u8>,
    },
    SetString {
        vrs: Vec<u8>,
        values: Vec<String>,
    },
    GetFmuState {
        slot: u8,
        fresh: bool,
    },
    SetFmuState {
        slot: u8,
    },
    SetForeignFmuState {
        pointer: usize,
    },
    FreeFmuState {
        slot: u8,
    },
    Serialize {
        slot: u8,
    },
    Deserialize {
        mutate: Vec<(u16, u8)>,
        truncate: u16,
    },
    DoStep {
        at_time: bool,
        t: f64,
        h: f64,
        no_prior: c_int,
    },
    StepMany {
        n: u8,
        h: f64,
        road: f64,
    },
    SetInputDerivatives {
        vrs: Vec<u8>,
        orders: Vec<c_int>,
        values: Vec<f64>,
    },
    GetOutputDerivatives {
        vrs: Vec<u8>,
        orders: Vec<c_int>,
    },
    DirectionalDerivative {
        unknowns: Vec<u8>,
        knowns: Vec<u8>,
        seeds: Vec<f64>,
    },
    CancelStep,
    Status {
        which: u8,
        kind: c_int,
    },
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep {
        no_prior: c_int,
    },
    SetTime {
        t: f64,
    },
    SetStates {
        x: Vec<f64>,
    },
    GetArray {
        which: u8,
        n: u8,
    },
    /// An FMI 3.0 instance replaces the present one.
    Instantiate3 {
        me: bool,
        token_ok: bool,
        event_mode_used: fmi3Boolean,
        required: u8,
        resources: Uri,
        logging: fmi3Boolean,
        logger: bool,
    },
    Fmi3(Call3),
}

/// The FMI 3.0 calls, booleans as raw bytes (the C `bool` a careless host may fill with anything).
#[derive(Arbitrary, Debug)]
enum Call3 {
    EnterInit {
        tol_defined: fmi3Boolean,
        tol: f64,
        start: f64,
        stop_defined: fmi3Boolean,
        stop: f64,
    },
    ExitInit,
    Terminate,
    Reset,
    SetDebugLogging {
        on: fmi3Boolean,
        categories: Vec<String>,
    },
    GetFloat64 {
        vrs: Vec<u8>,
        extra: u8,
    },
    SetFloat64 {
        vrs: Vec<u8>,
        values: Vec<f64>,
        extra: u8,
    },
    GetInt32 {
        vrs: Vec<u8>,
    },
    SetInt32 {
        vrs: Vec<u8>,
        values: Vec<i32>,
    },
    GetBoolean {
        vrs: Vec<u8>,
    },
    SetBoolean {
        vrs: Vec<u8>,
        values: Vec<fmi3Boolean>,
    },
    GetString {
        vrs: Vec<u8>,
    },
    SetString {
        vrs: Vec<u8>,
        values: Vec<String>,
    },
    OtherType {
        which: u8,
        vrs: Vec<u8>,
    },
    GetFmuState {
        slot: u8,
    },
    SetFmuState {
        slot: u8,
    },
    Serialize {
        slot: u8,
    },
    Deserialize {
        mutate: Vec<(u16, u8)>,
    },
    DoStep {
        at_time: bool,
        t: f64,
        h: f64,
        no_prior: fmi3Boolean,
        null_out: u8,
    },
    Derivative {
        adjoint: bool,
        unknowns: Vec<u8>,
        knowns: Vec<u8>,
        seeds: Vec<f64>,
        extra: u8,
    },
    OutputDerivatives {
        vrs: Vec<u8>,
        orders: Vec<i32>,
    },
    EnterEventMode,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep {
        no_prior: fmi3Boolean,
    },
    SetTime {
        t: f64,
    },
    SetStates {
        x: Vec<f64>,
    },
    GetArray {
        which: u8,
        n: u8,
    },
    Numbers {
        which: bool,
    },
    NotProvided {
        which: u8,
    },
}

struct Host {
    c: Component,
    token: CString,
    resource_dir: CString,
    states: Vec<fmi2FMUstate>,
    serialized: Vec<u8>,
    callbacks: Box<fmi2CallbackFunctions>,
    guid: CString,
    resources: CString,
}

fn check(status: fmi2Status) {
    let code = status as c_int;
    assert!(code != 4, "fmi2Fatal: a panic inside the FMU");
    assert!((0..=5).contains(&code), "undefined status {code}");
}

/// Value references, mostly in range (there are about 40 Reals), sometimes far out.
fn refs(vrs: &[u8]) -> Vec<u32> {
    vrs.iter()
        .map(|&v| {
            if v > 250 {
                u32::MAX - u32::from(v)
            } else {
                u32::from(v % 48)
            }
        })
        .collect()
}

fn ptr_or_null<T>(v: &[T], null: bool) -> *const T {
    if null {
        std::ptr::null()
    } else {
        v.as_ptr()
    }
}

fn c_strings(values: &[String]) -> Vec<CString> {
    values
        .iter()
        .map(|s| CString::new(s.replace('\0', "")).unwrap_or_default())
        .collect()
}

impl Host {
    fn new() -> Host {
        let guid = {
            // SAFETY: the exported description is a static NUL-terminated string.
            let xml = unsafe { std::ffi::CStr::from_ptr(fmi::fmu_export_model_description()) };
            let xml = xml.to_string_lossy();
            let start = xml.find("guid=\"").map(|i| i + 6).unwrap_or(0);
            let end = xml[start..].find('"').map(|i| start + i).unwrap_or(start);
            CString::new(&xml[start..end]).unwrap_or_default()
        };
        let dir = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../fmus/zener-quarter-car/resources"
        );
        let token = {
            // SAFETY: as for the FMI 2.0 description.
            let xml = unsafe { std::ffi::CStr::from_ptr(fmi3::fmu_export_model_description3()) };
            let xml = xml.to_string_lossy();
            let start = xml
                .find("instantiationToken=\"")
                .map(|i| i + 20)
                .unwrap_or(0);
            let end = xml[start..].find('"').map(|i| start + i).unwrap_or(start);
            CString::new(&xml[start..end]).unwrap_or_default()
        };
        Host {
            c: std::ptr::null_mut(),
            token,
            resource_dir: CString::new(format!("{dir}/")).unwrap_or_default(),
            states: vec![],
            serialized: vec![],
            callbacks: Box::new(fmi2CallbackFunctions {
                logger: Some(logger),
                allocate_memory: None,
                free_memory: None,
                step_finished: None,
                component_environment: std::ptr::null_mut(),
            }),
            guid,
            resources: CString::new(format!("file://{dir}")).unwrap_or_default(),
        }
    }

    /// The last serialized state with the bytes at the given places changed.
    fn damaged(&self, mutate: &[(u16, u8)]) -> Vec<u8> {
        let mut bytes = self.serialized.clone();
        for &(at, value) in mutate {
            if !bytes.is_empty() {
                let i = at as usize % bytes.len();
                bytes[i] = value;
            }
        }
        bytes
    }

    fn slot(&self, s: u8) -> fmi2FMUstate {
        if self.states.is_empty() {
            std::ptr::null_mut()
        } else {
            self.states[s as usize % self.states.len()]
        }
    }

    fn run(&mut self, op: Op) {
        let c = self.c;
        match op {
            Op::Instantiate {
                me,
                guid_ok,
                callbacks,
                uri,
                logging,
            } => {
                if !c.is_null() {
                    fmi::fmi2FreeInstance(c);
                    self.states.clear();
                }
                let guid = if guid_ok {
                    self.guid.clone()
                } else {
                    CString::new("{x}").unwrap_or_default()
                };
                let other;
                let uri_ptr = match uri {
                    Uri::Valid => self.resources.as_ptr(),
                    Uri::Null => std::ptr::null(),
                    Uri::Http => {
                        other = CString::new("http://example.com/r").unwrap_or_default();
                        other.as_ptr()
                    }
                    Uri::Malformed => {
                        other = CString::new("file:%zz%").unwrap_or_default();
                        other.as_ptr()
                    }
                    Uri::Nowhere => {
                        other = CString::new("file:///nowhere/at/all").unwrap_or_default();
                        other.as_ptr()
                    }
                };
                let no_logger = fmi2CallbackFunctions {
                    logger: None,
                    allocate_memory: None,
                    free_memory: None,
                    step_finished: None,
                    component_environment: std::ptr::null_mut(),
                };
                let cb: *const fmi2CallbackFunctions = match callbacks % 3 {
                    0 => &*self.callbacks,
                    1 => &no_logger,
                    _ => std::ptr::null(),
                };
                self.c = fmi::fmi2Instantiate(
                    c"fuzz".as_ptr(),
                    if me { 0 } else { 1 },
                    guid.as_ptr(),
                    uri_ptr,
                    cb,
                    0,
                    logging,
                );
            }
            Op::Free => {
                fmi::fmi2FreeInstance(c);
                self.c = std::ptr::null_mut();
                self.states.clear();
            }
            Op::SetDebugLogging { on, categories } => {
                let cs = c_strings(&categories);
                let ptrs: Vec<*const c_char> = cs.iter().map(|s| s.as_ptr()).collect();
                check(fmi::fmi2SetDebugLogging(c, on, ptrs.len(), ptrs.as_ptr()));
            }
            Op::SetupExperiment {
                tol_defined,
                tol,
                start,
                stop_defined,
                stop,
            } => check(fmi::fmi2SetupExperiment(
                c,
                tol_defined,
                tol,
                start,
                stop_defined,
                stop,
            )),
            Op::EnterInit => check(fmi::fmi2EnterInitializationMode(c)),
            Op::ExitInit => check(fmi::fmi2ExitInitializationMode(c)),
            Op::Terminate => check(fmi::fmi2Terminate(c)),
            Op::Reset => check(fmi::fmi2Reset(c)),
            Op::GetReal { vrs, null } => {
                let r = refs(&vrs);
                let mut out = vec![0.0; r.len()];
                let p = if null {
                    std::ptr::null_mut()
                } else {
                    out.as_mut_ptr()
                };
                check(fmi::fmi2GetReal(c, r.as_ptr(), r.len(), p));
            }
            Op::SetReal { vrs, values, null } => {
                let r = refs(&vrs);
                let n = r.len().min(values.len());
                check(fmi::fmi2SetReal(
                    c,
                    r.as_ptr(),
                    n,
                    ptr_or_null(&values, null),
                ));
            }
            Op::GetInteger { vrs } => {
                let r = refs(&vrs);
                let mut out = vec![0; r.len()];
                check(fmi::fmi2GetInteger(
                    c,
                    r.as_ptr(),
                    r.len(),
                    out.as_mut_ptr(),
                ));
            }
            Op::SetInteger { vrs, values } => {
                let r = refs(&vrs);
                let n = r.len().min(values.len());
                check(fmi::fmi2SetInteger(c, r.as_ptr(), n, values.as_ptr()));
            }
            Op::GetBoolean { vrs } => {
                let r = refs(&vrs);
                let mut out = vec![0; r.len()];
                check(fmi::fmi2GetBoolean(
                    c,
                    r.as_ptr(),
                    r.len(),
                    out.as_mut_ptr(),
                ));
            }
            Op::SetBoolean { vrs, values } => {
                let r = refs(&vrs);
                let n = r.len().min(values.len());
                check(fmi::fmi2SetBoolean(c, r.as_ptr(), n, values.as_ptr()));
            }
            Op::GetString { vrs } => {
                let r = refs(&vrs);
                let mut out = vec![std::ptr::null(); r.len()];
                check(fmi::fmi2GetString(c, r.as_ptr(), r.len(), out.as_mut_ptr()));
            }
            Op::SetString { vrs, values } => {
                let r = refs(&vrs);
                let cs = c_strings(&values);
                let ptrs: Vec<*const c_char> = cs.iter().map(|s| s.as_ptr()).collect();
                let n = r.len().min(ptrs.len());
                check(fmi::fmi2SetString(c, r.as_ptr(), n, ptrs.as_ptr()));
            }
            Op::GetFmuState { slot, fresh } => {
                let mut s = if fresh {
                    std::ptr::null_mut()
                } else {
                    self.slot(slot)
                };
                let status = fmi::fmi2GetFMUstate(c, &mut s);
                check(status);
                if status == fmi2Status::Ok && !self.states.contains(&s) {
                    self.states.push(s);
                }
            }
            Op::SetFmuState { slot } => check(fmi::fmi2SetFMUstate(c, self.slot(slot))),
            Op::SetForeignFmuState { pointer } => {
                // Compared with the FMU's own states, never dereferenced.
                check(fmi::fmi2SetFMUstate(c, pointer as fmi2FMUstate))
            }
            Op::FreeFmuState { slot } => {
                let mut s = self.slot(slot);
                let status = fmi::fmi2FreeFMUstate(c, &mut s);
                check(status);
                if status == fmi2Status::Ok {
                    let gone = self.slot(slot);
                    self.states.retain(|&x| x != gone);
                }
            }
            Op::Serialize { slot } => {
                let s = self.slot(slot);
                let mut size = 0usize;
                check(fmi::fmi2SerializedFMUstateSize(c, s, &mut size));
                let mut bytes = vec![0 as c_char; size.min(1 << 20)];
                let status = fmi::fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), bytes.len());
                check(status);
                if status == fmi2Status::Ok {
                    self.serialized = bytes.iter().map(|&b| b as u8).collect();
                }
            }
            Op::Deserialize { mutate, truncate } => {
                let mut bytes = self.damaged(&mutate);
                bytes.truncate(bytes.len().saturating_sub(truncate as usize % 8));
                let mut s = std::ptr::null_mut();
                let status =
                    fmi::fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), bytes.len(), &mut s);
                check(status);
                if status == fmi2Status::Ok {
                    self.states.push(s);
                }
            }
            Op::DoStep {
                at_time,
                t,
                h,
                no_prior,
            } => {
                let mut now = 0.0;
                if at_time {
                    fmi::fmi2GetRealStatus(c, 2, &mut now);
                }
                check(fmi::fmi2DoStep(
                    c,
                    if at_time { now } else { t },
                    h,
                    no_prior,
                ));
            }
            Op::StepMany { n, h, road } => {
                let vr = [16u32];
                check(fmi::fmi2SetReal(c, vr.as_ptr(), 1, &road));
                for _ in 0..n % 16 {
                    let mut now = 0.0;
                    fmi::fmi2GetRealStatus(c, 2, &mut now);
                    check(fmi::fmi2DoStep(c, now, h.abs().min(0.1), 1));
                }
            }
            Op::SetInputDerivatives {
                vrs,
                orders,
                values,
            } => {
                let r = refs(&vrs);
                let n = r.len().min(orders.len()).min(values.len());
                check(fmi::fmi2SetRealInputDerivatives(
                    c,
                    r.as_ptr(),
                    n,
                    orders.as_ptr(),
                    values.as_ptr(),
                ));
            }
            Op::GetOutputDerivatives { vrs, orders } => {
                let r = refs(&vrs);
                let n = r.len().min(orders.len());
                let mut out = vec![0.0; n];
                check(fmi::fmi2GetRealOutputDerivatives(
                    c,
                    r.as_ptr(),
                    n,
                    orders.as_ptr(),
                    out.as_mut_ptr(),
                ));
            }
            Op::DirectionalDerivative {
                unknowns,
                knowns,
                seeds,
            } => {
                let u = refs(&unknowns);
                let k = refs(&knowns);
                let nk = k.len().min(seeds.len());
                let mut out = vec![0.0; u.len()];
                check(fmi::fmi2GetDirectionalDerivative(
                    c,
                    u.as_ptr(),
                    u.len(),
                    k.as_ptr(),
                    nk,
                    seeds.as_ptr(),
                    out.as_mut_ptr(),
                ));
            }
            Op::CancelStep => check(fmi::fmi2CancelStep(c)),
            Op::Status { which, kind } => {
                let (mut i, mut r, mut s) = (0, 0.0, std::ptr::null());
                let mut st = 0;
                check(match which % 5 {
                    0 => fmi::fmi2GetStatus(c, kind, &mut st),
                    1 => fmi::fmi2GetRealStatus(c, kind, &mut r),
                    2 => fmi::fmi2GetIntegerStatus(c, kind, &mut i),
                    3 => fmi::fmi2GetBooleanStatus(c, kind, &mut i),
                    _ => fmi::fmi2GetStringStatus(c, kind, &mut s),
                });
            }
            Op::EnterEventMode => check(fmi::fmi2EnterEventMode(c)),
            Op::NewDiscreteStates => {
                let mut info = fmi2EventInfo::default();
                check(fmi::fmi2NewDiscreteStates(c, &mut info));
            }
            Op::EnterContinuousTimeMode => check(fmi::fmi2EnterContinuousTimeMode(c)),
            Op::CompletedIntegratorStep { no_prior } => {
                let (mut e, mut t) = (0, 0);
                check(fmi::fmi2CompletedIntegratorStep(
                    c, no_prior, &mut e, &mut t,
                ));
            }
            Op::SetTime { t } => check(fmi::fmi2SetTime(c, t)),
            Op::SetStates { x } => check(fmi::fmi2SetContinuousStates(c, x.as_ptr(), x.len())),
            Op::GetArray { which, n } => {
                let n = n as usize % 8;
                let mut out = vec![0.0; n];
                let p = out.as_mut_ptr();
                check(match which % 4 {
                    0 => fmi::fmi2GetDerivatives(c, p, n),
                    1 => fmi::fmi2GetEventIndicators(c, p, n),
                    2 => fmi::fmi2GetContinuousStates(c, p, n),
                    _ => fmi::fmi2GetNominalsOfContinuousStates(c, p, n),
                });
            }
            Op::Instantiate3 {
                me,
                token_ok,
                event_mode_used,
                required,
                resources,
                logging,
                logger,
            } => {
                if !c.is_null() {
                    fmi3::fmi3FreeInstance(c);
                    self.states.clear();
                }
                let token = if token_ok {
                    self.token.clone()
                } else {
                    CString::new("{x}").unwrap_or_default()
                };
                let other;
                let path = match resources {
                    Uri::Valid => self.resource_dir.as_ptr(),
                    Uri::Null => std::ptr::null(),
                    _ => {
                        other = CString::new("/nowhere/at/all/").unwrap_or_default();
                        other.as_ptr()
                    }
                };
                let log = logger.then_some(logger3 as unsafe extern "C" fn(_, _, _, _));
                let wanted = [16u32, 17, 99];
                self.c = if me {
                    fmi3::fmi3InstantiateModelExchange(
                        c"fuzz3".as_ptr(),
                        token.as_ptr(),
                        path,
                        0,
                        logging,
                        std::ptr::null_mut(),
                        log,
                    )
                } else {
                    fmi3::fmi3InstantiateCoSimulation(
                        c"fuzz3".as_ptr(),
                        token.as_ptr(),
                        path,
                        0,
                        logging,
                        event_mode_used,
                        0,
                        wanted.as_ptr(),
                        required as usize % 4,
                        std::ptr::null_mut(),
                        log,
                        std::ptr::null(),
                    )
                };
            }
            Op::Fmi3(call) => self.run3(call),
        }
    }

    fn run3(&mut self, call: Call3) {
        let c = self.c;
        // FMI 3.0 value references: the row + 1 (0 is time; the event indicators follow).
        let refs3 = |vrs: &[u8]| -> Vec<u32> {
            refs(vrs)
                .into_iter()
                .map(|v| v.wrapping_add(1) % 60)
                .collect()
        };
        match call {
            Call3::EnterInit {
                tol_defined,
                tol,
                start,
                stop_defined,
                stop,
            } => check(fmi3::fmi3EnterInitializationMode(
                c,
                tol_defined,
                tol,
                start,
                stop_defined,
                stop,
            )),
            Call3::ExitInit => check(fmi3::fmi3ExitInitializationMode(c)),
            Call3::Terminate => check(fmi3::fmi3Terminate(c)),
            Call3::Reset => check(fmi3::fmi3Reset(c)),
            Call3::SetDebugLogging { on, categories } => {
                let cs = c_strings(&categories);
                let ptrs: Vec<*const c_char> = cs.iter().map(|s| s.as_ptr()).collect();
                check(fmi3::fmi3SetDebugLogging(c, on, ptrs.len(), ptrs.as_ptr()));
            }
            Call3::GetFloat64 { vrs, extra } => {
                let r = refs3(&vrs);
                let mut out = vec![0.0; r.len() + 2];
                let n = (r.len() + extra as usize % 3).min(out.len());
                check(fmi3::fmi3GetFloat64(
                    c,
                    r.as_ptr(),
                    r.len(),
                    out.as_mut_ptr(),
                    n,
                ));
            }
            Call3::SetFloat64 { vrs, values, extra } => {
                let r = refs3(&vrs);
                let n = r.len().min(values.len());
                let n_values = n.saturating_sub(extra as usize % 2);
                check(fmi3::fmi3SetFloat64(
                    c,
                    r.as_ptr(),
                    n,
                    values.as_ptr(),
                    n_values,
                ));
            }
            Call3::GetInt32 { vrs } => {
                let r = refs3(&vrs);
                let mut out = vec![0; r.len()];
                check(fmi3::fmi3GetInt32(
                    c,
                    r.as_ptr(),
                    r.len(),
                    out.as_mut_ptr(),
                    r.len(),
                ));
            }
            Call3::SetInt32 { vrs, values } => {
                let r = refs3(&vrs);
                let n = r.len().min(values.len());
                check(fmi3::fmi3SetInt32(c, r.as_ptr(), n, values.as_ptr(), n));
            }
            Call3::GetBoolean { vrs } => {
                let r = refs3(&vrs);
                let mut out: Vec<fmi3Boolean> = vec![0; r.len()];
                check(fmi3::fmi3GetBoolean(
                    c,
                    r.as_ptr(),
                    r.len(),
                    out.as_mut_ptr(),
                    r.len(),
                ));
            }
            Call3::SetBoolean { vrs, values } => {
                let r = refs3(&vrs);
                let n = r.len().min(values.len());
                check(fmi3::fmi3SetBoolean(c, r.as_ptr(), n, values.as_ptr(), n));
            }
            Call3::GetString { vrs } => {
                let r = refs3(&vrs);
                let mut out = vec![std::ptr::null(); r.len()];
                check(fmi3::fmi3GetString(
                    c,
                    r.as_ptr(),
                    r.len(),
                    out.as_mut_ptr(),
                    r.len(),
                ));
            }
            Call3::SetString { vrs, values } => {
                let r = refs3(&vrs);
                let cs = c_strings(&values);
                let ptrs: Vec<*const c_char> = cs.iter().map(|s| s.as_ptr()).collect();
                let n = r.len().min(ptrs.len());
                check(fmi3::fmi3SetString(c, r.as_ptr(), n, ptrs.as_ptr(), n));
            }
            Call3::OtherType { which, vrs } => {
                let r = refs3(&vrs);
                let mut out = vec![0u64; r.len()];
                let p = out.as_mut_ptr().cast::<c_void>();
                let (vr, n) = (r.as_ptr(), r.len());
                check(match which % 4 {
                    0 => fmi3::fmi3GetFloat32(c, vr, n, p, n),
                    1 => fmi3::fmi3GetUInt64(c, vr, n, p, n),
                    2 => fmi3::fmi3SetInt8(c, vr, n, p, n),
                    _ => fmi3::fmi3GetBinary(c, vr, n, std::ptr::null_mut(), p, n),
                });
            }
            Call3::GetFmuState { slot } => {
                let mut s: fmi3FMUState = self.slot(slot);
                let status = fmi3::fmi3GetFMUState(c, &mut s);
                check(status);
                if status == fmi2Status::Ok && !self.states.contains(&s) {
                    self.states.push(s);
                }
            }
            Call3::SetFmuState { slot } => check(fmi3::fmi3SetFMUState(c, self.slot(slot))),
            Call3::Serialize { slot } => {
                let s = self.slot(slot);
                let mut size = 0usize;
                check(fmi3::fmi3SerializedFMUStateSize(c, s, &mut size));
                let mut bytes = vec![0u8; size.min(1 << 20)];
                let status = fmi3::fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), bytes.len());
                check(status);
                if status == fmi2Status::Ok {
                    self.serialized = bytes;
                }
            }
            Call3::Deserialize { mutate } => {
                let bytes = self.damaged(&mutate);
                let mut s = std::ptr::null_mut();
                let status = fmi3::fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut s);
                check(status);
                if status == fmi2Status::Ok {
                    self.states.push(s);
                }
            }
            Call3::DoStep {
                at_time,
                t,
                h,
                no_prior,
                null_out,
            } => {
                let mut now = 0.0;
                if at_time {
                    fmi3::fmi3GetFloat64(c, [0u32].as_ptr(), 1, &mut now, 1);
                }
                let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
                let null = |bit: u8, p: *mut u8| {
                    if null_out & bit != 0 {
                        std::ptr::null_mut()
                    } else {
                        p
                    }
                };
                check(fmi3::fmi3DoStep(
                    c,
                    if at_time { now } else { t },
                    h,
                    no_prior,
                    null(1, &mut a),
                    null(2, &mut b),
                    null(4, &mut e),
                    if null_out & 8 != 0 {
                        std::ptr::null_mut()
                    } else {
                        &mut last
                    },
                ));
            }
            Call3::Derivative {
                adjoint,
                unknowns,
                knowns,
                seeds,
                extra,
            } => {
                let u = refs3(&unknowns);
                let k = refs3(&knowns);
                let (n_seed, n_out) = if adjoint {
                    (u.len(), k.len())
                } else {
                    (k.len(), u.len())
                };
                let seeds: Vec<f64> = seeds
                    .into_iter()
                    .chain(std::iter::repeat(1.0))
                    .take(n_seed)
                    .collect();
                let mut out = vec![0.0; n_out];
                let f = if adjoint {
                    fmi3::fmi3GetAdjointDerivative
                } else {
                    fmi3::fmi3GetDirectionalDerivative
                };
                check(f(
                    c,
                    u.as_ptr(),
                    u.len(),
                    k.as_ptr(),
                    k.len(),
                    seeds.as_ptr(),
                    n_seed.saturating_sub(extra as usize % 2),
                    out.as_mut_ptr(),
                    n_out,
                ));
            }
            Call3::OutputDerivatives { vrs, orders } => {
                let r = refs3(&vrs);
                let n = r.len().min(orders.len());
                let mut out = vec![0.0; n];
                check(fmi3::fmi3GetOutputDerivatives(
                    c,
                    r.as_ptr(),
                    n,
                    orders.as_ptr(),
                    out.as_mut_ptr(),
                    n,
                ));
            }
            Call3::EnterEventMode => check(fmi3::fmi3EnterEventMode(c)),
            Call3::UpdateDiscreteStates => {
                let mut b = [0u8; 5];
                let mut t = 0.0;
                let [p0, p1, p2, p3, p4] = b.each_mut().map(|x| x as *mut u8);
                check(fmi3::fmi3UpdateDiscreteStates(
                    c, p0, p1, p2, p3, p4, &mut t,
                ));
            }
            Call3::EnterContinuousTimeMode => check(fmi3::fmi3EnterContinuousTimeMode(c)),
            Call3::CompletedIntegratorStep { no_prior } => {
                let (mut e, mut t) = (0u8, 0u8);
                check(fmi3::fmi3CompletedIntegratorStep(
                    c, no_prior, &mut e, &mut t,
                ));
            }
            Call3::SetTime { t } => check(fmi3::fmi3SetTime(c, t)),
            Call3::SetStates { x } => check(fmi3::fmi3SetContinuousStates(c, x.as_ptr(), x.len())),
            Call3::GetArray { which, n } => {
                let n = n as usize % 8;
                let mut out = vec![0.0; n];
                let p = out.as_mut_ptr();
                check(match which % 4 {
                    0 => fmi3::fmi3GetContinuousStateDerivatives(c, p, n),
                    1 => fmi3::fmi3GetEventIndicators(c, p, n),
                    2 => fmi3::fmi3GetContinuousStates(c, p, n),
                    _ => fmi3::fmi3GetNominalsOfContinuousStates(c, p, n),
                });
            }
            Call3::Numbers { which } => {
                let mut n = 0usize;
                check(if which {
                    fmi3::fmi3GetNumberOfContinuousStates(c, &mut n)
                } else {
                    fmi3::fmi3GetNumberOfEventIndicators(c, &mut n)
                });
            }
            Call3::NotProvided { which } => check(match which % 6 {
                0 => fmi3::fmi3EnterConfigurationMode(c),
                1 => fmi3::fmi3ExitConfigurationMode(c),
                2 => fmi3::fmi3EnterStepMode(c),
                3 => fmi3::fmi3EvaluateDiscreteStates(c),
                4 => fmi3::fmi3ActivateModelPartition(c, 0, 0.0),
                _ => fmi3::fmi3GetClock(c, [1u32].as_ptr(), 1, std::ptr::null_mut()),
            }),
        }
    }
}

/// The FMI 3.0 logger (not variadic): it reads nothing.
unsafe extern "C" fn logger3(
    _env: *mut c_void,
    _status: c_int,
    _category: *const c_char,
    _message: *const c_char,
) {
}

fuzz_target!(|ops: Vec<Op>| {
    let mut host = Host::new();
    for op in ops.into_iter().take(64) {
        host.run(op);
    }
    if !host.c.is_null() {
        // fmi2FreeInstance and fmi3FreeInstance free an instance of either standard.
        fmi::fmi2FreeInstance(host.c);
    }
});
