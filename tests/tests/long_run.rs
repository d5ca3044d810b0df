//! Ten million steps in one run, in a test binary of its own so that its memory is its own: no
//! drift (the undamped oscillator keeps its energy to the rounding expected of 1e7 exact steps; the
//! damped quarter car settles on the road) and flat memory.

use fmu_host_tests::{Fmu, OK};

const STEPS: usize = 10_000_000;

/// Resident memory of this process, kB.
fn rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .expect("VmRSS in /proc/self/status")
}

#[test]
fn ten_million_steps_without_drift_and_with_flat_memory() {
    // Undamped: m x'' + k x = 0 keeps E = (m v^2 + k x^2) / 2. The exact step's matrix has its
    // eigenvalues on the unit circle to within rounding, about one epsilon, so 1e7 steps may move E
    // by up to 1e7 epsilon (2.2e-9), and no more.
    let osc = Fmu::packaged("ExactOscillator");
    let inst = osc.instantiate("undamped", false);
    assert_eq!(
        inst.set_real(&[("c", 0.0), ("x0", 0.1), ("k", 4.0), ("m", 1.0)]),
        OK
    );
    inst.initialize();
    let energy = |x: f64, v: f64| 0.5 * (v * v + 4.0 * x * x);
    let e0 = energy(0.1, 0.0);
    let h = 1e-3;
    let mut t = 0.0;
    let mut memory = vec![];
    for k in 0..STEPS {
        assert_eq!(inst.do_step(t, h), OK);
        t += h;
        if k == STEPS / 10 || k == STEPS - 1 {
            memory.push(rss_kb());
        }
    }
    let xv = inst.get_real(&["x", "v"]);
    let drift = energy(xv[0], xv[1]) / e0 - 1.0;
    println!("undamped oscillator, 1e7 steps: relative energy change {drift:.2e}");
    assert!(
        drift.abs() < STEPS as f64 * f64::EPSILON,
        "energy drifted by {drift:e}"
    );

    // Damped: the quarter car on a 10 mm road step settles exactly on it.
    let zqc = Fmu::packaged("ZenerQuarterCar");
    let car = zqc.instantiate("damped", false);
    car.initialize();
    assert_eq!(car.set_real(&[("road.z", 0.01)]), OK);
    let mut t = 0.0;
    for k in 0..STEPS {
        assert_eq!(car.do_step(t, h), OK);
        t += h;
        if k == STEPS / 10 || k == STEPS - 1 {
            memory.push(rss_kb());
        }
    }
    for v in car.get_real(&["hub.z", "mount.z", "body.z"]) {
        assert!((v - 0.01).abs() < 1e-15, "settled on the road: {v}");
    }
    for v in car.get_real(&["hub.v", "body.v"]) {
        assert!(v.abs() < 1e-14, "at rest: {v} m/s");
    }
    // c_s (3000 N.s/m) times a velocity at rounding level.
    let force = car.real("damper.force");
    assert!(force.abs() < 1e-9, "no damper force at rest: {force} N");
    println!("resident memory after 1e6 and 1e7 steps, kB: {memory:?}");
    assert!(
        memory[1] <= memory[0] + 64 && memory[3] <= memory[2] + 64,
        "memory grew while stepping: {memory:?} kB"
    );
}
