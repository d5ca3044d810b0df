//! A host's per-step calls (fmi2SetReal of the road, fmi2DoStep, fmi2GetReal of every output), made
//! through the same checked implementations the exported symbols call, allocate nothing. Counted on
//! this thread only (allocation-counter): the test harness's threads allocate while a test runs.

use allocation_counter::measure;
use fmu_export::abi;
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::state_machine::Standard;
use zener_quarter_car::ZenerQuarterCar as M;

struct Silent;
impl LogSink for Silent {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

#[test]
fn per_step_calls_do_not_allocate() {
    let inst = Instance::<M>::new(
        Logger::new(Box::new(Silent), false),
        None,
        fmu_export::state_machine::Interface::CoSimulation,
    )
    .unwrap();
    let c: abi::fmi2Component = Box::into_raw(Box::new(inst)).cast();
    let d = fmu_export::describe::describe::<M>().unwrap();
    let vr = |name: &str| d.value_reference(name).unwrap();
    let road = [vr("road.z")];
    let outputs: Vec<u32> = [
        "hub.z", "hub.v", "hub.a", "body.z", "body.v", "body.a", "mount.z",
    ]
    .into_iter()
    .chain([
        "spring.compression",
        "damper.velocity",
        "damper.force",
        "mount.force",
        "tyre.force",
    ])
    .map(vr)
    .collect();
    let mut values = vec![0.0; outputs.len()];
    // SAFETY: `c` is a live instance freed once at the end; every array has the length given.
    unsafe {
        assert_eq!(
            abi::enter_initialization_mode::<M>(Standard::Fmi2, c),
            Status::Ok
        );
        assert_eq!(
            abi::exit_initialization_mode::<M>(Standard::Fmi2, c),
            Status::Ok
        );
        let step = |k: usize| {
            let y = [0.01 * (k as f64 * 1e-3).sin()];
            assert_eq!(
                abi::set_real::<M>(Standard::Fmi2, c, road.as_ptr(), 1, y.as_ptr()),
                Status::Ok
            );
            assert_eq!(abi::do_step::<M>(c, k as f64 * 1e-3, 1e-3, 1), Status::Ok);
        };
        step(0);
        let counted = measure(|| {
            for k in 1..10_000 {
                step(k);
                let s = abi::get_real::<M>(
                    Standard::Fmi2,
                    c,
                    outputs.as_ptr(),
                    outputs.len(),
                    values.as_mut_ptr(),
                );
                assert_eq!(s, Status::Ok);
            }
        });
        assert_eq!(counted.count_total, 0, "{counted:?}");
        assert!(values.iter().all(|v| v.is_finite()));
        abi::free_instance::<M>(c);
    }
}
