//! Independent references for the tests: a classical RK4 integrator on `x' = A x + B u(t)` and a
//! Durand-Kerner polynomial root finder. Neither shares code with the crate under test.
#![allow(dead_code)]

use fmu_core::{Input, State, StateSpace};
use nalgebra::Complex;

pub type C64 = Complex<f64>;

/// Integrates from `t0` to `t1` with RK4, the input `u(t)` evaluated at every stage. The sub-step is
/// `fast_step` before `t_fast` and `slow_step` after, shortened to land on `t1`. `peak` collects each
/// component's largest magnitude over every sub-step.
pub fn rk4(
    ss: &StateSpace,
    x: &mut State,
    peak: &mut State,
    t0: f64,
    t1: f64,
    u: &dyn Fn(f64) -> Input,
    (t_fast, fast_step, slow_step): (f64, f64, f64),
) {
    let f = |t: f64, x: &State| ss.a * x + ss.b * u(t);
    let mut t = t0;
    while t < t1 {
        let h_max = if t < t_fast { fast_step } else { slow_step };
        let remaining = t1 - t;
        let n = (remaining / h_max).ceil().max(1.0);
        let h = if n <= 1.0 {
            remaining
        } else {
            h_max.min(remaining)
        };
        let k1 = f(t, x);
        let k2 = f(t + h / 2.0, &(*x + k1 * (h / 2.0)));
        let k3 = f(t + h / 2.0, &(*x + k2 * (h / 2.0)));
        let k4 = f(t + h, &(*x + k3 * h));
        *x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        *peak = peak.zip_map(x, |p, v| p.max(v.abs()));
        t = if n <= 1.0 { t1 } else { t + h };
    }
}

/// Product of two polynomials, coefficients highest power first.
pub fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Sum of two polynomials, highest power first, aligned at the constant term.
pub fn poly_add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut out = vec![0.0; n];
    for (i, x) in a.iter().rev().enumerate() {
        out[n - 1 - i] += x;
    }
    for (i, x) in b.iter().rev().enumerate() {
        out[n - 1 - i] += x;
    }
    out
}

/// All roots of a polynomial (highest power first) by Durand-Kerner iteration, then Newton polish.
pub fn roots(coeffs: &[f64]) -> Vec<C64> {
    let lead = coeffs[0];
    let monic: Vec<C64> = coeffs.iter().map(|c| C64::new(c / lead, 0.0)).collect();
    let n = monic.len() - 1;
    let eval = |z: C64| monic.iter().fold(C64::new(0.0, 0.0), |acc, c| acc * z + c);
    let deriv = |z: C64| {
        monic[..n]
            .iter()
            .enumerate()
            .fold(C64::new(0.0, 0.0), |acc, (i, c)| {
                acc * z + c * (n - i) as f64
            })
    };
    // Cauchy's bound on the root moduli sets the starting circle.
    let radius = 1.0 + monic[1..].iter().map(|c| c.norm()).fold(0.0, f64::max);
    let mut z: Vec<C64> = (0..n)
        .map(|k| {
            C64::from_polar(
                radius,
                0.4 + 2.0 * std::f64::consts::PI * k as f64 / n as f64,
            )
        })
        .collect();
    for _ in 0..5000 {
        let mut change: f64 = 0.0;
        for i in 0..n {
            let mut denom = C64::new(1.0, 0.0);
            for j in 0..n {
                if i != j {
                    denom *= z[i] - z[j];
                }
            }
            let step = eval(z[i]) / denom;
            z[i] -= step;
            change = change.max(step.norm() / z[i].norm().max(1e-300));
        }
        if change < 1e-15 {
            break;
        }
    }
    for zi in z.iter_mut() {
        for _ in 0..3 {
            let d = deriv(*zi);
            if d.norm() > 0.0 {
                *zi -= eval(*zi) / d;
            }
        }
    }
    z
}

/// Damping ratio of the oscillatory root with the largest modulus.
pub fn fastest_pair_damping(roots: &[C64]) -> f64 {
    let r = roots
        .iter()
        .filter(|r| r.im > 1e-6 * r.norm())
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .expect("an oscillatory pair");
    -r.re / r.norm()
}

/// The maximizer of a unimodal `f` over `[10^lo_exp, 10^hi_exp]`, found by a scan of `points`
/// logarithmically spaced values, then by bisection on the sign of the slope (central difference at
/// relative offset `probe`), `iterations` times.
pub fn maximize_log(
    f: impl Fn(f64) -> f64,
    (lo_exp, hi_exp): (f64, f64),
    points: usize,
    probe: f64,
    iterations: usize,
) -> f64 {
    let grid: Vec<f64> = (0..=points)
        .map(|i| 10f64.powf(lo_exp + (hi_exp - lo_exp) * i as f64 / points as f64))
        .collect();
    let best = (1..grid.len() - 1)
        .max_by(|&a, &b| f(grid[a]).total_cmp(&f(grid[b])))
        .expect("a grid of at least three points");
    let (mut lo, mut hi) = (grid[best - 1], grid[best + 1]);
    for _ in 0..iterations {
        let mid = (lo * hi).sqrt();
        if f(mid * (1.0 + probe)) > f(mid * (1.0 - probe)) {
            lo = mid
        } else {
            hi = mid
        }
    }
    (lo * hi).sqrt()
}
