//! The derived models' Co-Simulation against its floor: a whole run of the packaged VanDerPol.fmu
//! (Dormand-Prince 5(4)) and Robertson.fmu (Radau IIA 5) through fmi2DoStep, in process
//! (libloading), at three communication steps each, beside the same equations integrated outside
//! any FMU, landing on the same communication points at the same tolerances: by a plain textbook
//! implementation of each method written here (the floor: Dormand-Prince with FSAL, Hairer's
//! initial step and step-size control, the step cut to land on each point and the controller's
//! proposal kept; Radau IIA 5 by simplified Newton on the whole stage system), and by the solver
//! crate differential-equations (its Dormand-Prince one call per communication step with the step
//! size carried over, the best its API allows; its Radau5 stepped once over the run). Both FMUs'
//! solvers are fmu-export's own. And VanDerPol's profile: the same run through
//! fmu-export's instance in this process (no C ABI), the instance's life without a step, and the
//! model's equations alone, as often as the textbook evaluates them. scripts/bench.sh prints the
//! ratios and the profile.
#![allow(missing_docs)] // criterion_group! generates undocumented public functions.

use criterion::{criterion_group, BenchmarkId, Criterion};
use differential_equations::control::ControlFlag;
use differential_equations::interpolate::Interpolation;
use differential_equations::methods::{ExplicitRungeKutta, ImplicitRungeKutta};
use differential_equations::ode::{solve_ode, OrdinaryNumericalMethod, ODE};
use differential_equations::solout::Solout;
use differential_equations::solution::Solution;
use differential_equations::status::Status as SolverStatus;
use fmu_export::derive::Continuous;
use fmu_export::instance::Instance;
use fmu_export::logging::{LogSink, Logger, Status};
use fmu_export::state_machine::Interface;
use fmu_host_tests::{Fmu, OK};
use std::hint::black_box;

/// The derived models' default tolerance, and the absolute tolerance their solver pairs with it.
const RTOL: f64 = 1e-8;
const ATOL: f64 = RTOL * 1e-2;

/// A whole run of `fmu` from 0 to `stop` in steps of `h`: instantiate, initialize, step, read the
/// states, free.
fn fmu_run(fmu: &Fmu, states: &[&str], stop: f64, h: f64) -> Vec<f64> {
    let inst = fmu.instantiate("bench", false);
    inst.initialize();
    let n = (stop / h).round() as usize;
    for k in 0..n {
        assert_eq!(inst.do_step(k as f64 * h, h), OK);
    }
    inst.get_real(states)
}

struct VanDerPol {
    mu: f64,
}

impl ODE<f64, [f64; 2]> for VanDerPol {
    fn diff(&self, _t: f64, y: &[f64; 2], dydt: &mut [f64; 2]) {
        dydt[0] = y[1];
        dydt[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    }
}

struct Robertson;

/// Robertson's kinetics at the FMU's default rates.
fn robertson(y: &[f64; 3]) -> [f64; 3] {
    let (slow, fast, back) = (0.04 * y[0], 3e7 * y[1] * y[1], 1e4 * y[1] * y[2]);
    [-slow + back, slow - back - fast, fast]
}

impl ODE<f64, [f64; 3]> for Robertson {
    fn diff(&self, _t: f64, y: &[f64; 3], dydt: &mut [f64; 3]) {
        *dydt = robertson(y);
    }
}

/// Records nothing: the end is read from the method, as the FMU reads it from its own solout.
struct Nothing;

impl<const N: usize> Solout<f64, [f64; N]> for Nothing {
    fn solout<I>(
        &mut self,
        _t: f64,
        _t_prev: f64,
        _y: &[f64; N],
        _y_prev: &[f64; N],
        _interpolator: &mut I,
        _solution: &mut Solution<f64, [f64; N]>,
    ) -> ControlFlag<f64, [f64; N]>
    where
        I: Interpolation<f64, [f64; N]> + ?Sized,
    {
        ControlFlag::Continue
    }
}

/// The solver crate alone. Radau IIA: one integration over the whole run, the crate's method
/// stepped here, each step cut to land on the next communication point as fmu-export cuts it.
/// Dormand-Prince (which the FMU no longer takes from the crate): one `solve_ode` per
/// communication step, from the step size the last one ended with (the crate refuses a first
/// step longer than the interval).
fn crate_run<const N: usize, F: ODE<f64, [f64; N]>>(
    ode: &F,
    y0: [f64; N],
    stop: f64,
    h: f64,
    radau: bool,
) -> [f64; N] {
    let n = (stop / h).round() as usize;
    if radau {
        // fmu-export's settings: the first step a millionth of the interval, as Hairer's RADAU5,
        // and no bound on the steps but the interval.
        let mut m = ImplicitRungeKutta::radau5()
            .rtol(RTOL)
            .atol(ATOL)
            .h0(h * 1e-6)
            .h_max(f64::MAX)
            .max_steps(usize::MAX);
        m.init(ode, 0.0, h, &y0).expect("the crate starts it");
        for k in 0..n {
            let end = (k + 1) as f64 * h;
            loop {
                let t = m.t();
                if t + 1.01 * m.h() >= end {
                    m.set_h(end - t);
                }
                let landing = t + m.h() >= end;
                m.step(ode).expect("the crate solves it");
                let rejected = matches!(m.status(), SolverStatus::RejectedStep);
                if landing && !rejected {
                    break;
                }
            }
        }
        return *m.y();
    }
    let mut y = y0;
    let mut next_step: f64 = 0.0;
    for k in 0..n {
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        let mut m = ExplicitRungeKutta::dopri5()
            .rtol(RTOL)
            .atol(ATOL)
            .h0(next_step.min(t1 - t0));
        solve_ode(&mut m, ode, t0, t1, &y, &mut Nothing).expect("the crate solves it");
        (y, next_step) = (*m.y(), m.h());
    }
    y
}

/// A textbook Dormand-Prince 5(4) (Hairer, Norsett and Wanner, Solving ODEs I, II.4 and II.5):
/// FSAL, the initial step of their HINIT, the step-size control of their DOPRI5 without its PI
/// stabilization, each step cut to land on the next communication point, the proposal kept.
fn textbook_run(mu: f64, y0: [f64; 2], stop: f64, h_comm: f64) -> [f64; 2] {
    textbook_run_of(
        |y: &[f64; 2]| [y[1], mu * (1.0 - y[0] * y[0]) * y[1] - y[0]],
        y0,
        stop,
        h_comm,
    )
}

/// [`textbook_run`] of the right-hand side `f`.
fn textbook_run_of(
    f: impl Fn(&[f64; 2]) -> [f64; 2],
    y0: [f64; 2],
    stop: f64,
    h_comm: f64,
) -> [f64; 2] {
    let scale = |y: &[f64; 2], z: &[f64; 2], i: usize| ATOL + RTOL * y[i].abs().max(z[i].abs());
    let norm = |v: &[f64; 2], y: &[f64; 2]| {
        ((0..2).map(|i| (v[i] / scale(y, y, i)).powi(2)).sum::<f64>() / 2.0).sqrt()
    };
    let axpy = |y: &[f64; 2], h: f64, k: &[(f64, &[f64; 2])]| {
        let mut out = *y;
        for (a, ki) in k {
            out[0] += h * a * ki[0];
            out[1] += h * a * ki[1];
        }
        out
    };
    let mut y = y0;
    let mut k1 = f(&y);
    // HINIT.
    let (d0, d1) = (norm(&y, &y), norm(&k1, &y));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let y1 = axpy(&y, h0, &[(1.0, &k1)]);
    let f1 = f(&y1);
    let d2 = norm(&[f1[0] - k1[0], f1[1] - k1[1]], &y) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    let mut h = (100.0 * h0).min(h1);
    let mut t = 0.0;
    let n = (stop / h_comm).round() as usize;
    for k in 0..n {
        let end = (k + 1) as f64 * h_comm;
        while t < end {
            let last = t + h >= end;
            let step = if last { end - t } else { h };
            let k2 = f(&axpy(&y, step, &[(1.0 / 5.0, &k1)]));
            let k3 = f(&axpy(&y, step, &[(3.0 / 40.0, &k1), (9.0 / 40.0, &k2)]));
            let k4 = f(&axpy(
                &y,
                step,
                &[(44.0 / 45.0, &k1), (-56.0 / 15.0, &k2), (32.0 / 9.0, &k3)],
            ));
            let k5 = f(&axpy(
                &y,
                step,
                &[
                    (19372.0 / 6561.0, &k1),
                    (-25360.0 / 2187.0, &k2),
                    (64448.0 / 6561.0, &k3),
                    (-212.0 / 729.0, &k4),
                ],
            ));
            let k6 = f(&axpy(
                &y,
                step,
                &[
                    (9017.0 / 3168.0, &k1),
                    (-355.0 / 33.0, &k2),
                    (46732.0 / 5247.0, &k3),
                    (49.0 / 176.0, &k4),
                    (-5103.0 / 18656.0, &k5),
                ],
            ));
            let y_new = axpy(
                &y,
                step,
                &[
                    (35.0 / 384.0, &k1),
                    (500.0 / 1113.0, &k3),
                    (125.0 / 192.0, &k4),
                    (-2187.0 / 6784.0, &k5),
                    (11.0 / 84.0, &k6),
                ],
            );
            let k7 = f(&y_new);
            let e = [
                (71.0 / 57600.0, &k1),
                (-71.0 / 16695.0, &k3),
                (71.0 / 1920.0, &k4),
                (-17253.0 / 339200.0, &k5),
                (22.0 / 525.0, &k6),
                (-1.0 / 40.0, &k7),
            ];
            let mut err = [0.0; 2];
            for (c, ki) in e {
                err[0] += step * c * ki[0];
                err[1] += step * c * ki[1];
            }
            let err = ((0..2)
                .map(|i| (err[i] / scale(&y, &y_new, i)).powi(2))
                .sum::<f64>()
                / 2.0)
                .sqrt();
            let factor = (0.9 * err.powf(-0.2)).clamp(0.2, 10.0);
            if err <= 1.0 {
                (t, y, k1) = (if last { end } else { t + step }, y_new, k7);
                h = step * factor;
            } else {
                h = step * factor.min(1.0);
            }
        }
    }
    y
}

/// A textbook Radau IIA of order 5 on three states (Hairer and Wanner, Solving ODEs II, IV.8),
/// written plainly: the 3N stage equations solved by simplified Newton on the whole 9 x 9
/// system (without the book's transformation to one real and one complex system), the
/// Jacobian by forward differences and kept while Newton converges fast, the stages started
/// from the last step's collocation polynomial, the book's error estimate (filtered through
/// (I - h gamma0 J)^-1, once more after a rejection) and step-size rule, RADAU5's reading of the
/// tolerances; each step cut to land on the next communication point.
fn textbook_radau_run(
    f: impl Fn(&[f64; 3]) -> [f64; 3],
    y0: [f64; 3],
    stop: f64,
    h_comm: f64,
) -> [f64; 3] {
    use nalgebra::{SMatrix, SVector};
    type V3 = SVector<f64, 3>;
    const UROUND: f64 = 1e-16;
    let s6 = 6f64.sqrt();
    let c = [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0];
    let a = [
        [
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
        ],
        [
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
        ],
        [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
    ];
    // The error estimate's weights and the real eigenvalue of A^-1.
    let d = [
        -(13.0 + 7.0 * s6) / 3.0,
        (-13.0 + 7.0 * s6) / 3.0,
        -1.0 / 3.0,
    ];
    let u1 = 30.0 / (6.0 + 81f64.cbrt() - 9f64.cbrt());
    // RADAU5 holds its local error to 0.1 rtol^(2/3), the absolute tolerance in proportion.
    let rtol = 0.1 * RTOL.powf(2.0 / 3.0);
    let atol = rtol * (ATOL / RTOL);
    let newton_tol = (10.0 * UROUND / rtol).max(0.03f64.min(rtol.sqrt()));
    let ev = |y: &V3| V3::from(f(&[y[0], y[1], y[2]]));
    let jacobian = |y: &V3, fy: &V3| {
        let mut j = SMatrix::<f64, 3, 3>::zeros();
        for k in 0..3 {
            let delta = (UROUND * 1e-5f64.max(y[k].abs())).sqrt();
            let mut yk = *y;
            yk[k] += delta;
            j.set_column(k, &((ev(&yk) - fy) / delta));
        }
        j
    };
    // The collocation polynomial through (0, 0), (c_i, z_i), at s (in steps).
    let collocation = |z: &[V3; 3], s: f64| {
        let nodes = [0.0, c[0], c[1], c[2]];
        let mut w = V3::zeros();
        for i in 1..4 {
            let mut l = 1.0;
            for (m, &node) in nodes.iter().enumerate() {
                if m != i {
                    l *= (s - node) / (nodes[i] - node);
                }
            }
            w += z[i - 1] * l;
        }
        w
    };
    let (mut t, mut y) = (0.0, V3::from(y0));
    let mut fy = ev(&y);
    let mut j = jacobian(&y, &fy);
    let mut h = h_comm * 1e-6;
    let mut last: Option<([V3; 3], f64)> = None;
    let (mut first, mut rejected, mut fresh_jacobian) = (true, false, true);
    let mut faccon: f64 = 1.0;
    let n = (stop / h_comm).round() as usize;
    for k in 0..n {
        let end = (k + 1) as f64 * h_comm;
        while t < end {
            if t + 1.01 * h >= end {
                h = end - t;
            }
            let landing = t + h >= end;
            let scal = y.map(|v| atol + rtol * v.abs());
            // I - h (A x J), and E1 = u1 / h - J for the error estimate.
            let mut newton = SMatrix::<f64, 9, 9>::identity();
            for (r, row) in a.iter().enumerate() {
                for (q, &arq) in row.iter().enumerate() {
                    let mut block = newton.fixed_view_mut::<3, 3>(3 * r, 3 * q);
                    block -= j * (h * arq);
                }
            }
            let newton = newton.lu();
            let e1 = (SMatrix::<f64, 3, 3>::identity() * (u1 / h) - j).lu();
            let mut z = match &last {
                Some((zl, hl)) => {
                    let end_old = zl[2];
                    [0, 1, 2].map(|i| collocation(zl, 1.0 + c[i] * h / hl) - end_old)
                }
                None => [V3::zeros(); 3],
            };
            // Simplified Newton iterations.
            faccon = faccon.max(UROUND).powf(0.8);
            let (mut theta, mut previous, mut converged, mut iterations) = (0.0f64, 0.0, false, 0);
            while iterations < 7 {
                iterations += 1;
                let fz = [0, 1, 2].map(|i| ev(&(y + z[i])));
                let mut rhs = SVector::<f64, 9>::zeros();
                for i in 0..3 {
                    let g = fz[0] * a[i][0] + fz[1] * a[i][1] + fz[2] * a[i][2];
                    rhs.fixed_rows_mut::<3>(3 * i).copy_from(&(g * h - z[i]));
                }
                let Some(dz) = newton.solve(&rhs) else { break };
                let norm = (0..9).map(|m| (dz[m] / scal[m % 3]).powi(2)).sum::<f64>() / 9.0;
                let norm = norm.sqrt();
                for (i, zi) in z.iter_mut().enumerate() {
                    *zi += dz.fixed_rows::<3>(3 * i);
                }
                if iterations > 1 {
                    theta = norm / previous;
                    if theta >= 0.99 {
                        break;
                    }
                    faccon = theta / (1.0 - theta);
                }
                previous = norm.max(UROUND);
                if faccon * norm <= newton_tol {
                    converged = true;
                    break;
                }
            }
            if !converged {
                // Newton failed: a new Jacobian and half the step.
                h *= 0.5;
                rejected = true;
                if !fresh_jacobian {
                    j = jacobian(&y, &fy);
                    fresh_jacobian = true;
                }
                continue;
            }
            let filtered = (z[0] * d[0] + z[1] * d[1] + z[2] * d[2]) / h;
            let mut e = e1.solve(&(fy + filtered)).expect("E1 is regular");
            let error_of =
                |e: &V3| ((0..3).map(|m| (e[m] / scal[m]).powi(2)).sum::<f64>() / 3.0).sqrt();
            let mut err = error_of(&e).max(1e-10);
            if err >= 1.0 && (first || rejected) {
                e = e1.solve(&(ev(&(y + e)) + filtered)).expect("E1 is regular");
                err = error_of(&e).max(1e-10);
            }
            let fac = 0.9f64.min(0.9 * 15.0 / (iterations as f64 + 14.0));
            let quot = (1.0f64 / 8.0).max(5.0f64.min(err.powf(0.25) / fac));
            let h_new = h / quot;
            if err < 1.0 {
                t = if landing { end } else { t + h };
                y += z[2];
                fy = ev(&y);
                last = Some((z, h));
                h = if rejected { h_new.min(h) } else { h_new };
                (first, rejected) = (false, false);
                // The Jacobian stays while Newton converges fast.
                if theta > 1e-3 {
                    j = jacobian(&y, &fy);
                    fresh_jacobian = true;
                } else {
                    fresh_jacobian = false;
                }
            } else {
                h = if first { 0.1 * h } else { h_new };
                rejected = true;
                if !fresh_jacobian {
                    j = jacobian(&y, &fy);
                    fresh_jacobian = true;
                }
            }
        }
    }
    [y[0], y[1], y[2]]
}

/// How many times the textbook run evaluates the equations.
fn textbook_evaluations(mu: f64, y0: [f64; 2], stop: f64, h_comm: f64) -> usize {
    let count = std::cell::Cell::new(0);
    let f = |y: &[f64; 2]| {
        count.set(count.get() + 1);
        [y[1], mu * (1.0 - y[0] * y[0]) * y[1] - y[0]]
    };
    textbook_run_of(f, y0, stop, h_comm);
    count.get()
}

struct Quiet;
impl LogSink for Quiet {
    fn emit(&self, _: Status, _: &str, _: &str) {}
}

/// [`fmu_run`] of the derived VanDerPol through fmu-export's instance, in this process: the same
/// code as the FMU's without the C ABI (the entry points' pointer checks, panic boundary, state
/// masks and log gate).
fn instance_run(stop: f64, h: f64) -> [f64; 2] {
    let logger = Logger::new(Box::new(Quiet), false);
    let mut inst =
        Instance::<van_der_pol::VanDerPol>::new(logger, None, Interface::CoSimulation).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization().unwrap();
    inst.exit_initialization().unwrap();
    let n = (stop / h).round() as usize;
    for k in 0..n {
        inst.do_step(k as f64 * h, h).unwrap();
    }
    let mut x = [0.0; 2];
    inst.get_real(&[0, 1], &mut x).unwrap();
    x
}

/// `n` evaluations of the derived VanDerPol's own `derivatives`, the author's code alone.
fn equations(n: usize) -> f64 {
    let model = van_der_pol::VanDerPol::default();
    let mut der = [0.0; 2];
    let mut sum = 0.0;
    for _ in 0..n {
        black_box(&model).derivatives(&mut der);
        sum += black_box(der)[1];
    }
    sum
}

fn derived(c: &mut Criterion) {
    let vdp = Fmu::packaged("VanDerPol");
    let rob = Fmu::packaged("Robertson");
    let (x, y) = (["x0", "x1"], ["y1", "y2", "y3"]);
    // The three ways agree at the end of each run (to the tolerance's scale), so each integrates
    // the same problem: a benchmark of different work would measure nothing.
    for h in [1e-3, 1e-2, 1e-1] {
        let fmu = fmu_run(&vdp, &x, 20.0, h);
        let floor = crate_run(&VanDerPol { mu: 1.0 }, [2.0, 0.0], 20.0, h, false);
        let textbook = textbook_run(1.0, [2.0, 0.0], 20.0, h);
        for i in 0..2 {
            assert!((fmu[i] - floor[i]).abs() < 1e-5, "{h}: {fmu:?} {floor:?}");
            assert!(
                (fmu[i] - textbook[i]).abs() < 1e-5,
                "{h}: {fmu:?} {textbook:?}"
            );
        }
    }
    for h in [0.04, 0.4, 4.0] {
        let fmu = fmu_run(&rob, &y, 40.0, h);
        let floor = crate_run(&Robertson, [1.0, 0.0, 0.0], 40.0, h, true);
        let book = textbook_radau_run(robertson, [1.0, 0.0, 0.0], 40.0, h);
        for i in 0..3 {
            // The crate's Radau5 is the least accurate of the three (1.3e-7 off the others at
            // 4 s, which agree to 6e-12).
            assert!((fmu[i] - floor[i]).abs() < 1e-5, "{h}: {fmu:?} {floor:?}");
            assert!((fmu[i] - book[i]).abs() < 1e-8, "{h}: {fmu:?} {book:?}");
        }
    }
    let mut g = c.benchmark_group("vanderpol_20s");
    g.sample_size(20);
    for h in [1e-3, 1e-2, 1e-1] {
        g.bench_with_input(BenchmarkId::new("fmu", h), &h, |b, &h| {
            b.iter(|| black_box(fmu_run(&vdp, &x, 20.0, h)))
        });
        g.bench_with_input(BenchmarkId::new("crate", h), &h, |b, &h| {
            b.iter(|| {
                black_box(crate_run(
                    &VanDerPol { mu: 1.0 },
                    [2.0, 0.0],
                    20.0,
                    h,
                    false,
                ))
            })
        });
        g.bench_with_input(BenchmarkId::new("textbook", h), &h, |b, &h| {
            b.iter(|| black_box(textbook_run(black_box(1.0), [2.0, 0.0], 20.0, h)))
        });
    }
    g.finish();
    // Where the FMU's run goes, beside the rows above: the instance without the C ABI, the
    // instance's life alone (instantiate, initialize, read, free through the C ABI, no step), and
    // the equations evaluated as often as the textbook evaluates them.
    let mut g = c.benchmark_group("vanderpol_profile");
    g.sample_size(20);
    for h in [1e-3, 1e-2, 1e-1] {
        let fmu = fmu_run(&vdp, &x, 20.0, h);
        let inst = instance_run(20.0, h);
        assert_eq!(
            fmu, inst,
            "the same code in and out of the FMU, bit for bit"
        );
        g.bench_with_input(BenchmarkId::new("instance", h), &h, |b, &h| {
            b.iter(|| black_box(instance_run(20.0, h)))
        });
        let n = textbook_evaluations(1.0, [2.0, 0.0], 20.0, h);
        g.bench_with_input(BenchmarkId::new("equations", h), &n, |b, &n| {
            b.iter(|| black_box(equations(n)))
        });
    }
    g.bench_function("lifecycle", |b| {
        b.iter(|| black_box(fmu_run(&vdp, &x, 0.0, 1.0)))
    });
    g.finish();
    let mut g = c.benchmark_group("robertson_40s");
    g.sample_size(10);
    for h in [0.04, 0.4, 4.0] {
        g.bench_with_input(BenchmarkId::new("fmu", h), &h, |b, &h| {
            b.iter(|| black_box(fmu_run(&rob, &y, 40.0, h)))
        });
        g.bench_with_input(BenchmarkId::new("crate", h), &h, |b, &h| {
            b.iter(|| black_box(crate_run(&Robertson, [1.0, 0.0, 0.0], 40.0, h, true)))
        });
        g.bench_with_input(BenchmarkId::new("textbook", h), &h, |b, &h| {
            b.iter(|| black_box(textbook_radau_run(robertson, [1.0, 0.0, 0.0], 40.0, h)))
        });
    }
    g.finish();
}

/// The time of one whole run of VanDerPol at communication step `h`: of the FMU `vdp` if `fmu`,
/// else of the textbook.
fn whole_run_ns(vdp: &Fmu, fmu: bool, h: f64) -> f64 {
    let start = std::time::Instant::now();
    if fmu {
        black_box(fmu_run(vdp, &["x0", "x1"], 20.0, h));
    } else {
        black_box(textbook_run(black_box(1.0), [2.0, 0.0], 20.0, h));
    }
    start.elapsed().as_nanos() as f64
}

/// One run of the FMU and one of the textbook, the FMU's first if `fmu_first`: their times.
fn pair_ns(vdp: &Fmu, h: f64, fmu_first: bool) -> (f64, f64) {
    if fmu_first {
        let f = whole_run_ns(vdp, true, h);
        (f, whole_run_ns(vdp, false, h))
    } else {
        let b = whole_run_ns(vdp, false, h);
        (whole_run_ns(vdp, true, h), b)
    }
}

/// A cold process's first run: `--cold H fmu-first|textbook-first` runs the FMU's whole run and
/// the textbook's once each at communication step H, in the order given, the FMU loaded
/// beforehand (as a host loads it once), and prints `cold/fmu/H <ns>` and `cold/textbook/H <ns>`,
/// and `cold/instantiate/H <ns>`, the part of the FMU's run that was its first fmi2Instantiate,
/// and the minor page faults of each (`cold/faults/{fmu,textbook,instantiate}/H`); with
/// `--populated`, the library's pages all mapped beforehand (see [`populate`]); with `--fmu FILE`,
/// that build of VanDerPol instead of the packaged one (scripts/bench_link_order.sh).
/// The FMU's first run pays what a host's first pays: the model's tables and GUID built on first
/// use, the first page faults of its code. scripts/bench.sh runs it in fresh processes, each
/// order as often.
fn cold(vdp: &Fmu, h: f64, fmu_first: bool, populated: bool) {
    if populated {
        populate(&vdp.binary);
    }
    // The page faults of each part, read from /proc outside the timed spans (once before, so
    // that the reader's own first faults fall outside too).
    minor_faults();
    let fmu_timed = || {
        let before = minor_faults();
        let start = std::time::Instant::now();
        let inst = vdp.instantiate("bench", false);
        let instantiated = start.elapsed().as_nanos() as f64;
        let at_instantiated = minor_faults();
        let restart = std::time::Instant::now();
        inst.initialize();
        for k in 0..(20.0 / h).round() as usize {
            assert_eq!(inst.do_step(k as f64 * h, h), OK);
        }
        black_box(inst.get_real(&["x0", "x1"]));
        drop(inst);
        let total = instantiated + restart.elapsed().as_nanos() as f64;
        let faults = (at_instantiated - before, minor_faults() - before);
        (total, instantiated, faults)
    };
    let book_timed = || {
        let before = minor_faults();
        let t = whole_run_ns(vdp, false, h);
        (t, minor_faults() - before)
    };
    let ((fmu, instantiate, (instantiate_faults, fmu_faults)), (book, book_faults)) = if fmu_first {
        let f = fmu_timed();
        (f, book_timed())
    } else {
        let b = book_timed();
        (fmu_timed(), b)
    };
    println!("cold/fmu/{h} {fmu}");
    println!("cold/textbook/{h} {book}");
    println!("cold/instantiate/{h} {instantiate}");
    println!("cold/faults/fmu/{h} {fmu_faults}");
    println!("cold/faults/textbook/{h} {book_faults}");
    println!("cold/faults/instantiate/{h} {instantiate_faults}");
}

/// Maps every page of the loaded library `binary` into the process (madvise MADV_POPULATE_READ,
/// Linux 5.14), so that its first run takes no page fault: `--cold ... --populated` measures what
/// the first run's faults cost. A measurement only, outside every timed span: it maps all of the
/// library, which costs more than the faults of a run (about 0.4 us a page here).
fn populate(binary: &std::path::Path) {
    extern "C" {
        fn madvise(
            addr: *mut std::ffi::c_void,
            len: usize,
            advice: std::ffi::c_int,
        ) -> std::ffi::c_int;
    }
    const MADV_POPULATE_READ: std::ffi::c_int = 22;
    let path = binary.canonicalize().expect("the loaded library's path");
    let maps = std::fs::read_to_string("/proc/self/maps").expect("/proc/self/maps");
    let mut mapped = 0;
    for line in maps
        .lines()
        .filter(|l| l.ends_with(&*path.to_string_lossy()))
    {
        let range = line.split_whitespace().next().expect("an address range");
        let (start, end) = range.split_once('-').expect("start-end");
        let hex = |a: &str| usize::from_str_radix(a, 16).expect("a hex address");
        let (start, end) = (hex(start), hex(end));
        // SAFETY: [start, end) is a mapping of this process, as /proc/self/maps lists it; the
        // advice only reads it in, it changes no byte.
        let rc = unsafe { madvise(start as *mut _, end - start, MADV_POPULATE_READ) };
        assert_eq!(rc, 0, "madvise(MADV_POPULATE_READ) of {line}");
        mapped += 1;
    }
    assert!(mapped > 0, "{} is not mapped", path.display());
}

/// The process's minor page faults so far (/proc/self/stat's tenth field; 0 where there is none).
fn minor_faults() -> u64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The command name (field 2) is in parentheses and may hold spaces: count from its end.
    stat.rsplit_once(')')
        .and_then(|(_, rest)| rest.split_whitespace().nth(7))
        .and_then(|f| f.parse().ok())
        .unwrap_or(0)
}

/// The FMU against the textbook in pairs: `--paired H N` times N whole runs of each at
/// communication step H, one of each in turn (the order alternating), in one warm process, and
/// prints `paired/<fmu|textbook>/H <ns>` (the medians) and `paired/ratio/H <r>` (the median of
/// the N ratios of a pair). The machine drifts between slower and faster phases that last longer
/// than one of criterion's benchmarks, which moves criterion's FMU / textbook ratio by 0.1 and
/// more from one run to the next; the two runs of a pair see the same phase. With `--instance`
/// it also prints `paired/instance_ratio/H`, fmu-export's `Instance` run in this executable
/// against the textbook, and `paired/stack_offset/H`, where the stack lies within its page
/// (scripts/bench_processes.sh).
fn paired(h: f64, n: usize, instance: bool) {
    let vdp = Fmu::packaged("VanDerPol");
    // Warm: code, caches and the model's tables.
    for _ in 0..3 {
        pair_ns(&vdp, h, true);
    }
    let (mut fmus, mut books, mut ratios) = (vec![], vec![], vec![]);
    for k in 0..n {
        let (f, b) = pair_ns(&vdp, h, k % 2 == 0);
        fmus.push(f);
        books.push(b);
        ratios.push(f / b);
    }
    println!("paired/fmu/{h} {}", median(&mut fmus));
    println!("paired/textbook/{h} {}", median(&mut books));
    println!("paired/ratio/{h} {}", median(&mut ratios));
    if instance {
        // The same code without the C ABI, in this executable: whether a slow process is slow
        // there too (docs/speed.md), and where this process's stack lies within its page.
        let mut ratios = vec![];
        for _ in 0..n {
            ratios.push(instance_run_ns(h) / whole_run_ns(&vdp, false, h));
        }
        println!("paired/instance_ratio/{h} {}", median(&mut ratios));
        let local = 0u64;
        println!(
            "paired/stack_offset/{h} {}",
            black_box(&local as *const u64 as usize) % 4096
        );
    }
}

/// The FMU's speed over one process's life: `--phases H R` runs R rounds of 5 interleaved pairs
/// (FMU and textbook, whole runs at communication step H) and 5 runs of fmu-export's `Instance`
/// in this executable, and prints for each round `phases/<round> <pages> <fmu / textbook>
/// <Instance / textbook> <textbook ns> <chain ns> <call ns at each of CALL_DEPTHS>` (the medians
/// of the round; the chain is [`chain_ns`], the calls [`call_ns`], both timed at the round's
/// start). Before each round a padding of `pages` pages (0 to
/// 28, in a scattered order) is taken from the heap and kept, so that each round's instances lie
/// on other heap pages than the round's before: whether a slow round follows where an instance
/// lies or when it runs, and whether the processor as a whole is slower then (docs/speed.md).
/// With `--fmu FILE`, that build of VanDerPol instead of the packaged one.
fn phases(vdp: &Fmu, h: f64, rounds: usize) {
    for _ in 0..3 {
        pair_ns(vdp, h, true);
    }
    let mut paddings = Vec::with_capacity(rounds);
    for round in 0..rounds {
        let pages = round * 7919 % 29;
        paddings.push(black_box(vec![1u8; pages * 4096 + 200]));
        let chain = chain_ns();
        let calls = CALL_DEPTHS.map(call_ns);
        let (mut fmu, mut instance, mut books) = ([0.0; 5], [0.0; 5], [0.0; 5]);
        for k in 0..5 {
            let (f, b) = pair_ns(vdp, h, k % 2 == 0);
            fmu[k] = f / b;
            books[k] = b;
            instance[k] = instance_run_ns(h) / b;
        }
        println!(
            "phases/{round} {pages} {:.3} {:.3} {:.0} {chain:.0} {:.2} {:.2} {:.2} {:.2}",
            median(&mut fmu),
            median(&mut instance),
            median(&mut books),
            calls[0],
            calls[1],
            calls[2],
            calls[3]
        );
    }
}

/// The call depths [`call_ns`] is timed at in each round of [`phases`].
const CALL_DEPTHS: [u32; 4] = [4, 12, 28, 60];

/// Calls itself `depth` times and returns through every level: a chain of calls and returns
/// with next to no work between them (`black_box` keeps each call a call).
#[inline(never)]
fn nested(depth: u32, x: u64) -> u64 {
    if depth == 0 {
        black_box(x)
    } else {
        black_box(nested(black_box(depth - 1), x.wrapping_add(1))).wrapping_mul(3)
    }
}

/// The time of one call and its return, nested `depth` deep ([`nested`]), over about 200 000 of
/// them: the processor's speed on calls and returns, which fmu-export's solver has many more of
/// than the textbook's loop.
fn call_ns(depth: u32) -> f64 {
    let repeats = 200_000 / depth;
    let start = std::time::Instant::now();
    let mut x = 0u64;
    for _ in 0..repeats {
        x = x.wrapping_add(nested(black_box(depth), x));
    }
    black_box(x);
    start.elapsed().as_nanos() as f64 / f64::from(repeats * depth)
}

/// The middle value of `v` (sorted in place).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The time of one [`instance_run`] over 20 s at communication step `h`.
fn instance_run_ns(h: f64) -> f64 {
    let start = std::time::Instant::now();
    black_box(instance_run(20.0, h));
    start.elapsed().as_nanos() as f64
}

/// The time of 300 000 steps of one multiply-add chain, each waiting on the last: the processor's
/// speed on code whose data never leaves its registers.
fn chain_ns() -> f64 {
    let start = std::time::Instant::now();
    let mut s = 1.0f64;
    for i in 0..300_000u32 {
        s = black_box(s) * 0.999_999 + f64::from(i & 7) * 1e-9;
    }
    black_box(s);
    start.elapsed().as_nanos() as f64
}

/// The argument after `--flag` at `at` in `args`, parsed and accepted by `ok`; else the usage.
fn argument<T: std::str::FromStr>(
    args: &[String],
    at: usize,
    usage: &str,
    ok: impl Fn(&T) -> bool,
) -> T {
    args.get(at)
        .and_then(|a| a.parse().ok())
        .filter(ok)
        .unwrap_or_else(|| panic!("{usage}"))
}

/// The VanDerPol.fmu of `--fmu FILE` in `args`, else the packaged one.
fn vanderpol(args: &[String], usage: &str) -> Fmu {
    match args.iter().position(|a| a == "--fmu") {
        Some(k) => {
            let path = args.get(k + 1).unwrap_or_else(|| panic!("{usage}"));
            Fmu::load(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
        }
        None => Fmu::packaged("VanDerPol"),
    }
}

criterion_group!(benches, derived);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let step = |h: &f64| *h > 0.0 && h.is_finite();
    if let Some(i) = args.iter().position(|a| a == "--cold") {
        let usage =
            "usage: derived --cold STEP fmu-first|textbook-first [--populated] [--fmu FILE]";
        let h = argument(&args, i + 1, usage, step);
        let fmu_first = match args.get(i + 2).map(String::as_str) {
            Some("fmu-first") => true,
            Some("textbook-first") => false,
            _ => panic!("{usage}"),
        };
        cold(
            &vanderpol(&args, usage),
            h,
            fmu_first,
            args.iter().any(|a| a == "--populated"),
        );
        return;
    }
    if let Some(i) = args.iter().position(|a| a == "--phases") {
        let usage = "usage: derived --phases STEP ROUNDS [--fmu FILE]";
        let h = argument(&args, i + 1, usage, step);
        let rounds = argument(&args, i + 2, usage, |&n: &usize| n > 0);
        phases(&vanderpol(&args, usage), h, rounds);
        return;
    }
    if let Some(i) = args.iter().position(|a| a == "--paired") {
        let usage = "usage: derived --paired STEP PAIRS [--instance]";
        let h = argument(&args, i + 1, usage, step);
        let instance = args.iter().any(|a| a == "--instance");
        paired(
            h,
            argument(&args, i + 2, usage, |&n: &usize| n > 0),
            instance,
        );
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
