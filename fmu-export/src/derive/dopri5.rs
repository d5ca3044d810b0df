//! Dormand-Prince 5(4) as Hairer, Norsett and Wanner give it (Solving Ordinary Differential
//! Equations I, II.4 and II.5, their code DOPRI5): first same as last, their initial step
//! (HINIT), their step-size control (without its PI stabilization: one root a step, not two)
//! and stiffness test, each step cut to land on the end of the
//! interval. Written here rather than taken from the crate differential-equations (as the
//! implicit method is: [`super::radau`]): a Co-Simulation step is one short integration, and that
//! crate starts each afresh (its first evaluation, its set-up, the step size and the last
//! derivative forgotten): the derived VanDerPol.fmu cost 2.5 to 4.9 times this code for the same
//! run (tests/benches/derived.rs). The states live on the stack; nothing allocates.

use super::weighted_rms;

/// The tableau's nodes and coefficients (Dormand and Prince 1980, as in DOPRI5).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
/// The error estimate's weights: the fifth-order solution less the fourth-order one.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// DOPRI5's step-size control: safety factor and the bounds of the change of step (its exponent
/// is 1/5, the error estimate being of order 4 + 1: [`fifth_root`]).
const SAFETY: f64 = 0.9;
const SHRINK_AT_MOST: f64 = 0.2;
const GROW_AT_MOST: f64 = 10.0;
/// Below this error the step grows by the most it may: SAFETY / err^(1/5) > GROW_AT_MOST holds
/// for err < (SAFETY / GROW_AT_MOST)^5 = 5.9049e-6 (this bound leaves a relative margin of
/// 1.6e-5 in the power, far beyond [`fifth_root`]'s error), so the clamp's answer is known
/// without the root, about a tenth of a short Co-Simulation step's arithmetic, where the
/// communication step is much shorter than the step the tolerance allows.
const GROWS_MOST_BELOW: f64 = 5.9e-6;
/// Below this error the proposal is 10 steps, by the clamp: (SAFETY / GROW_AT_MOST)^5 = 5.9049e-6
/// and a margin. There [`reaches_without_root`] leaves the question to the test on the value.
const CLAMPED_BELOW: f64 = 5.905e-6;
/// More accepted steps than this in one call is taken as a failure.
const MAX_STEPS: u32 = 100_000;

/// Why an integration stopped short.
#[derive(Debug)]
pub enum Failure {
    /// More than [`MAX_STEPS`] steps.
    TooManySteps(f64),
    /// The step size fell below the time's resolution.
    StepSize(f64),
    /// The stiffness test (DOPRI5's: h times the estimated dominant eigenvalue above 3.25 for 15
    /// accepted steps) held.
    Stiff(f64),
}

/// The step size the controller proposes, kept as what it comes from until its value is needed.
/// After a step that lands on a communication point, the proposal is mostly used only to see that
/// the next step lands on the next point too (`t + 1.01 h >= t1`), which the step and its error
/// decide without the root `err^(1/5)` (`fifth_root`, about a tenth of a short Co-Simulation
/// step's arithmetic); `Proposal::reaches` gives the same answer as the test on
/// [`Proposal::value`], bit for bit, so a run is the same whether the value was computed or not
/// (a restored FMU state carries the value).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Proposal {
    /// None: the next integration starts afresh, with HINIT's guess.
    #[default]
    Afresh,
    /// This step size (above zero).
    Step(f64),
    /// The one after an accepted step of size `step` (above zero) whose error norm was `err`
    /// (finite, at most 1): `step * accepted_step_growth(err)`.
    After {
        /// The accepted step's size.
        step: f64,
        /// Its error norm.
        err: f64,
    },
}

impl Proposal {
    /// The proposal of a step size `h`; zero (or anything not above it) is none.
    pub fn of(h: f64) -> Proposal {
        if h > 0.0 {
            Proposal::Step(h)
        } else {
            Proposal::Afresh
        }
    }

    /// The step size; 0 for none.
    pub fn value(&self) -> f64 {
        match *self {
            Proposal::Afresh => 0.0,
            Proposal::Step(h) => h,
            Proposal::After { step, err } => step * accepted_step_growth(err),
        }
    }

    /// Whether a step from `t` of the proposed size reaches `t1` (`t + 1.01 h >= t1`, the step
    /// then cut to land there), as that test on [`Proposal::value`] answers in floating point,
    /// without the root where the answer is certain without it. With `q = err^(1/5)` the value
    /// is `0.9 step / q`, so the test holds about where `err <= (1.01 0.9 step / (t1 - t))^5`;
    /// a margin of 1e-14 of the times' size on the distance (several hundred times the rounding of
    /// the sum `t + 1.01 h`) and 1e-5 on the fifth power (30 times the root's error there) leaves
    /// the uncertain band to the exact test.
    fn reaches(&self, t: f64, t1: f64) -> bool {
        if let Proposal::After { step, err } = *self {
            if let Some(certain) = reaches_without_root(step, err, t, t1) {
                return certain;
            }
        }
        t + 1.01 * self.value() >= t1
    }
}

/// [`Proposal::reaches`] for the proposal after an accepted step of size `step` and error `err`,
/// where the answer is certain without the root; `None` in the band left to the exact test.
fn reaches_without_root(step: f64, err: f64, t: f64, t1: f64) -> Option<bool> {
    // Below it no root is skipped (below GROWS_MOST_BELOW), or it is the band where the clamp
    // and the root meet.
    if err < CLAMPED_BELOW {
        return None;
    }
    let distance = t1 - t;
    // h = 0.9 step / err^(1/5) is at most 10 steps here (err^(1/5) >= 0.09): 11 bound it.
    let slack = 1e-14 * (t.abs() + t1.abs() + 11.0 * step);
    let reach = 1.01 * SAFETY * step;
    if (reach / (distance + slack)).powi(5) * (1.0 - 1e-5) > err {
        Some(true)
    } else if distance > slack && (reach / (distance - slack)).powi(5) * (1.0 + 1e-5) < err {
        Some(false)
    } else {
        None
    }
}

/// What an integration did.
pub struct Counts {
    /// Steps accepted and rejected, evaluations of `f`.
    pub accepted: u32,
    pub rejected: u32,
    pub evaluations: u32,
}

/// `y + h sum(a_i k_i)`.
#[inline(always)]
fn stage<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for (i, slot) in out.iter_mut().enumerate() {
        let mut sum = 0.0;
        for (a, k) in terms {
            sum += a * k[i];
        }
        *slot += h * sum;
    }
    out
}

/// Integrates y' = f(t, y) from (`t0`, `y`) to `t1` at relative tolerance `rtol` and absolute
/// tolerance `atol`, and leaves in `y`, `derivative` and `next_step` where it got to: the state at
/// `t1` (or at the end of the step `accepted` stopped at), the derivative there, and the step size
/// its controller proposes from there. On entry `derivative` is the derivative at (`t0`, `y`) when
/// the caller has it (the last step's end: nothing it depends on changed), and `next_step`, unless
/// [`Proposal::Afresh`], the step to start with (the controller's last proposal), else HINIT's
/// guess. After each accepted step, `accepted(t, y)` may stop the integration there (returning
/// true). On a failure `y` and `derivative` are as they were, and `next_step` of no use. They are
/// written in place, not returned: a caller that copied a returned state as a whole read it while
/// its parts were still being stored, and waited (on x86_64, a load the store buffer cannot
/// forward: a tenth of a short Co-Simulation step).
#[allow(clippy::too_many_arguments)]
pub fn integrate<const N: usize>(
    f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]),
    t0: f64,
    y: &mut [f64; N],
    derivative: &mut Option<[f64; N]>,
    t1: f64,
    next_step: &mut Proposal,
    (rtol, atol): (f64, f64),
    accepted: &mut impl FnMut(f64, &[f64; N]) -> bool,
) -> Result<Counts, Failure> {
    let mut evaluations = 0;
    let mut eval = |t: f64, y: &[f64; N], evaluations: &mut u32| {
        let mut d = [0.0; N];
        f(t, y, &mut d);
        *evaluations += 1;
        d
    };
    let scale = |y: &[f64; N], z: &[f64; N]| {
        let mut sc = [0.0; N];
        for i in 0..N {
            sc[i] = atol + rtol * y[i].abs().max(z[i].abs());
        }
        sc
    };
    let span = t1 - t0;
    let y0 = &*y;
    let mut k1 = match derivative {
        Some(d) => *d,
        None => eval(t0, y0, &mut evaluations),
    };
    if *next_step == Proposal::Afresh {
        // HINIT: a first step whose Euler error is about the tolerance, checked against a second
        // derivative from one more evaluation.
        let sc = scale(y0, y0);
        let (d0, d1) = (weighted_rms(y0, &sc), weighted_rms(&k1, &sc));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(span);
        let y1 = stage(y0, h0, &[(1.0, &k1)]);
        let f1 = eval(t0 + h0, &y1, &mut evaluations);
        let mut diff = [0.0; N];
        for i in 0..N {
            diff[i] = f1[i] - k1[i];
        }
        let d2 = weighted_rms(&diff, &sc) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            let x = 0.01 / d1.max(d2);
            // The controller's root (the same on every platform) where it is defined.
            if x.is_normal() {
                fifth_root(x)
            } else {
                x.powf(0.2)
            }
        };
        *next_step = Proposal::Step((100.0 * h0).min(h1).min(span));
    }
    // The proposal is worked on where it is kept: a copy of it, read back while its parts were
    // still being stored, waited as the state's would have.
    let h = next_step;
    let (mut t, mut y_now) = (t0, *y0);
    let (mut accepted_steps, mut rejected_steps) = (0, 0);
    let mut last_rejected = false;
    let (mut stiff_steps, mut nonstiff_steps) = (0, 0);
    loop {
        if accepted_steps >= MAX_STEPS {
            return Err(Failure::TooManySteps(t));
        }
        // The proposal after an accepted step is at least 0.9 times that step.
        let at_least = match *h {
            Proposal::After { step, .. } => 0.8999 * step,
            other => other.value(),
        };
        if at_least <= 10.0 * f64::EPSILON * t.abs().max(1.0)
            && h.value() <= 10.0 * f64::EPSILON * t.abs().max(1.0)
        {
            return Err(Failure::StepSize(t));
        }
        // The step that lands on t1 is cut to it (and one within rounding of it reaches it).
        let last = h.reaches(t, t1);
        let step = if last { t1 - t } else { h.value() };
        let k2 = eval(
            t + C2 * step,
            &stage(&y_now, step, &[(A21, &k1)]),
            &mut evaluations,
        );
        let k3 = eval(
            t + C3 * step,
            &stage(&y_now, step, &[(A31, &k1), (A32, &k2)]),
            &mut evaluations,
        );
        let k4 = eval(
            t + C4 * step,
            &stage(&y_now, step, &[(A41, &k1), (A42, &k2), (A43, &k3)]),
            &mut evaluations,
        );
        let k5 = eval(
            t + C5 * step,
            &stage(
                &y_now,
                step,
                &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)],
            ),
            &mut evaluations,
        );
        let y6 = stage(
            &y_now,
            step,
            &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
        );
        let t_new = if last { t1 } else { t + step };
        let k6 = eval(t_new, &y6, &mut evaluations);
        let y_new = stage(
            &y_now,
            step,
            &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
        );
        let k7 = eval(t_new, &y_new, &mut evaluations);
        let mut e = [0.0; N];
        for i in 0..N {
            e[i] = step
                * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        let err = weighted_rms(&e, &scale(&y_now, &y_new));
        if err <= 1.0 {
            accepted_steps += 1;
            // The stiffness test, every step: h times the eigenvalue the last stages estimate.
            let (mut num, mut den) = (0.0, 0.0);
            for i in 0..N {
                num += (k7[i] - k6[i]) * (k7[i] - k6[i]);
                den += (y_new[i] - y6[i]) * (y_new[i] - y6[i]);
            }
            if den > 0.0 && step * step * num / den > 3.25 * 3.25 {
                nonstiff_steps = 0;
                stiff_steps += 1;
                if stiff_steps == 15 {
                    return Err(Failure::Stiff(t));
                }
            } else if stiff_steps > 0 {
                nonstiff_steps += 1;
                if nonstiff_steps == 6 {
                    stiff_steps = 0;
                }
            }
            *h = if last_rejected {
                Proposal::Step((step * accepted_step_growth(err)).min(step))
            } else {
                Proposal::After { step, err }
            };
            last_rejected = false;
            (t, y_now, k1) = (t_new, y_new, k7);
            if accepted(t, &y_now) || last {
                *y = y_now;
                *derivative = Some(k1);
                return Ok(Counts {
                    accepted: accepted_steps,
                    rejected: rejected_steps,
                    evaluations,
                });
            }
        } else {
            rejected_steps += 1;
            last_rejected = true;
            *h = Proposal::Step(if err.is_finite() {
                step * (SAFETY / fifth_root(err)).max(SHRINK_AT_MOST)
            } else {
                step * SHRINK_AT_MOST
            });
        }
    }
}

/// The new step after an accepted one of error `err` (at most 1) is the step times this:
/// SAFETY / err^(1/5) within the bounds of the change (one division: the step times the
/// reciprocal of Hairer's `fac`, not over it).
fn accepted_step_growth(err: f64) -> f64 {
    if err < GROWS_MOST_BELOW {
        GROW_AT_MOST
    } else {
        (SAFETY / fifth_root(err)).clamp(SHRINK_AT_MOST, GROW_AT_MOST)
    }
}

/// `x^(1/5)` for a positive normal `x`, to a relative 7e-8 (a step-size controller, with its
/// safety factor 0.9, needs far less), in plain arithmetic: half the time of libm's `pow` in a
/// dependent chain, and the same result on every platform, where each libm rounds its own way.
/// With `x = m 2^(5k + r)`, `m` in [1, 2) and `r` in 0..5, the root is
/// `m^(1/5) 2^(r/5) 2^k`; `m^(1/5)` is a polynomial of degree 7 in `m - 1.5` (a Chebyshev fit of
/// the relative error, made with numpy), evaluated in Estrin's scheme.
fn fifth_root(x: f64) -> f64 {
    const C: [f64; 8] = [
        1.0844717868489293,
        0.144596175495857,
        -0.038561220757860545,
        0.015426746109210084,
        -0.0071497196190728795,
        0.0036026628117178682,
        -0.00226477244106279,
        0.0013001868044602467,
    ];
    /// 2^(r/5) for r in 0..5.
    const FIFTHS: [f64; 5] = [
        1.0,
        1.148_698_354_997_035,
        1.319_507_910_772_894_3,
        1.515_716_566_510_398,
        1.741_101_126_592_248_6,
    ];
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & ((1 << 52) - 1)) | (1023 << 52));
    let (k, r) = (e.div_euclid(5), e.rem_euclid(5) as usize);
    let u = m - 1.5;
    let (u2, u4) = (u * u, u * u * u * u);
    let root_m = (C[0] + C[1] * u + (C[2] + C[3] * u) * u2)
        + (C[4] + C[5] * u + (C[6] + C[7] * u) * u2) * u4;
    root_m * FIFTHS[r] * f64::from_bits(((k + 1023) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The growth without the root below GROWS_MOST_BELOW is the clamp's, bit for bit, and so is
    /// every growth above it: errors from 0 to 1, dense around the bound.
    #[test]
    fn the_step_growth_skips_the_root_only_where_the_clamp_decides() {
        let clamped = |err: f64| (SAFETY / fifth_root(err)).clamp(SHRINK_AT_MOST, GROW_AT_MOST);
        let bound = (SAFETY / GROW_AT_MOST).powi(5);
        let mut errs = vec![0.0, f64::MIN_POSITIVE, 1e-300, 1e-12, 1e-7, 1.0];
        errs.extend((-4000..=4000).map(|k| bound * (1.0 + k as f64 * 1e-6)));
        errs.extend((0..=1000).map(|k| k as f64 / 1000.0));
        for err in errs {
            assert_eq!(
                accepted_step_growth(err).to_bits(),
                clamped(err).to_bits(),
                "err = {err:e}"
            );
        }
        // The bound is where the clamp starts to decide.
        assert!(clamped(bound * (1.0 + 1e-3)) < GROW_AT_MOST);
        assert!(GROWS_MOST_BELOW < bound && bound < CLAMPED_BELOW);
    }

    /// The root is within 7e-8 of libm's power over the range of normal numbers, dense within
    /// each octave and across the five residues of the exponent.
    #[test]
    fn the_fifth_root_is_the_power_to_its_accuracy() {
        let mut worst: f64 = 0.0;
        for e in -1022..=1023 {
            for j in 0..64 {
                let x = (1.0 + j as f64 / 64.0 + 1e-3) * 2f64.powi(e);
                if !x.is_normal() {
                    continue;
                }
                worst = worst.max((fifth_root(x) / x.powf(0.2) - 1.0).abs());
            }
        }
        assert!(worst < 7e-8, "{worst:e}");
        assert!((fifth_root(32.0) - 2.0).abs() < 2e-7 && (fifth_root(1e-5) - 0.1).abs() < 1e-8);
    }

    /// `reaches` answers as the test on the computed value, for errors and distances dense around
    /// the boundary of the test, at times from 0 to 1e6 (where the sum's rounding is largest
    /// against a short step), and for steps far from it.
    #[test]
    fn reaching_the_end_is_decided_as_on_the_value() {
        let mut rng = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut far, mut far_decided) = (0, 0);
        for t in [0.0, 1e-3, 0.37, 1.0, 19.99, 1e3, 123_456.789, 1e6] {
            for _ in 0..20_000 {
                let step = 10f64.powf(-6.0 + 6.0 * uniform());
                let err = 5e-6 + (1.0 - 5e-6) * uniform().powi(3);
                let proposal = Proposal::After { step, err };
                let h = proposal.value();
                // Ends around the boundary t + 1.01 h, from a hundredth of an ulp-scale to 10 %.
                let spread = 10f64.powf(-15.0 + 14.0 * uniform());
                let offset = (uniform() * 2.0 - 1.0) * spread * (t + 1.01 * h);
                let t1 = t + 1.01 * h + offset;
                if t1 <= t {
                    continue;
                }
                assert_eq!(
                    proposal.reaches(t, t1),
                    t + 1.01 * h >= t1,
                    "t {t:e}, t1 {t1:e}, step {step:e}, err {err:e}"
                );
                // Beyond the margins (1e-5 on the fifth power, a fifth of it on the distance, and
                // the times' slack), the root is not computed.
                let margin = 3e-6 * (t1 - t) + 1e-13 * (t.abs() + t1.abs() + 11.0 * step);
                if err > 5.905e-6 && offset.abs() > margin {
                    far += 1;
                    far_decided += reaches_without_root(step, err, t, t1).is_some() as usize;
                }
            }
        }
        assert!(far > 50_000);
        assert_eq!(far_decided, far);
        // Far from the boundary, both ways: a communication step much shorter than the
        // proposal, and much longer.
        let p = Proposal::After {
            step: 0.01,
            err: 1e-3,
        };
        assert!(p.reaches(5.0, 5.01) && !p.reaches(5.0, 6.0));
        assert_eq!(Proposal::of(0.0), Proposal::Afresh);
        assert_eq!(Proposal::of(0.5).value(), 0.5);
    }

    /// y' = -y from 1: exp(-t), to the tolerance, in one call and in many with the step size and
    /// the derivative carried from one to the next (the same points, the same result to rounding).
    #[test]
    fn it_meets_its_tolerance_and_carries_over() {
        let mut f = |_t: f64, y: &[f64; 1], d: &mut [f64; 1]| d[0] = -y[0];
        let tol = (1e-10, 1e-12);
        let mut once = [1.0];
        integrate(
            &mut f,
            0.0,
            &mut once,
            &mut None,
            5.0,
            &mut Proposal::Afresh,
            tol,
            &mut |_, _| false,
        )
        .unwrap_or_else(|_| panic!("integrates"));
        assert!((once[0] - (-5.0f64).exp()).abs() < 1e-10);
        let (mut y, mut d, mut h) = ([1.0], None, Proposal::Afresh);
        let (mut evaluations, mut steps) = (0, 0);
        for k in 0..50 {
            let r = integrate(
                &mut f,
                k as f64 * 0.1,
                &mut y,
                &mut d,
                (k + 1) as f64 * 0.1,
                &mut h,
                tol,
                &mut |_, _| false,
            )
            .unwrap_or_else(|_| panic!("integrates"));
            evaluations += r.evaluations;
            steps += r.accepted + r.rejected;
        }
        assert!((y[0] - (-5.0f64).exp()).abs() < 1e-10, "{}", y[0]);
        // Six evaluations a step, and two more for the first (its derivative, HINIT's second):
        // nothing restarts at the communication points.
        assert_eq!(evaluations, 6 * steps + 2);
    }

    /// A stiff problem is refused by the stiffness test rather than crawled through.
    #[test]
    fn a_stiff_problem_is_found_stiff() {
        let mut f = |t: f64, y: &[f64; 1], d: &mut [f64; 1]| d[0] = -1e6 * (y[0] - t.cos());
        let r = integrate(
            &mut f,
            0.0,
            &mut [0.0],
            &mut None,
            10.0,
            &mut Proposal::Afresh,
            (1e-6, 1e-8),
            &mut |_, _| false,
        );
        assert!(matches!(r, Err(Failure::Stiff(_))));
    }
}
