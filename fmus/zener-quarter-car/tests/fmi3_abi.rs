//! The FMI 3.0 entry points as a host calls them: the per-step calls (fmi3SetFloat64 of the road,
//! fmi3DoStep, fmi3GetFloat64 of every output) allocate nothing, and an instance answers only the
//! functions of the standard it was instantiated through. Counted on this thread only
//! (allocation-counter): the test harness's threads allocate while a test runs.

use allocation_counter::measure;
use fmu_export::abi::fmi3 as abi3;
use fmu_export::logging::Status;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;
use zener_quarter_car::ZenerQuarterCar as M;

/// Every message the FMU logged, in order (one test of this binary logs at a time: `LOCK`).
static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());
static LOCK: Mutex<()> = Mutex::new(());

unsafe extern "C" fn log(
    _env: *mut c_void,
    _status: c_int,
    _category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes a NUL-terminated message valid during the call.
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    if let Ok(mut l) = LOG.lock() {
        l.push(text);
    }
}

fn last_message() -> String {
    LOG.lock()
        .map(|l| l.last().cloned().unwrap_or_default())
        .unwrap_or_default()
}

fn description() -> model_description::fmi3::ModelDescription3 {
    let d = fmu_export::describe::describe::<M>().unwrap();
    fmu_export::describe::describe3::<M>(&d).unwrap()
}

fn vr(d: &model_description::fmi3::ModelDescription3, name: &str) -> u32 {
    d.model_variables
        .variables
        .iter()
        .map(|v| v.common())
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .value_reference
}

/// A Co-Simulation instance through fmi3InstantiateCoSimulation, initialized.
fn co_simulation(token: &CString) -> abi3::fmi3Instance {
    // SAFETY: valid strings, no required variables, a logger that stays valid.
    let c = unsafe {
        abi3::instantiate_co_simulation::<M>(
            c"test".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(log),
            std::ptr::null(),
        )
    };
    assert!(!c.is_null(), "{}", last_message());
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(
            abi3::enter_initialization_mode::<M>(c, 0, 0.0, 0.0, 0, 0.0),
            Status::Ok
        );
        assert_eq!(
            fmu_export::abi::exit_initialization_mode::<M>(
                fmu_export::state_machine::Standard::Fmi3,
                c
            ),
            Status::Ok
        );
    }
    c
}

#[test]
fn fmi3_per_step_calls_do_not_allocate() {
    let _one = LOCK.lock();
    let d = description();
    let token = CString::new(d.instantiation_token.clone()).unwrap();
    let c = co_simulation(&token);
    let road = [vr(&d, "road.z")];
    let outputs: Vec<u32> = d
        .model_variables
        .variables
        .iter()
        .filter(|v| matches!(v, model_description::fmi3::Variable3::Float64(_)))
        .map(|v| v.common())
        .filter(|v| {
            d.model_structure
                .outputs
                .iter()
                .any(|o| o.value_reference == v.value_reference)
        })
        .map(|v| v.value_reference)
        .collect();
    assert_eq!(outputs.len(), 14);
    let mut values = vec![0.0; outputs.len()];
    let (mut event, mut terminate, mut early, mut last) = (1u8, 1u8, 1u8, 0.0);
    // SAFETY: `c` is a live instance freed once at the end; every array has the length given.
    unsafe {
        let mut step = |k: usize| {
            let y = [0.01 * (k as f64 * 1e-3).sin()];
            assert_eq!(
                abi3::set_float64::<M>(c, road.as_ptr(), 1, y.as_ptr(), 1),
                Status::Ok
            );
            let s = abi3::do_step::<M>(
                c,
                k as f64 * 1e-3,
                1e-3,
                0,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            assert_eq!(s, Status::Ok);
        };
        step(0);
        let counted = measure(|| {
            for k in 1..10_000 {
                step(k);
                let s = abi3::get_float64::<M>(
                    c,
                    outputs.as_ptr(),
                    outputs.len(),
                    values.as_mut_ptr(),
                    outputs.len(),
                );
                assert_eq!(s, Status::Ok);
            }
        });
        assert_eq!(counted.count_total, 0, "{counted:?}");
        assert!(values.iter().all(|v| v.is_finite()));
        assert_eq!((event, terminate, early), (0, 0, 0));
        // The end of the last step, as a host that adds up its steps has it.
        assert_eq!(last, (0..10_000).fold(0.0, |t, _| t + 1e-3));
        fmu_export::abi::free_instance::<M>(c);
    }
}

#[test]
fn an_instance_answers_only_the_functions_of_its_standard() {
    let _one = LOCK.lock();
    let d = description();
    let token = CString::new(d.instantiation_token.clone()).unwrap();
    let c = co_simulation(&token);
    // SAFETY: `c` is a live FMI 3.0 instance; the FMI 2.0 functions are handed it as a careless
    // host would, with otherwise valid arguments.
    unsafe {
        assert_eq!(
            fmu_export::abi::do_step::<M>(c, 0.0, 1e-3, 1),
            Status::Error
        );
        assert_eq!(
            last_message(),
            "fmi2DoStep: an FMI 2.0 function, and this instance was instantiated through FMI 3.0"
        );
        let mut v = 0.0;
        let vr = [1u32];
        assert_eq!(
            fmu_export::abi::get_real::<M>(
                fmu_export::state_machine::Standard::Fmi2,
                c,
                vr.as_ptr(),
                1,
                &mut v
            ),
            Status::Error
        );
        assert!(
            last_message().starts_with("fmi2GetReal: an FMI 2.0 function"),
            "{}",
            last_message()
        );
        // The FMI 3.0 functions still work: nothing was changed.
        let (mut e, mut t, mut r, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(
            abi3::do_step::<M>(c, 0.0, 1e-3, 0, &mut e, &mut t, &mut r, &mut last),
            Status::Ok
        );
        fmu_export::abi::free_instance::<M>(c);
    }
    // And an FMI 2.0 instance (made through the instance API, as fmi2Instantiate makes it, with a
    // Rust sink instead of a C-variadic logger) refuses the FMI 3.0 functions.
    let inst = fmu_export::instance::Instance::<M>::new(
        fmu_export::logging::Logger::new(Box::new(Sink), true),
        None,
        fmu_export::state_machine::Interface::CoSimulation,
    )
    .unwrap();
    let c2: abi3::fmi3Instance = Box::into_raw(Box::new(inst)).cast();
    // SAFETY: a live FMI 2.0 instance, freed once.
    unsafe {
        let (mut e, mut t, mut r, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(
            abi3::do_step::<M>(c2, 0.0, 1e-3, 0, &mut e, &mut t, &mut r, &mut last),
            Status::Error
        );
        assert_eq!(
            last_message(),
            "fmi3DoStep: an FMI 3.0 function, and this instance was instantiated through FMI 2.0"
        );
        fmu_export::abi::free_instance::<M>(c2);
    }
}

/// The FMI 2.0 instance's messages, into the same log.
struct Sink;
impl fmu_export::logging::LogSink for Sink {
    fn emit(&self, _: Status, _: &str, message: &str) {
        if let Ok(mut l) = LOG.lock() {
            l.push(message.to_string());
        }
    }
}
