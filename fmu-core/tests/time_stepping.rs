//! The exact discretization against an independent RK4 integration of the same ODE.

mod common;

use common::rk4;
use fmu_core::{Configuration, Discretization, Input, Params, State, StateSpace};

const CONFIGS: [Configuration; 2] = [Configuration::BodyFixed, Configuration::BodyFree];

/// RK4 sub-steps: fine enough to resolve the node's time constant at the start, where the stiff
/// mode is excited, and the slow modes to ~1e-12 afterwards.
fn reference_steps(p: &Params) -> (f64, f64, f64) {
    let node_tau = (p.c_s + p.c_tm) / (p.k_s + p.k_tm);
    let slow = 1e-5f64.min(node_tau / 4.0);
    (60.0 * node_tau, (node_tau / 200.0).min(slow), slow)
}

/// Component-wise error relative to each component's largest magnitude over the whole reference
/// trajectory (every RK4 sub-step, not only the communication points).
fn check_close(label: &str, got: &[State], want: &[State], peak: &State, tol: f64) {
    for i in 0..5 {
        let scale = peak[i];
        let err = got
            .iter()
            .zip(want)
            .map(|(g, w)| (g[i] - w[i]).abs())
            .fold(0.0, f64::max);
        if scale == 0.0 {
            assert_eq!(err, 0.0, "{label}: state {i} must stay zero");
        } else {
            assert!(
                err <= tol * scale,
                "{label}: state {i} error {err:e}, scale {scale:e}"
            );
        }
    }
}

#[test]
fn zero_order_hold_step_response_is_exact_for_every_step_size() {
    let road = Input::new(0.01, 0.0);
    for config in CONFIGS {
        for c_s in [10.0, 3000.0] {
            let p = Params::default().with_c_s(c_s);
            let ss = StateSpace::new(&p, config);
            let steps = reference_steps(&p);
            for h in [1e-5f64, 1e-4, 1e-3, 1e-2, 0.1, 1.0] {
                let n = ((0.05 / h).ceil() as usize).clamp(2, 5000);
                let d = Discretization::new(&ss, h);
                let (mut x, mut r, mut peak) = (State::zeros(), State::zeros(), State::zeros());
                let (mut got, mut want) = (vec![], vec![]);
                for k in 0..n {
                    x = d.advance_zoh(&x, &road);
                    rk4(
                        &ss,
                        &mut r,
                        &mut peak,
                        k as f64 * h,
                        (k + 1) as f64 * h,
                        &|_| road,
                        steps,
                    );
                    got.push(x);
                    want.push(r);
                }
                check_close(
                    &format!("{config:?} c_s={c_s} h={h}"),
                    &got,
                    &want,
                    &peak,
                    1e-9,
                );
            }
        }
    }
}

#[test]
fn first_order_hold_is_exact_for_a_piecewise_linear_road() {
    // Tyre damping on, so that the road velocity input and its slope both matter.
    for config in CONFIGS {
        for c_s in [10.0, 3000.0] {
            let p = Params {
                c_t: 540.0,
                c_tm: 54.0,
                ..Params::default().with_c_s(c_s)
            };
            let ss = StateSpace::new(&p, config);
            let steps = reference_steps(&p);
            let h = 2e-3;
            let d = Discretization::new(&ss, h);
            let sample = |t: f64| {
                let w = 2.0 * std::f64::consts::PI * 7.0;
                Input::new(0.01 * (w * t).sin(), 0.01 * w * (w * t).cos())
            };
            let (mut x, mut r, mut peak) = (State::zeros(), State::zeros(), State::zeros());
            let (mut got, mut want) = (vec![], vec![]);
            for k in 0..100 {
                let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
                let (u0, u1) = (sample(t0), sample(t1));
                let slope = (u1 - u0) / h;
                x = d.advance(&x, &u0, &slope);
                rk4(
                    &ss,
                    &mut r,
                    &mut peak,
                    t0,
                    t1,
                    &|t| u0 + slope * (t - t0),
                    steps,
                );
                got.push(x);
                want.push(r);
            }
            check_close(
                &format!("FOH {config:?} c_s={c_s}"),
                &got,
                &want,
                &peak,
                1e-9,
            );
        }
    }
}

/// Ten steps of h equal one step of 10 h: a consistency check of the exponential itself.
#[test]
fn steps_compose() {
    let p = Params {
        c_t: 540.0,
        c_tm: 540.0,
        ..Params::default()
    };
    let ss = StateSpace::new(&p, Configuration::BodyFree);
    let (u, slope) = (Input::new(0.01, 0.2), Input::new(0.3, -1.0));
    let short = Discretization::new(&ss, 1e-3);
    let long = Discretization::new(&ss, 1e-2);
    let mut x = State::new(0.0, 0.1, 0.0, 0.0, -0.05);
    let x0 = x;
    for k in 0..10 {
        let uk = u + slope * (k as f64 * 1e-3);
        x = short.advance(&x, &uk, &slope);
    }
    let y = long.advance(&x0, &u, &slope);
    let scale = y.amax();
    assert!((x - y).amax() <= 1e-12 * scale, "{:e}", (x - y).amax());
}

#[test]
fn step_response_settles_at_the_static_equilibrium() {
    // Static balance with the body free: every spring carries zero force once the whole car has risen
    // by the road step; with the body fixed the static transmissibility gives the hub's rise.
    let p = Params::default();
    let road = Input::new(0.01, 0.0);
    let free = Discretization::new(&StateSpace::new(&p, Configuration::BodyFree), 1.0);
    let mut x = State::zeros();
    for _ in 0..60 {
        x = free.advance_zoh(&x, &road);
    }
    for v in [x[0], x[2], x[3]] {
        assert!((v - 0.01).abs() < 1e-12, "{v}");
    }
    let fixed = Discretization::new(&StateSpace::new(&p, Configuration::BodyFixed), 1.0);
    let mut x = State::zeros();
    for _ in 0..60 {
        x = fixed.advance_zoh(&x, &road);
    }
    let k_series = p.k_s * p.k_tm / (p.k_s + p.k_tm);
    let hub = 0.01 * p.k_t / (p.k_t + k_series);
    assert!((x[0] - hub).abs() < 1e-14, "{} vs {hub}", x[0]);
}
