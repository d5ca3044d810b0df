//! Model Exchange, directional derivatives and the Co-Simulation input and output derivatives of
//! the packaged FMUs, through the C ABI: the ME state machine, derivatives and Jacobians against
//! fmu-core's matrices and against central differences, and the first-order hold against the exact
//! steady state of a sinusoidal road.

use fmu_core::{Configuration, Params, StateSpace};
use fmu_host_tests::{Fmu, Instance, ERROR, OK, WARNING};
use nalgebra::{Complex, SMatrix, SVector};
use std::sync::OnceLock;

fn zqc() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| Fmu::packaged("ZenerQuarterCar"))
}

const STATES: [&str; 5] = ["hub.z", "hub.v", "mount.z", "body.z", "body.v"];
const DERIVATIVES: [&str; 5] = [
    "der(hub.z)",
    "der(hub.v)",
    "der(mount.z)",
    "der(body.z)",
    "der(body.v)",
];
const OUTPUTS: [&str; 12] = [
    "hub.z",
    "hub.v",
    "hub.a",
    "body.z",
    "body.v",
    "body.a",
    "mount.z",
    "spring.compression",
    "damper.velocity",
    "damper.force",
    "mount.force",
    "tyre.force",
];
const ROAD: [&str; 2] = ["road.z", "road.v"];

fn refused(inst: &Instance<'_>, status: i32, fragment: &str) {
    assert_eq!(status, ERROR, "{:?}", inst.log());
    let m = inst.last_message();
    assert!(m.contains(fragment), "'{fragment}' not in '{m}'");
}

/// A set that only event mode may make: nothing set, fmi2Warning and a line that says why.
fn not_set(inst: &Instance<'_>, status: i32, fragment: &str) {
    assert_eq!(status, WARNING, "{:?}", inst.log());
    let m = inst.last_message();
    assert!(m.contains(fragment), "'{fragment}' not in '{m}'");
}

/// An ME instance in continuous-time mode at state `x` and road `u`.
fn me_at<'a>(fmu: &'a Fmu, setup: &[(&str, bool)], x: &[f64; 5], u: [f64; 2]) -> Instance<'a> {
    let inst = fmu.instantiate_me("me");
    assert_eq!(inst.set_boolean(setup), OK);
    inst.initialize();
    assert_eq!(inst.new_discrete_states().0, OK);
    assert_eq!(inst.call(fmu.api.fmi2EnterContinuousTimeMode), OK);
    assert_eq!(inst.set_states(x), OK, "{:?}", inst.log());
    assert_eq!(inst.set_real(&[("road.z", u[0]), ("road.v", u[1])]), OK);
    inst
}

#[test]
fn the_model_exchange_state_machine_is_enforced() {
    let fmu = zqc();
    let api = &fmu.api;
    let inst = fmu.instantiate_me("sm");
    refused(
        &inst,
        inst.me_array(api.fmi2GetDerivatives, 5).0,
        "fmi2GetDerivatives: not allowed in state Instantiated",
    );
    assert_eq!(
        inst.me_array(api.fmi2GetNominalsOfContinuousStates, 5).0,
        OK
    );
    inst.initialize();
    refused(
        &inst,
        inst.do_step(0.0, 1e-3),
        "fmi2DoStep: a Co-Simulation function, and this instance was instantiated for Model Exchange",
    );
    refused(
        &inst,
        inst.call(api.fmi2ExitInitializationMode),
        "not allowed in state EventMode",
    );
    refused(
        &inst,
        inst.set_states(&[0.0; 5]),
        "fmi2SetContinuousStates: not allowed in state EventMode",
    );
    let setting = [fmu.vr("damper.setting")];
    // SAFETY: valid arrays of one element.
    let set_setting = |v: i32| unsafe { (api.fmi2SetInteger)(inst.c, setting.as_ptr(), 1, &v) };
    assert_eq!(
        set_setting(3),
        OK,
        "a discrete input may change in event mode"
    );
    let (s, info) = inst.new_discrete_states();
    assert_eq!((s, info.new_discrete_states_needed), (OK, 0));
    assert_eq!(inst.call(api.fmi2EnterContinuousTimeMode), OK);
    // Hosts set every input wherever they evaluate (fmpy in its root function): a discrete input
    // set to the value it has is accepted and changes nothing; another value is not set, with
    // fmi2Warning (an fmi2Error would abort fmpy's CVode from inside its root function).
    assert_eq!(inst.set_debug_logging(true, &["logAll"]), OK);
    inst.clear_log();
    assert_eq!(set_setting(3), OK, "{:?}", inst.log());
    assert!(
        inst.last_message().contains(
            "fmi2SetInteger: 'damper.setting' = 3 in state ContinuousTimeMode is the value it has: \
             no change, it stays 3"
        ),
        "{:?}",
        inst.log()
    );
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    not_set(
        &inst,
        set_setting(4),
        "fmi2SetInteger: 'damper.setting' (Input, Discrete) = 4 not set in state \
         ContinuousTimeMode at t = 0 (it stays 3): discrete inputs and tunable parameters change \
         only in event mode (fmi2EnterEventMode); nothing of this call was set",
    );
    // SAFETY: valid arrays of one element.
    let read_setting = || unsafe {
        let mut v = -1;
        assert_eq!(
            (api.fmi2GetInteger)(inst.c, setting.as_ptr(), 1, &mut v),
            OK
        );
        v
    };
    assert_eq!(read_setting(), 3, "the change not set changed nothing");
    // The value before an event, set again in continuous-time mode at the event's instant (fmpy
    // samples its signal from the left there), changes nothing; a moment later it is a change.
    // SAFETY: the component is live.
    let set_time = |t: f64| unsafe { (api.fmi2SetTime)(inst.c, t) };
    assert_eq!(set_time(0.2), OK);
    assert_eq!(inst.call(api.fmi2EnterEventMode), OK);
    assert_eq!(set_setting(9), OK);
    assert_eq!(set_setting(10), OK, "changed twice at one event");
    assert_eq!(inst.new_discrete_states().0, OK);
    assert_eq!(inst.call(api.fmi2EnterContinuousTimeMode), OK);
    assert_eq!(inst.set_debug_logging(true, &["logCalls"]), OK);
    for before in [3, 10] {
        assert_eq!(set_setting(before), OK, "{:?}", inst.log());
        assert_eq!(read_setting(), 10);
    }
    assert!(
        inst.log().iter().any(|l| l.message
            == "fmi2SetInteger: 'damper.setting' = 3 in state ContinuousTimeMode is its value \
                before the event at t = 0.2: no change, it stays 10"),
        "{:?}",
        inst.log()
    );
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    not_set(&inst, set_setting(9), "= 9 not set");
    assert_eq!(set_time(0.2001), OK);
    not_set(
        &inst,
        set_setting(3),
        "= 3 not set in state ContinuousTimeMode at t = 0.2001 (it stays 10)",
    );
    assert_eq!(set_setting(10), OK);
    // The next event forgets what the one before changed.
    assert_eq!(inst.call(api.fmi2EnterEventMode), OK);
    assert_eq!(inst.call(api.fmi2EnterContinuousTimeMode), OK);
    not_set(&inst, set_setting(3), "= 3 not set");
    assert_eq!(set_setting(10), OK);
    // A multi-value set with one change sets nothing; a value out of range is an error here too;
    // a fixed parameter is refused even unchanged.
    // SAFETY: valid arrays of two elements.
    let both =
        unsafe { (api.fmi2SetInteger)(inst.c, [setting[0]; 2].as_ptr(), 2, [10, 5].as_ptr()) };
    not_set(&inst, both, "= 5 not set");
    assert_eq!(read_setting(), 10);
    refused(&inst, set_setting(99), "99");
    assert_eq!(read_setting(), 10);
    refused(
        &inst,
        inst.set_boolean(&[("damper.use_map", false)]),
        "may not be set in state ContinuousTimeMode",
    );
    refused(
        &inst,
        inst.new_discrete_states().0,
        "fmi2NewDiscreteStates: not allowed in state ContinuousTimeMode",
    );
    refused(
        &inst,
        inst.set_states(&[0.0; 4]),
        "nx: 4 values given, this FMU has 5",
    );
    refused(
        &inst,
        inst.set_states(&[0.0, f64::NAN, 0.0, 0.0, 0.0]),
        "state 'hub.v' = NaN is invalid: must be finite",
    );
    let x = [0.01, -0.2, 0.003, 0.004, 0.05];
    assert_eq!(inst.set_states(&x), OK);
    assert_eq!(
        inst.me_array(api.fmi2GetContinuousStates, 5),
        (OK, x.to_vec())
    );
    assert_eq!(
        inst.get_real(&STATES),
        x.to_vec(),
        "the states are the variables"
    );
    refused(
        &inst,
        inst.set_states(&[1.0, 1.0, 1.0, 1.0, f64::INFINITY]),
        "must be finite",
    );
    assert_eq!(
        inst.me_array(api.fmi2GetContinuousStates, 5).1,
        x.to_vec(),
        "a refused fmi2SetContinuousStates changed nothing"
    );
    let (mut enter_event, mut terminate) = (7, 7);
    // SAFETY: valid pointers.
    let s =
        unsafe { (api.fmi2CompletedIntegratorStep)(inst.c, 1, &mut enter_event, &mut terminate) };
    assert_eq!((s, enter_event, terminate), (OK, 0, 0));
    assert_eq!(inst.call(api.fmi2EnterEventMode), OK);
    assert_eq!(inst.terminate(), OK);
    assert_eq!(
        inst.me_array(api.fmi2GetEventIndicators, 6).0,
        OK,
        "for debugging"
    );
    // SAFETY: the component is live.
    refused(
        &inst,
        unsafe { (api.fmi2SetTime)(inst.c, 1.0) },
        "fmi2SetTime: not allowed in state Terminated",
    );
    // A Co-Simulation instance refuses the Model Exchange functions.
    let cs = fmu.instantiate("cs", false);
    cs.initialize();
    // SAFETY: the component is live.
    refused(
        &cs,
        unsafe { (api.fmi2SetTime)(cs.c, 0.0) },
        "fmi2SetTime: a Model Exchange function, and this instance was instantiated for Co-Simulation",
    );
}

/// fmu-core's matrices for Table 1.
fn matrices(config: Configuration) -> StateSpace {
    StateSpace::new(&Params::default(), config)
}

#[test]
fn derivatives_and_jacobians_are_fmu_core_matrices_and_match_central_differences() {
    let fmu = zqc();
    let x = [0.012, -0.15, 0.004, 0.006, 0.03];
    let u = [0.02, 0.4];
    for (body_fixed, config) in [
        (false, Configuration::BodyFree),
        (true, Configuration::BodyFixed),
    ] {
        let x = if body_fixed {
            [x[0], x[1], x[2], 0.0, 0.0]
        } else {
            x
        };
        let inst = me_at(fmu, &[("body_fixed", body_fixed)], &x, u);
        let ss = matrices(config);
        let xs = SVector::<f64, 5>::from_column_slice(&x);
        let us = SVector::<f64, 2>::from_column_slice(&u);
        let dx = inst.me_array(fmu.api.fmi2GetDerivatives, 5).1;
        let want = ss.a * xs + ss.b * us;
        for i in 0..5 {
            assert!(
                (dx[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0),
                "{i}"
            );
        }
        let unknowns: Vec<&str> = OUTPUTS.iter().chain(&DERIVATIVES).copied().collect();
        let knowns: Vec<&str> = STATES.iter().chain(&ROAD).copied().collect();
        // The whole Jacobian, a column per known.
        let mut j = vec![vec![0.0; knowns.len()]; unknowns.len()];
        for (k, _) in knowns.iter().enumerate() {
            let mut seed = vec![0.0; knowns.len()];
            seed[k] = 1.0;
            let (s, col) = inst.directional_derivative(&unknowns, &knowns, &seed);
            assert_eq!(s, OK, "{:?}", inst.log());
            for (row, v) in col.into_iter().enumerate() {
                j[row][k] = v;
            }
        }
        // Against fmu-core: [[C, D], [A, B]].
        for (row, jr) in j.iter().enumerate() {
            for (k, &v) in jr.iter().enumerate() {
                let want = match (row < 12, k < 5) {
                    (true, true) => ss.c[(row, k)],
                    (true, false) => ss.d[(row, k - 5)],
                    (false, true) => ss.a[(row - 12, k)],
                    (false, false) => ss.b[(row - 12, k - 5)],
                };
                assert_eq!(v, want, "{} by {}", unknowns[row], knowns[k]);
            }
        }
        // Against central differences of the FMU's own values.
        let values = |x: &[f64], u: &[f64]| {
            assert_eq!(inst.set_states(x), OK);
            assert_eq!(inst.set_real(&[("road.z", u[0]), ("road.v", u[1])]), OK);
            inst.get_real(&unknowns)
        };
        for (k, name) in knowns.iter().enumerate() {
            if body_fixed && name.starts_with("body") {
                continue;
            }
            let mut point: Vec<f64> = x.iter().chain(&u).copied().collect();
            let step = 1e-6;
            point[k] += step;
            let plus = values(&point[..5], &point[5..]);
            point[k] -= 2.0 * step;
            let minus = values(&point[..5], &point[5..]);
            for (row, jr) in j.iter().enumerate() {
                let fd = (plus[row] - minus[row]) / (2.0 * step);
                let tol = 1e-6 * jr[k].abs().max(1.0);
                assert!(
                    (fd - jr[k]).abs() <= tol,
                    "{} by {name}: exact {} vs difference {fd}",
                    unknowns[row],
                    jr[k]
                );
            }
        }
    }
}

#[test]
fn with_the_map_the_jacobian_is_that_of_the_present_branch() {
    let fmu = zqc();
    // With c_tm = 0 the top mount sets the damper force, k_tm mount.z = 800 N: a damper velocity
    // well inside the compression high-speed branch.
    let x = [0.0, 0.0, 0.002, 0.0, 0.0];
    let inst = me_at(fmu, &[("damper.use_map", true)], &x, [0.0, 0.0]);
    let v = inst.real("damper.velocity");
    let z = inst.me_array(fmu.api.fmi2GetEventIndicators, 6).1;
    assert!(
        z.iter().all(|&zi| zi.abs() > 1e-3),
        "away from every kink: {z:?}"
    );
    let knowns: Vec<&str> = STATES.to_vec();
    let unknowns: Vec<&str> = ["damper.force", "der(hub.v)", "der(mount.z)"].to_vec();
    for (k, name) in knowns.iter().enumerate() {
        let mut seed = vec![0.0; 5];
        seed[k] = 1.0;
        let (s, col) = inst.directional_derivative(&unknowns, &knowns, &seed);
        assert_eq!(s, OK);
        let step = 1e-7;
        let mut p = x;
        p[k] += step;
        assert_eq!(inst.set_states(&p), OK);
        let plus = inst.get_real(&unknowns);
        p[k] -= 2.0 * step;
        assert_eq!(inst.set_states(&p), OK);
        let minus = inst.get_real(&unknowns);
        assert_eq!(inst.set_states(&x), OK);
        for r in 0..unknowns.len() {
            let fd = (plus[r] - minus[r]) / (2.0 * step);
            assert!(
                (fd - col[r]).abs() <= 1e-6 * col[r].abs().max(1.0),
                "{} by {name} at v = {v}: exact {} vs difference {fd}",
                unknowns[r],
                col[r]
            );
        }
    }
    // The branch's slope is not the linear c_s: the Jacobian follows the map.
    let linear = matrices(Configuration::BodyFree);
    let (_, col) = inst.directional_derivative(&["der(mount.z)"], &["mount.z"], &[1.0]);
    assert!(
        (col[0] / linear.a[(2, 2)] - 1.0).abs() > 0.1,
        "{} vs {}",
        col[0],
        linear.a[(2, 2)]
    );
}

#[test]
fn directional_derivatives_refuse_what_is_no_unknown_or_known() {
    let fmu = zqc();
    let inst = fmu.instantiate("dd", false);
    inst.initialize();
    let (s, _) = inst.directional_derivative(&["hub.a"], &["road.z"], &[1.0]);
    assert_eq!(s, OK, "Co-Simulation offers them too");
    let (s, _) = inst.directional_derivative(&["k_s"], &["road.z"], &[1.0]);
    refused(
        &inst,
        s,
        "'k_s' (Real 2, Parameter) is not an output or a state derivative",
    );
    let (s, _) = inst.directional_derivative(&["hub.a"], &["hub.a"], &[1.0]);
    refused(&inst, s, "is not a continuous state or a continuous input");
    let (s, _) = inst.directional_derivative(&["hub.a"], &["road.z"], &[f64::NAN]);
    refused(&inst, s, "dvKnown NaN");
}

/// The exact steady state of the body-fixed car driven by `road.z = a sin(w t)`: `Im(X e^{jwt})`
/// with `X = (jwI - A)^-1 B [a, jwa]`, solved here with complex arithmetic.
fn steady_state(a: f64, w: f64) -> SVector<Complex<f64>, 5> {
    let ss = matrices(Configuration::BodyFixed);
    // The body rows and columns are zero with the body fixed: solve on the hub and node.
    let idx = [0usize, 1, 2];
    let mut m = SMatrix::<Complex<f64>, 3, 3>::zeros();
    let mut rhs = SVector::<Complex<f64>, 3>::zeros();
    let u = [Complex::new(a, 0.0), Complex::new(0.0, w * a)];
    for (r, &i) in idx.iter().enumerate() {
        for (c, &j) in idx.iter().enumerate() {
            let diag = if r == c {
                Complex::new(0.0, w)
            } else {
                Complex::new(0.0, 0.0)
            };
            m[(r, c)] = diag - Complex::new(ss.a[(i, j)], 0.0);
        }
        rhs[r] = u[0] * ss.b[(i, 0)] + u[1] * ss.b[(i, 1)];
    }
    let x3 = m.lu().solve(&rhs).expect("regular");
    SVector::<Complex<f64>, 5>::from_column_slice(&[x3[0], x3[1], x3[2], 0.0.into(), 0.0.into()])
}

/// Largest hub.z error over the last `measure` seconds of `duration`, stepping at `h` with the
/// road sampled at each communication point, held (`ramp` false) or ramped with its derivative.
fn hub_error(fmu: &Fmu, a: f64, w: f64, h: f64, ramp: bool) -> f64 {
    let x = steady_state(a, w);
    let inst = fmu.instantiate("hold", false);
    assert_eq!(inst.set_boolean(&[("body_fixed", true)]), OK);
    let start: Vec<(&str, f64)> = STATES
        .iter()
        .zip(x.iter())
        .map(|(n, v)| (*n, v.im))
        .collect();
    assert_eq!(inst.set_real(&start), OK, "{:?}", inst.log());
    inst.initialize();
    let (steps, measured) = (1000usize, 400usize);
    let mut worst = 0.0f64;
    for k in 0..steps {
        let t = k as f64 * h;
        let (z, v, acc) = (
            a * (w * t).sin(),
            a * w * (w * t).cos(),
            -a * w * w * (w * t).sin(),
        );
        assert_eq!(inst.set_real(&[("road.z", z), ("road.v", v)]), OK);
        if ramp {
            assert_eq!(
                inst.set_input_derivatives(&[("road.z", v), ("road.v", acc)]),
                OK
            );
        }
        assert_eq!(inst.do_step(t, h), OK, "{:?}", inst.log());
        if k >= steps - measured {
            let t1 = t + h;
            let exact = (x[0] * Complex::new(0.0, w * t1).exp()).im;
            worst = worst.max((inst.real("hub.z") - exact).abs());
        }
    }
    worst
}

#[test]
fn first_order_hold_beats_zero_order_hold_by_the_predicted_factor() {
    // A 5 Hz road sampled at 1 kHz. Holding the sample delays the input by h/2 on average: an error
    // of w h / 2 of the response. Ramping it with its derivative leaves the curvature, whose mean
    // over a step is w^2 h^2 / 6 of the input: the ratio is 3 / (w h).
    let fmu = zqc();
    let (a, w, h) = (0.01, 2.0 * std::f64::consts::PI * 5.0, 1e-3);
    let zoh = hub_error(fmu, a, w, h, false);
    let foh = hub_error(fmu, a, w, h, true);
    let amplitude = steady_state(a, w)[0].norm();
    let predicted = 3.0 / (w * h);
    let ratio = zoh / foh;
    println!(
        "5 Hz road at 1 kHz: hub.z error {zoh:.3e} m (zero-order hold), {foh:.3e} m (first-order \
         hold with input derivatives), ratio {ratio:.1}, predicted 3/(w h) = {predicted:.1}"
    );
    assert!(
        (zoh / (amplitude * w * h / 2.0) - 1.0).abs() < 0.1,
        "zero-order hold error {zoh:e} vs w h / 2 of {amplitude:e}"
    );
    assert!(
        (ratio / predicted - 1.0).abs() < 0.1,
        "ratio {ratio} vs predicted {predicted} (errors {zoh:e}, {foh:e})"
    );
}

#[test]
fn output_derivatives_match_differences_of_the_outputs() {
    let fmu = zqc();
    for use_map in [false, true] {
        let inst = fmu.instantiate("dy", false);
        assert_eq!(inst.set_boolean(&[("damper.use_map", use_map)]), OK);
        inst.initialize();
        let h = 1e-3;
        let road = |t: f64| (0.02 * (20.0 * t).sin(), 0.4 * (20.0 * t).cos());
        for k in 0..60 {
            let t = k as f64 * h;
            let (z, v) = road(t);
            assert_eq!(inst.set_real(&[("road.z", z), ("road.v", v)]), OK);
            assert_eq!(inst.do_step(t, h), OK);
        }
        // At t = 60 ms: the road and its rate for the next step, then the output derivatives.
        let t = 60.0 * h;
        let (z, v) = road(t);
        let (dz, dv) = (v, -8.0 * (20.0 * t).sin());
        assert_eq!(inst.set_real(&[("road.z", z), ("road.v", v)]), OK);
        assert_eq!(
            inst.set_input_derivatives(&[("road.z", dz), ("road.v", dv)]),
            OK
        );
        let (s, rates) = inst.output_derivatives(&OUTPUTS, 1);
        assert_eq!(s, OK, "{:?}", inst.log());
        // Second-order one-sided differences along the ramp.
        let y0 = inst.get_real(&OUTPUTS);
        let state = inst.get_state();
        let delta = 1e-6;
        let mut ahead = vec![];
        for n in [1.0, 2.0] {
            assert_eq!(inst.set_state(state), OK);
            assert_eq!(inst.set_real(&[("road.z", z), ("road.v", v)]), OK);
            assert_eq!(
                inst.set_input_derivatives(&[("road.z", dz), ("road.v", dv)]),
                OK
            );
            assert_eq!(inst.do_step(t, n * delta), OK);
            ahead.push(inst.get_real(&OUTPUTS));
        }
        for (i, name) in OUTPUTS.iter().enumerate() {
            let fd = (-3.0 * y0[i] + 4.0 * ahead[0][i] - ahead[1][i]) / (2.0 * delta);
            assert!(
                (fd - rates[i]).abs() <= 1e-5 * rates[i].abs().max(1e-3),
                "map={use_map} d({name})/dt: {} vs difference {fd}",
                rates[i]
            );
        }
        let (s, _) = inst.output_derivatives(&["hub.z"], 2);
        refused(&inst, s, "order 2 for Real");
        let (s, _) = inst.output_derivatives(&["k_s"], 1);
        refused(&inst, s, "is not a continuous output");
    }
}

#[test]
fn input_derivatives_are_checked_and_last_one_step() {
    let fmu = zqc();
    let inst = fmu.instantiate("du", false);
    inst.initialize();
    refused(
        &inst,
        inst.set_input_derivatives(&[("hub.a", 1.0)]),
        "is not a continuous input",
    );
    refused(
        &inst,
        inst.set_input_derivatives(&[("road.z", f64::NAN)]),
        "must be finite",
    );
    assert_eq!(inst.set_input_derivatives(&[("road.z", 2.0)]), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    assert!(
        (inst.real("road.z") - 2e-3).abs() < 1e-15,
        "the ramped input ends the step at its ramped value"
    );
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    assert!(
        (inst.real("road.z") - 2e-3).abs() < 1e-15,
        "and is held from there: the derivative lasted one step"
    );
}

#[test]
fn the_oscillator_ramps_its_force_exactly_and_differentiates_its_outputs() {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    let fmu = FMU.get_or_init(|| Fmu::packaged("ExactOscillator"));
    let (m, c, k, s): (f64, f64, f64, f64) = (1.0, 0.4, 4.0, 3.0);
    let inst = fmu.instantiate("ramp", false);
    inst.initialize();
    // F = s t from rest: x = (s/k)(t - c/k) + e^{-zeta w t} (A cos w_d t + B sin w_d t), with A and B
    // from x(0) = v(0) = 0.
    let w = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let a = s * c / (k * k);
    let b = (zeta * w * a - s / k) / wd;
    let exact = |t: f64| {
        s / k * (t - c / k) + (-zeta * w * t).exp() * (a * (wd * t).cos() + b * (wd * t).sin())
    };
    let h = 0.5;
    assert_eq!(inst.set_input_derivatives(&[("F", s)]), OK);
    let (st, rates) = inst.output_derivatives(&["x", "v", "a"], 1);
    assert_eq!(st, OK);
    assert_eq!(
        rates,
        vec![0.0, 0.0, s / m],
        "at rest only the force moves: a' = F'/m"
    );
    assert_eq!(inst.do_step(0.0, h), OK);
    let x = inst.real("x");
    assert!(
        (x - exact(h)).abs() < 1e-12,
        "x({h}) = {x} vs exact {}",
        exact(h)
    );
    assert!(
        (inst.real("F") - s * h).abs() < 1e-15,
        "F ends the step at s h"
    );
    // ME: d(der(v))/dx = -k/m.
    let me = fmu.instantiate_me("jac");
    me.initialize();
    let (st, col) = me.directional_derivative(&["der(v)", "a"], &["x", "F"], &[1.0, 0.0]);
    assert_eq!((st, col), (OK, vec![-k / m, -k / m]));
}
