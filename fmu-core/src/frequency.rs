//! Frequency-domain results: transfer functions, the paper's effective damping and stiffness
//! (eqs 5-8), its closed-form optimal damping (eqs 9-13, eq 11 corrected), and closed forms of the
//! body-fixed curves.
//!
//! The paper's formulas (eqs 5-13 and the closed forms here) describe its model, in which the tyre and
//! top mount have no damping: they read `k_t`, `k_tm`, `k_s`, `c_s`, `m_u` and ignore `c_t` and
//! `c_tm`. The transfer functions [`hub_transfer`] and [`body_transfer`] include every element.

use crate::model::{Output, StateSpace, N_STATES};
use crate::params::{Configuration, Params};
use nalgebra::{Complex, SMatrix, SVector};
use std::f64::consts::PI;

type C64 = Complex<f64>;

/// Complex stiffness `k + j w c` of a spring parallel to a damper.
fn kelvin_voigt(k: f64, c: f64, omega: f64) -> C64 {
    C64::new(k, omega * c)
}

/// Stiffness of the suspension (k_s parallel c_s) in series with the top mount (k_tm parallel c_tm).
fn series_stiffness(p: &Params, omega: f64) -> C64 {
    let s = kelvin_voigt(p.k_s, p.c_s, omega);
    let tm = kelvin_voigt(p.k_tm, p.c_tm, omega);
    s * tm / (s + tm)
}

/// Hub displacement over road displacement, `X1 / Y` at `omega` rad/s, derived from the two mass
/// equations (every damper included):
/// `(Z_t - w^2 m_u + Z) X1 - Z Xb = Z_t Y` and `-Z X1 + (Z - w^2 m_s) Xb = 0`, with `Z_t` the tyre's
/// and `Z` the suspension-plus-top-mount complex stiffness; with the body fixed, `Xb = 0`.
pub fn hub_transfer(p: &Params, config: Configuration, omega: f64) -> C64 {
    let z_t = kelvin_voigt(p.k_t, p.c_t, omega);
    let z = series_stiffness(p, omega);
    let w2 = omega * omega;
    let to_body = match config {
        Configuration::BodyFixed | Configuration::BodyDriven => z,
        // The body, itself on `Z`, turns it into `Z (-w^2 m_s) / (Z - w^2 m_s)`.
        Configuration::BodyFree => z * (-w2 * p.m_s) / (z - w2 * p.m_s),
    };
    z_t / (z_t - w2 * p.m_u + to_body)
}

/// Body displacement over road displacement, `Xb / Y` (zero with the body fixed).
pub fn body_transfer(p: &Params, config: Configuration, omega: f64) -> C64 {
    match config {
        Configuration::BodyFixed | Configuration::BodyDriven => C64::new(0.0, 0.0),
        Configuration::BodyFree => {
            let z = series_stiffness(p, omega);
            hub_transfer(p, config, omega) * z / (z - omega * omega * p.m_s)
        }
    }
}

/// Every output's response to a unit road displacement at `omega` (road velocity `j w Y`), from the
/// state space: `(C (j w I - A)^-1 + D) B_w` with `B_w = B [1, j w]`.
pub fn state_space_response(ss: &StateSpace, omega: f64) -> [C64; crate::model::N_OUTPUTS] {
    let jw = C64::new(0.0, omega);
    let a: SMatrix<C64, N_STATES, N_STATES> = ss.a.map(|v| C64::new(v, 0.0));
    let m = SMatrix::<C64, N_STATES, N_STATES>::identity() * jw - a;
    let bw: SVector<C64, N_STATES> =
        ss.b.column(0).map(|v| C64::new(v, 0.0)) + ss.b.column(1).map(|v| jw * v);
    let x = m.lu().solve(&bw).unwrap_or_else(SVector::zeros);
    let mut out = [C64::new(0.0, 0.0); crate::model::N_OUTPUTS];
    for o in Output::ALL {
        let i = o.index();
        let cx: C64 = (0..N_STATES).map(|j| x[j] * ss.c[(i, j)]).sum();
        out[i] = cx + ss.d[(i, 0)] + jw * ss.d[(i, 1)];
    }
    out
}

/// Paper eq 5: the body-fixed transmissibility `X1 / Y`, as printed (no tyre or top-mount damping).
pub fn transmissibility_eq5(p: &Params, omega: f64) -> C64 {
    let w = omega;
    let c_eff = effective_damping(p, w);
    let k_eff = effective_stiffness(p, w);
    p.k_t / C64::new(-w * w * p.m_u + k_eff, w * c_eff)
}

/// `(k_tm + k_s)^2 + c_s^2 w^2`, the denominator shared by eqs 6-8.
fn relaxation_denominator(p: &Params, omega: f64) -> f64 {
    let k = p.k_tm + p.k_s;
    k * k + (p.c_s * omega).powi(2)
}

/// Paper eq 6: effective damping `c_s k_tm^2 / ((k_tm + k_s)^2 + c_s^2 w^2)`, N.s/m.
pub fn effective_damping(p: &Params, omega: f64) -> f64 {
    p.c_s * p.k_tm * p.k_tm / relaxation_denominator(p, omega)
}

/// Paper eq 7: effective stiffness
/// `k_t + (c_s^2 w^2 k_tm + k_tm k_s (k_tm + k_s)) / ((k_tm + k_s)^2 + c_s^2 w^2)`, N/m.
pub fn effective_stiffness(p: &Params, omega: f64) -> f64 {
    let cw2 = (p.c_s * omega).powi(2);
    p.k_t + (cw2 * p.k_tm + p.k_tm * p.k_s * (p.k_tm + p.k_s)) / relaxation_denominator(p, omega)
}

/// Paper eq 8: the effective damping ratio `c_eff / (2 sqrt(m_u k_eff))`.
pub fn effective_damping_ratio(p: &Params, omega: f64) -> f64 {
    effective_damping(p, omega) / (2.0 * (p.m_u * effective_stiffness(p, omega)).sqrt())
}

/// Paper eq 10: `k_sub^4 = (k_tm + k_t)(k_tm + k_s) {(k_tm + k_t) P}^(1/2)` with
/// `P = k_tm k_s^2 + k_t k_s^2 + k_tm^2 k_s + 2 k_t k_tm k_s + k_tm^2 k_t`; returns `k_sub^4`, N^4/m^4.
pub fn k_sub_4(p: &Params) -> f64 {
    let (k_t, k_s, k_tm) = (p.k_t, p.k_s, p.k_tm);
    let poly = k_tm * k_s * k_s
        + k_t * k_s * k_s
        + k_tm * k_tm * k_s
        + 2.0 * k_t * k_tm * k_s
        + k_tm * k_tm * k_t;
    (k_tm + k_t) * (k_tm + k_s) * ((k_tm + k_t) * poly).sqrt()
}

/// Paper eq 9: the `c_s` that maximizes eq 8 at fixed `omega`, `k_sub^2 / ((k_tm + k_t) w)`, N.s/m.
pub fn optimal_damping_at(p: &Params, omega: f64) -> f64 {
    k_sub_4(p).sqrt() / ((p.k_tm + p.k_t) * omega)
}

/// `c_s^2 w^2` at the optimum of eq 9, `k_sub^4 / (k_t + k_tm)^2`, N^2/m^2, free of the frequency.
fn optimal_cw_squared(p: &Params) -> f64 {
    k_sub_4(p) / (p.k_t + p.k_tm).powi(2)
}

/// Paper eq 11, corrected: eq 7 at the optimum of eq 9, where `c_s^2 w^2 = k_sub^4 / (k_t + k_tm)^2`:
/// `k_t + (k_tm k_s (k_s + k_tm) + k_tm k_sub^4/(k_t + k_tm)^2) / ((k_tm + k_s)^2 + k_sub^4/(k_t + k_tm)^2)`.
///
/// The paper prints `k_sub^(1/2) / (k_t + k_tm)^(1/4)` in both places, which has units of
/// (N/m)^(1/4) where a squared stiffness is needed; substituting eq 9 into eq 7 gives the form above.
pub fn effective_stiffness_at_optimum(p: &Params) -> f64 {
    let u = optimal_cw_squared(p);
    let k = p.k_tm + p.k_s;
    p.k_t + (p.k_tm * p.k_s * k + p.k_tm * u) / (k * k + u)
}

/// Paper eq 12: `w_n = (k_eff / m_u)^(1/2)` with eq 11's (corrected) `k_eff`, rad/s.
pub fn natural_frequency_at_optimum(p: &Params) -> f64 {
    (effective_stiffness_at_optimum(p) / p.m_u).sqrt()
}

/// Paper eq 13: the closed-form optimal damping `k_sub^2 m_u^0.5 / ((k_tm + k_t) k_eff^0.5)`, N.s/m.
pub fn optimal_damping_closed_form(p: &Params) -> f64 {
    optimal_damping_at(p, natural_frequency_at_optimum(p))
}

/// The exact modal optimum of the body-fixed model in closed form (not in the paper):
/// `c_s* = (k_s + k_tm) sqrt(w_0 / w_inf^3)`, N.s/m, with `w_0` and `w_inf` the hub frequency limits
/// (rad/s) as `c_s -> 0` and `c_s -> inf` ([`hub_frequency_limits`]).
///
/// Divided by `m_u c_s`, the body-fixed characteristic polynomial is
/// `s^3 + tau s^2 + w_inf^2 s + tau w_0^2` with `tau = (k_s + k_tm) / c_s`; the hub damping ratio of its
/// complex pair is largest at `tau = sqrt(w_inf^3 / w_0)`. Equivalently, this is eq 9 evaluated at
/// `w_inf` instead of eq 12's `w_n`, which is why eq 13 overestimates the optimum (see docs/physics.md).
/// We found this form while checking eq 13 and verify it against the eigenvalue search in the tests.
pub fn optimal_damping_modal_closed_form(p: &Params) -> f64 {
    let (f_0, f_inf) = hub_frequency_limits(p, Configuration::BodyFixed);
    let (w_0, w_inf) = (2.0 * PI * f_0, 2.0 * PI * f_inf);
    (p.k_s + p.k_tm) * (w_0 / w_inf.powi(3)).sqrt()
}

/// The body-fixed transmissibility as `w -> 0`: `1 / (1 + k_tm k_s / (k_t (k_tm + k_s)))`, whatever
/// `c_s`.
pub fn static_transmissibility(p: &Params) -> f64 {
    1.0 / (1.0 + p.k_tm * p.k_s / (p.k_t * (p.k_tm + p.k_s)))
}

/// The point every body-fixed transmissibility curve passes through, whatever `c_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrossOver {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// `|X1 / Y|` there.
    pub transmissibility: f64,
}

/// The cross-over point of the body-fixed transmissibility.
///
/// As `c_s` runs over `[0, inf)`, `(k_s + j w c_s) / (k_s + k_tm + j w c_s)` runs over the circle with
/// centre `(k_s/K + 1)/2` and radius `(1 - k_s/K)/2` (`K = k_s + k_tm`), so the denominator of
/// `X1/Y = k_t / (k_t - w^2 m_u + k_tm (k_s + j w c_s)/(K + j w c_s))` runs over a circle of radius
/// `k_tm^2 / (2K)`. Its modulus is the same for every `c_s` only where that circle is centred on zero:
/// `w_c^2 = (k_t + k_tm (2 k_s + k_tm) / (2K)) / m_u`, and there `|X1/Y| = 2 k_t K / k_tm^2`.
pub fn cross_over(p: &Params) -> CrossOver {
    let k = p.k_s + p.k_tm;
    let omega2 = (p.k_t + p.k_tm * (2.0 * p.k_s + p.k_tm) / (2.0 * k)) / p.m_u;
    CrossOver {
        frequency_hz: omega2.sqrt() / (2.0 * PI),
        transmissibility: 2.0 * p.k_t * k / (p.k_tm * p.k_tm),
    }
}

/// Undamped natural frequencies (Hz), low then high, of the hub on the tyre coupled to the body by a
/// spring `k_c`: the roots of `m_u m_s w^4 - (m_u k_c + m_s (k_t + k_c)) w^2 + k_t k_c = 0`.
fn two_mass_frequencies(p: &Params, k_c: f64) -> (f64, f64) {
    let a = p.m_u * p.m_s;
    let b = p.m_u * k_c + p.m_s * (p.k_t + k_c);
    let c = p.k_t * k_c;
    let disc = (b * b - 4.0 * a * c).sqrt();
    // The smaller root by the product of roots, which avoids cancellation.
    let high = (b + disc) / (2.0 * a);
    let low = c / (a * high);
    (low.sqrt() / (2.0 * PI), high.sqrt() / (2.0 * PI))
}

/// The limits of the hub natural frequency, Hz, as `c_s -> 0` and `c_s -> inf`.
///
/// With `c_s -> 0` the shock absorber vanishes and `k_s` and `k_tm` act in series; with `c_s -> inf` it
/// locks and only `k_tm` connects hub and body. Body fixed: `sqrt((k_t + k_s k_tm/(k_s + k_tm))/m_u)`
/// and `sqrt((k_t + k_tm)/m_u)` over 2 pi (the paper's limits of eq 7); body free: the higher root of the
/// two-mass system with that coupling stiffness.
pub fn hub_frequency_limits(p: &Params, config: Configuration) -> (f64, f64) {
    let soft = p.k_s * p.k_tm / (p.k_s + p.k_tm);
    let locked = p.k_tm;
    match config {
        Configuration::BodyFixed | Configuration::BodyDriven => {
            let f = |k_c: f64| ((p.k_t + k_c) / p.m_u).sqrt() / (2.0 * PI);
            (f(soft), f(locked))
        }
        Configuration::BodyFree => (
            two_mass_frequencies(p, soft).1,
            two_mass_frequencies(p, locked).1,
        ),
    }
}

/// The limits of the body natural frequency (Hz) as `c_s -> 0` and `c_s -> inf`, body free.
pub fn body_frequency_limits(p: &Params) -> (f64, f64) {
    let soft = p.k_s * p.k_tm / (p.k_s + p.k_tm);
    (
        two_mass_frequencies(p, soft).0,
        two_mass_frequencies(p, p.k_tm).0,
    )
}
