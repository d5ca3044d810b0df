//! Radau IIA of order 5 as Hairer and Wanner give it (Solving Ordinary Differential Equations II,
//! IV.8, their code RADAU5): the three stage equations solved by simplified Newton iterations,
//! transformed to one real and one complex system of the model's size; the iterations started
//! from the last step's collocation polynomial; their error estimate, step-size control (with
//! Gustafsson's predictive controller), and rules for keeping the Jacobian and the
//! decompositions; each step cut to land on the end of the interval.
//!
//! Written here rather than taken from the crate differential-equations (as it was until this
//! module): that crate's Radau5 keeps its matrices in a general dense type, which is a quarter of a
//! stiff model's run in index arithmetic, and its finite differences perturb a small state
//! by 1.5e-8 whatever its scale (Robertson's y2 is 1e-5). Here the matrices are nalgebra's
//! fixed-size ones, on the stack, and the whole integration ([`Radau`]) is kept from one
//! communication point to the next: the step size, the Jacobian, the decompositions and the
//! collocation polynomial. Nothing allocates per step.

use nalgebra::{Complex, SMatrix, SVector};

/// The nodes c1, c2 (c3 = 1): (4 -+ sqrt 6) / 10.
const C1: f64 = 0.15505102572168222;
const C2: f64 = 0.6449489742783178;

/// T, whose columns take A^-1 to its real Schur form, and its inverse (RADAU5's T and TI):
/// T^-1 A^-1 T = [[GAMMA, 0, 0], [0, ALPHA, -BETA], [0, BETA, ALPHA]] (unit test).
const T: [[f64; 3]; 3] = [
    [
        0.09123239487089295,
        -0.1412552950209542,
        -0.030029194105147424,
    ],
    [0.241717932707107, 0.20412935229379994, 0.3829421127572619],
    [0.966048182615093, 1.0, 0.0],
];
const TI: [[f64; 3]; 3] = [
    [4.325579890063156, 0.3391992518158099, 0.5417705399358747],
    [-4.178718591551905, -0.3276828207610624, 0.47662355450055055],
    [-0.5028726349457864, 2.5719269498556057, -0.5960392048282249],
];
/// The real eigenvalue of A^-1 and the real and imaginary parts of its complex pair.
const GAMMA: f64 = 3.6378342527444962;
const ALPHA: f64 = 2.6810828736277523;
const BETA: f64 = 3.0504301992474105;

/// The error estimate's weights on the stages (over h): (-13 -+ 7 sqrt 6) / 3, -1 / 3.
const D: [f64; 3] = [-10.048809399827414, 1.382142733160748, -1.0 / 3.0];

/// RADAU5's step-size control: the safety factor, the bounds of the change of step (a step at
/// most 8 times, at least a fifth of the last), at most 7 Newton iterations a step.
const SAFETY: f64 = 0.9;
const GROW_AT_MOST: f64 = 8.0;
const SHRINK_AT_MOST: f64 = 0.2;
const NEWTON_ITERATIONS: u32 = 7;
/// Newton's contraction below which the Jacobian is kept for the next step.
const KEEP_JACOBIAN_BELOW: f64 = 1e-3;
/// The ratio of a new step to the last within which the decompositions are kept too.
const KEEP_STEP: (f64, f64) = (1.0, 1.2);
/// The unit round-off RADAU5 assumes.
const UROUND: f64 = 1e-16;
/// More steps (accepted and rejected) than this in one interval is taken as a failure.
const MAX_STEPS: u32 = 100_000;
/// More singular iteration matrices than this in a row is taken as a failure.
const MAX_SINGULAR: u32 = 5;

type Vector<const N: usize> = SVector<f64, N>;
type Square<const N: usize> = SMatrix<f64, N, N>;
type ComplexSquare<const N: usize> = SMatrix<Complex<f64>, N, N>;

/// A Radau IIA integration at a point: what it needs to go on from there.
#[derive(Clone)]
pub struct Radau<const N: usize> {
    t: f64,
    y: Vector<N>,
    /// The derivative at (t, y).
    f: Vector<N>,
    /// The step to try next.
    h: f64,
    /// The Jacobian, and whether it was computed at (t, y).
    jacobian: Square<N>,
    jacobian_fresh: bool,
    /// The decompositions of GAMMA / h - J and (ALPHA + i BETA) / h - J, made for step `lu_h`
    /// from the Jacobian as it is (NaN: none).
    real: Lu<f64, N>,
    complex: Lu<Complex<f64>, N>,
    lu_h: f64,
    /// The last accepted step's stage increments and its length: its collocation polynomial
    /// starts the next step's iterations (none: start them from zero).
    last: Option<([Vector<N>; 3], f64)>,
    /// No step accepted yet; the last step was rejected.
    first: bool,
    rejected: bool,
    /// Newton's convergence rate as last estimated, and its contraction.
    faccon: f64,
    theta: f64,
    /// Gustafsson's controller: the last accepted step and its error.
    accepted_h: f64,
    accepted_err: f64,
    accepted_count: u32,
    /// Singular iteration matrices in a row.
    singular: u32,
    /// RADAU5's tolerances (see [`Radau::start`]) and Newton's.
    rtol: f64,
    atol: f64,
    newton_tol: f64,
}

/// How one interval ended.
pub struct Reached<const N: usize> {
    /// The state at the end of the interval, or at the end of the step `accepted` stopped at.
    pub y: [f64; N],
    /// Steps accepted and rejected, evaluations of the derivatives (the finite-difference
    /// Jacobian's included).
    pub accepted: u32,
    pub rejected: u32,
    pub evaluations: u32,
    /// `accepted` stopped the integration (it is then not at the end of the interval).
    pub stopped: bool,
}

/// Why an interval could not be integrated, in words (the time included).
#[derive(Debug)]
pub struct Failure(pub String);

/// The model's equations as the method sees them: the derivatives, and the Jacobian at a point
/// when the author gives it exactly (false: the method takes finite differences).
pub trait Equations<const N: usize> {
    /// Writes the derivatives at (`t`, `y`) into `dy`.
    fn derivatives(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]);
    /// Writes the Jacobian at (`t`, `y`) into `j` and returns true, or returns false.
    fn jacobian(&mut self, t: f64, y: &[f64; N], j: &mut [[f64; N]; N]) -> bool;
}

impl<const N: usize> Radau<N> {
    /// An integration starting at (`t`, `y`) with first step `h`, at relative tolerance `rtol`
    /// and absolute `atol`, which it reads as RADAU5 does: the local error is held to
    /// 0.1 rtol^(2/3), the absolute tolerance in the same proportion to it.
    pub fn start(
        eq: &mut impl Equations<N>,
        t: f64,
        y: &[f64; N],
        h: f64,
        (rtol, atol): (f64, f64),
        evaluations: &mut u32,
    ) -> Self {
        let local = 0.1 * rtol.powf(2.0 / 3.0);
        let y = Vector::<N>::from(*y);
        let f = eval(eq, t, &y, evaluations);
        let mut r = Radau {
            t,
            y,
            f,
            h,
            jacobian: Square::<N>::zeros(),
            jacobian_fresh: false,
            real: Lu::factor(Square::<N>::identity()),
            complex: Lu::factor(ComplexSquare::<N>::identity()),
            lu_h: f64::NAN,
            last: None,
            first: true,
            rejected: false,
            faccon: 1.0,
            theta: 0.0,
            accepted_h: h,
            accepted_err: 1e-2,
            accepted_count: 0,
            singular: 0,
            rtol: local,
            atol: local * (atol / rtol),
            newton_tol: (10.0 * UROUND / local).max(0.03f64.min(local.sqrt())),
        };
        r.new_jacobian(eq, evaluations);
        r
    }

    /// The point it is at.
    pub fn at(&self) -> (f64, [f64; N]) {
        (self.t, self.y.into())
    }

    /// Integrates to `t1`, the last step cut to land on it. `accepted` sees each accepted step's
    /// end and may stop the integration there (true).
    pub fn integrate(
        &mut self,
        eq: &mut impl Equations<N>,
        t1: f64,
        accepted: &mut impl FnMut(f64, &[f64; N]) -> bool,
    ) -> Result<Reached<N>, Failure> {
        let mut out = Reached {
            y: self.y.into(),
            accepted: 0,
            rejected: 0,
            evaluations: 0,
            stopped: false,
        };
        while self.t < t1 {
            if out.accepted + out.rejected >= MAX_STEPS {
                return Err(Failure(format!(
                    "too many steps (stopped at t = {})",
                    self.t
                )));
            }
            // A step that would end within 1 % of the point is stretched to it: no sliver is left.
            let landing = self.t + 1.01 * self.h >= t1;
            if landing {
                self.h = t1 - self.t;
            }
            if 0.1 * self.h.abs() <= self.t.abs() * UROUND {
                return Err(Failure(format!(
                    "the step size fell to nothing at t = {}",
                    self.t
                )));
            }
            if self.step(eq, if landing { Some(t1) } else { None }, &mut out)? {
                out.accepted += 1;
                if accepted(self.t, &self.y.into()) {
                    out.stopped = true;
                    break;
                }
            } else {
                out.rejected += 1;
            }
        }
        out.y = self.y.into();
        Ok(out)
    }

    /// Decomposes GAMMA / h - J and (ALPHA + i BETA) / h - J for steps of `h`.
    fn decompose(&mut self, h: f64) {
        let real = Square::<N>::identity() * (GAMMA / h) - self.jacobian;
        let complex = ComplexSquare::<N>::from_fn(|i, k| {
            let diagonal = if i == k {
                Complex::new(ALPHA / h, BETA / h)
            } else {
                Complex::new(0.0, 0.0)
            };
            diagonal - Complex::new(self.jacobian[(i, k)], 0.0)
        });
        self.real = Lu::factor(real);
        self.complex = Lu::factor(complex);
        self.lu_h = h;
    }

    fn new_jacobian(&mut self, eq: &mut impl Equations<N>, evaluations: &mut u32) {
        let mut exact = [[0.0; N]; N];
        if eq.jacobian(self.t, &self.y.into(), &mut exact) {
            self.jacobian = Square::<N>::from_fn(|i, k| exact[i][k]);
        } else {
            // RADAU5's increments: sqrt(uround * max(1e-5, |y_k|)), to the state's own scale.
            for k in 0..N {
                let delta = (UROUND * 1e-5f64.max(self.y[k].abs())).sqrt();
                let mut yk = self.y;
                yk[k] += delta;
                let fk = eval(eq, self.t, &yk, evaluations);
                self.jacobian.set_column(k, &((fk - self.f) / delta));
            }
        }
        self.jacobian_fresh = true;
        self.lu_h = f64::NAN;
    }

    /// One step of size `self.h` (ending exactly on `end` when given): true if accepted. Either
    /// way `self.h` is the step to try next.
    fn step(
        &mut self,
        eq: &mut impl Equations<N>,
        end: Option<f64>,
        out: &mut Reached<N>,
    ) -> Result<bool, Failure> {
        let h = self.h;
        if self.lu_h != h {
            self.decompose(h);
        }
        let scale = self.y.map(|v| self.atol + self.rtol * v.abs());
        // The stage increments Z, started from the last collocation polynomial, and W = T^-1 Z.
        let mut z = match &self.last {
            Some((zl, hl)) => {
                let r = h / hl;
                [C1, C2, 1.0].map(|c| collocation(zl, 1.0 + c * r) - zl[2])
            }
            None => [Vector::<N>::zeros(); 3],
        };
        let mut w = transform(&TI, &z);
        self.faccon = self.faccon.max(UROUND).powf(0.8);
        self.theta = KEEP_JACOBIAN_BELOW;
        let (mut previous, mut iterations) = (0.0, 0);
        loop {
            if iterations >= NEWTON_ITERATIONS {
                return self.newton_failed(eq, out);
            }
            iterations += 1;
            let k = [0, 1, 2].map(|i| {
                let c = [C1, C2, 1.0][i];
                eval(eq, self.t + c * h, &(self.y + z[i]), &mut out.evaluations)
            });
            let tk = transform(&TI, &k);
            let mut dw0 = tk[0] - w[0] * (GAMMA / h);
            let r2 = tk[1] - w[1] * (ALPHA / h) + w[2] * (BETA / h);
            let r3 = tk[2] - w[2] * (ALPHA / h) - w[1] * (BETA / h);
            let mut dw12 = SVector::<Complex<f64>, N>::from_fn(|i, _| Complex::new(r2[i], r3[i]));
            if !self.real.solve_mut(&mut dw0) || !self.complex.solve_mut(&mut dw12) {
                return self.singular_matrix(eq, out);
            }
            let dw1 = dw12.map(|c| c.re);
            let dw2 = dw12.map(|c| c.im);
            let mut sum = 0.0;
            for i in 0..N {
                let s = scale[i];
                sum += (dw0[i] / s).powi(2) + (dw1[i] / s).powi(2) + (dw2[i] / s).powi(2);
            }
            let norm = if N == 0 {
                0.0
            } else {
                (sum / (3 * N) as f64).sqrt()
            };
            if iterations > 1 {
                let ratio = norm / previous;
                self.theta = if iterations == 2 {
                    ratio
                } else {
                    (ratio * self.theta).sqrt()
                };
                if self.theta >= 0.99 {
                    return self.newton_failed(eq, out);
                }
                self.faccon = self.theta / (1.0 - self.theta);
                // The convergence the remaining iterations can reach: too slow, a smaller step.
                let left = NEWTON_ITERATIONS - 1 - iterations;
                let reach = self.faccon * norm * self.theta.powi(left as i32) / self.newton_tol;
                if reach >= 1.0 {
                    let q = reach.clamp(1e-4, 20.0);
                    self.h = h * 0.8 * q.powf(-1.0 / (4.0 + left as f64));
                    self.rejected = true;
                    return Ok(false);
                }
            }
            previous = norm.max(UROUND);
            w[0] += dw0;
            w[1] += dw1;
            w[2] += dw2;
            z = transform(&T, &w);
            if self.faccon * norm <= self.newton_tol {
                break;
            }
        }
        self.singular = 0;
        // The error estimate, filtered through (GAMMA / h - J)^-1, once more where it is large
        // on a first or rejected step (the estimate's stiff components).
        let weighted = (z[0] * D[0] + z[1] * D[1] + z[2] * D[2]) / h;
        let mut e = self.f + weighted;
        // E1 was regular for the iterations.
        self.real.solve_mut(&mut e);
        let mut err = norm_of(&e, &scale).max(1e-10);
        if err >= 1.0 && (self.first || self.rejected) {
            let fe = eval(eq, self.t, &(self.y + e), &mut out.evaluations);
            e = fe + weighted;
            self.real.solve_mut(&mut e);
            err = norm_of(&e, &scale).max(1e-10);
        }
        let fac = SAFETY.min(
            SAFETY * (1 + 2 * NEWTON_ITERATIONS) as f64
                / (iterations + 2 * NEWTON_ITERATIONS) as f64,
        );
        let mut quot = (err.powf(0.25) / fac).clamp(1.0 / GROW_AT_MOST, 1.0 / SHRINK_AT_MOST);
        if err >= 1.0 {
            self.rejected = true;
            self.h = if self.first { 0.1 * h } else { h / quot };
            if !self.jacobian_fresh {
                self.new_jacobian(eq, &mut out.evaluations);
            }
            return Ok(false);
        }
        self.accepted_count += 1;
        if self.accepted_count > 1 {
            let gustafsson =
                (self.accepted_h / h) * (err * err / self.accepted_err).powf(0.25) / SAFETY;
            quot = quot.max(gustafsson.clamp(1.0 / GROW_AT_MOST, 1.0 / SHRINK_AT_MOST));
        }
        self.accepted_h = h;
        self.accepted_err = err.max(1e-2);
        let mut h_new = h / quot;
        if self.rejected {
            h_new = h_new.min(h);
        }
        self.t = end.unwrap_or(self.t + h);
        self.y += z[2];
        self.f = eval(eq, self.t, &self.y, &mut out.evaluations);
        self.last = Some((z, h));
        self.first = false;
        self.rejected = false;
        self.jacobian_fresh = false;
        let ratio = h_new / h;
        if self.theta <= KEEP_JACOBIAN_BELOW && ratio >= KEEP_STEP.0 && ratio <= KEEP_STEP.1 {
            // Keep the step, the Jacobian and the decompositions.
            return Ok(true);
        }
        self.h = h_new;
        if self.theta > KEEP_JACOBIAN_BELOW {
            self.new_jacobian(eq, &mut out.evaluations);
        }
        Ok(true)
    }

    /// Newton diverged or needed too many iterations: half the step, from a fresh Jacobian.
    fn newton_failed(
        &mut self,
        eq: &mut impl Equations<N>,
        out: &mut Reached<N>,
    ) -> Result<bool, Failure> {
        self.h *= 0.5;
        self.rejected = true;
        if !self.jacobian_fresh {
            self.new_jacobian(eq, &mut out.evaluations);
        }
        Ok(false)
    }

    fn singular_matrix(
        &mut self,
        eq: &mut impl Equations<N>,
        out: &mut Reached<N>,
    ) -> Result<bool, Failure> {
        self.singular += 1;
        if self.singular > MAX_SINGULAR {
            return Err(Failure(format!(
                "the iteration matrix was singular {} times in a row at t = {}",
                self.singular, self.t
            )));
        }
        self.newton_failed(eq, out)
    }
}

/// What Gaussian elimination needs of a number: f64 or a complex one.
trait Field:
    Copy
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + nalgebra::Scalar
{
    /// The size that picks the pivot.
    fn magnitude(self) -> f64;
    fn is_zero(self) -> bool;
}

impl Field for f64 {
    fn magnitude(self) -> f64 {
        self.abs()
    }
    fn is_zero(self) -> bool {
        self == 0.0
    }
}

impl Field for Complex<f64> {
    fn magnitude(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    fn is_zero(self) -> bool {
        self.re == 0.0 && self.im == 0.0
    }
}

/// An LU decomposition with partial pivoting of an N x N matrix, on the stack. nalgebra's needs
/// its dimension as a type-level number, which a const generic state count is not.
#[derive(Clone)]
struct Lu<T, const N: usize> {
    /// L below the diagonal (unit diagonal implied), U on and above it.
    lu: SMatrix<T, N, N>,
    /// The row swapped with row k at step k.
    pivots: [usize; N],
    singular: bool,
}

impl<T: Field, const N: usize> Lu<T, N> {
    fn factor(mut a: SMatrix<T, N, N>) -> Self {
        let mut pivots = [0; N];
        let mut singular = false;
        for k in 0..N {
            let p = (k..N)
                .max_by(|&i, &j| a[(i, k)].magnitude().total_cmp(&a[(j, k)].magnitude()))
                .unwrap_or(k);
            pivots[k] = p;
            if p != k {
                a.swap_rows(k, p);
            }
            let pivot = a[(k, k)];
            if pivot.is_zero() || !pivot.magnitude().is_finite() {
                singular = true;
                continue;
            }
            for i in k + 1..N {
                let l = a[(i, k)] / pivot;
                a[(i, k)] = l;
                for j in k + 1..N {
                    a[(i, j)] = a[(i, j)] - l * a[(k, j)];
                }
            }
        }
        Lu {
            lu: a,
            pivots,
            singular,
        }
    }

    /// Solves A x = b in place; false if A is singular.
    fn solve_mut(&self, b: &mut SVector<T, N>) -> bool {
        if self.singular {
            return false;
        }
        for k in 0..N {
            b.swap_rows(k, self.pivots[k]);
        }
        for i in 0..N {
            for j in 0..i {
                b[i] = b[i] - self.lu[(i, j)] * b[j];
            }
        }
        for i in (0..N).rev() {
            for j in i + 1..N {
                b[i] = b[i] - self.lu[(i, j)] * b[j];
            }
            b[i] = b[i] / self.lu[(i, i)];
        }
        true
    }
}

/// How many numbers [`Radau::words`] writes for `n` states.
pub fn words(n: usize) -> usize {
    n * n + 5 * n + 17
}

impl<const N: usize> crate::model::CarriedIntegration for Radau<N> {
    fn boxed_clone(&self) -> Box<dyn crate::model::CarriedIntegration> {
        Box::new(self.clone())
    }

    /// Everything but the decompositions, which [`Radau::from_words`] makes again from the
    /// Jacobian and their step (the same operations on the same numbers: the same bits).
    fn words(&self) -> Vec<f64> {
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        let mut w = Vec::with_capacity(words(N));
        w.push(self.t);
        w.extend(self.y.iter());
        w.extend(self.f.iter());
        w.push(self.h);
        for i in 0..N {
            w.extend((0..N).map(|k| self.jacobian[(i, k)]));
        }
        w.push(flag(self.jacobian_fresh));
        w.push(self.lu_h);
        w.push(flag(self.last.is_some()));
        let (z, h_last) = self.last.unwrap_or(([Vector::<N>::zeros(); 3], 0.0));
        for zi in &z {
            w.extend(zi.iter());
        }
        w.push(h_last);
        w.extend([
            flag(self.first),
            flag(self.rejected),
            self.faccon,
            self.theta,
        ]);
        w.extend([self.accepted_h, self.accepted_err]);
        w.extend([f64::from(self.accepted_count), f64::from(self.singular)]);
        w.extend([self.rtol, self.atol, self.newton_tol]);
        w
    }
}

impl<const N: usize> Radau<N> {
    /// The integration `carried` holds: kept in memory, or read back from a serialized FMU
    /// state; none if it is neither (another solver's, another state count).
    pub fn resumed(carried: Box<dyn crate::model::CarriedIntegration>) -> Option<Box<Self>> {
        match (carried as Box<dyn std::any::Any>).downcast::<Self>() {
            Ok(r) => Some(r),
            Err(other) => other
                .downcast::<crate::model::SavedIntegration>()
                .ok()
                .and_then(|saved| Self::from_words(&saved.0))
                .map(Box::new),
        }
    }

    /// The integration [`crate::model::CarriedIntegration::words`] wrote, or none if `w` is not
    /// one (of this state count, its flags 0 or 1, its counts whole, its numbers finite but for
    /// the decompositions' step, NaN when there are none).
    pub fn from_words(w: &[f64]) -> Option<Self> {
        if w.len() != words(N) {
            return None;
        }
        let finite = w
            .iter()
            .enumerate()
            .all(|(i, v)| v.is_finite() || i == 2 + 2 * N + N * N + 1);
        if !finite {
            return None;
        }
        let mut at = 0;
        let mut next = || {
            at += 1;
            w[at - 1]
        };
        let flag = |v: f64| (v == 0.0 || v == 1.0).then_some(v == 1.0);
        let count =
            |v: f64| (v >= 0.0 && v.fract() == 0.0 && v <= f64::from(u32::MAX)).then_some(v as u32);
        let t = next();
        let y = Vector::<N>::from_fn(|_, _| next());
        let f = Vector::<N>::from_fn(|_, _| next());
        let h = next();
        let mut jacobian = Square::<N>::zeros();
        for i in 0..N {
            for k in 0..N {
                jacobian[(i, k)] = next();
            }
        }
        let jacobian_fresh = flag(next())?;
        let lu_h = next();
        let has_last = flag(next())?;
        let z = [0, 1, 2].map(|_| Vector::<N>::from_fn(|_, _| next()));
        let h_last = next();
        let (first, rejected) = (flag(next())?, flag(next())?);
        let (faccon, theta, accepted_h, accepted_err) = (next(), next(), next(), next());
        let (accepted_count, singular) = (count(next())?, count(next())?);
        let (rtol, atol, newton_tol) = (next(), next(), next());
        // Every number but lu_h is finite (above): a step is positive, lu_h one or NaN.
        let decomposed_for_a_step = lu_h.is_nan() || lu_h > 0.0;
        if h <= 0.0 || !decomposed_for_a_step || (has_last && h_last <= 0.0) {
            return None;
        }
        let mut r = Radau {
            t,
            y,
            f,
            h,
            jacobian,
            jacobian_fresh,
            real: Lu::factor(Square::<N>::identity()),
            complex: Lu::factor(ComplexSquare::<N>::identity()),
            lu_h: f64::NAN,
            last: has_last.then_some((z, h_last)),
            first,
            rejected,
            faccon,
            theta,
            accepted_h,
            accepted_err,
            accepted_count,
            singular,
            rtol,
            atol,
            newton_tol,
        };
        if !lu_h.is_nan() {
            r.decompose(lu_h);
        }
        Some(r)
    }
}

fn eval<const N: usize>(
    eq: &mut impl Equations<N>,
    t: f64,
    y: &Vector<N>,
    evaluations: &mut u32,
) -> Vector<N> {
    let mut d = [0.0; N];
    eq.derivatives(t, &(*y).into(), &mut d);
    *evaluations += 1;
    Vector::<N>::from(d)
}

/// `m` applied to the three stage vectors (as m (x) I).
fn transform<const N: usize>(m: &[[f64; 3]; 3], v: &[Vector<N>; 3]) -> [Vector<N>; 3] {
    [0, 1, 2].map(|r| v[0] * m[r][0] + v[1] * m[r][1] + v[2] * m[r][2])
}

/// The weighted RMS norm of `v` with scales `s`.
fn norm_of<const N: usize>(v: &Vector<N>, s: &Vector<N>) -> f64 {
    super::weighted_rms(&(*v).into(), &(*s).into())
}

/// The collocation polynomial of a step with stage increments `z` (through (0, 0) and
/// (c_i, z_i)) at `s`, in units of that step (Lagrange's form).
fn collocation<const N: usize>(z: &[Vector<N>; 3], s: f64) -> Vector<N> {
    const NODES: [f64; 4] = [0.0, C1, C2, 1.0];
    let mut out = Vector::<N>::zeros();
    for i in 1..4 {
        let mut l = 1.0;
        for (m, &node) in NODES.iter().enumerate() {
            if m != i {
                l *= (s - node) / (NODES[i] - node);
            }
        }
        out += z[i - 1] * l;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coefficient matrix A, row by row (Radau IIA, s = 3): the method T and TI transform.
    const A: [[f64; 3]; 3] = [
        [
            0.19681547722366044,
            -0.06553542585019838,
            0.02377097434822015,
        ],
        [
            0.3944243147390873,
            0.29207341166522843,
            -0.04154875212599792,
        ],
        [0.37640306270046725, 0.5124858261884216, 0.1111111111111111],
    ];

    fn sqrt6() -> f64 {
        6f64.sqrt()
    }

    #[test]
    fn the_constants_are_the_methods() {
        let s6 = sqrt6();
        assert!((C1 - (4.0 - s6) / 10.0).abs() < 1e-16 && (C2 - (4.0 + s6) / 10.0).abs() < 1e-16);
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
        for i in 0..3 {
            for k in 0..3 {
                assert!((A[i][k] - a[i][k]).abs() < 1e-16, "A[{i}][{k}]");
            }
        }
        // A's rows sum to the nodes, and the last row is the weights (stiffly accurate).
        for (i, c) in [C1, C2, 1.0].iter().enumerate() {
            assert!((A[i].iter().sum::<f64>() - c).abs() < 1e-15);
        }
        let d = [
            -(13.0 + 7.0 * s6) / 3.0,
            (-13.0 + 7.0 * s6) / 3.0,
            -1.0 / 3.0,
        ];
        for i in 0..3 {
            assert!((D[i] - d[i]).abs() < 1e-15);
        }
        // T^-1 A^-1 T is the real Schur form with GAMMA, ALPHA +- i BETA.
        let am = nalgebra::Matrix3::from_fn(|i, k| A[i][k]);
        let t = nalgebra::Matrix3::from_fn(|i, k| T[i][k]);
        let ti = nalgebra::Matrix3::from_fn(|i, k| TI[i][k]);
        assert!((ti * t - nalgebra::Matrix3::identity()).norm() < 1e-14);
        let schur = ti * am.try_inverse().unwrap() * t;
        let want = nalgebra::Matrix3::new(GAMMA, 0.0, 0.0, 0.0, ALPHA, -BETA, 0.0, BETA, ALPHA);
        assert!((schur - want).norm() < 1e-13, "{schur}");
        // RADAU5's closed forms of the eigenvalues.
        let (c81, c9) = (81f64.cbrt(), 9f64.cbrt());
        let (u, al, be) = (
            (6.0 + c81 - c9) / 30.0,
            (12.0 - c81 + c9) / 60.0,
            (c81 + c9) * 3f64.sqrt() / 60.0,
        );
        let cno = al * al + be * be;
        assert!((GAMMA - 1.0 / u).abs() < 1e-14);
        assert!((ALPHA - al / cno).abs() < 1e-14 && (BETA - be / cno).abs() < 1e-14);
    }

    #[test]
    fn the_decomposition_solves_real_and_complex_systems() {
        let a = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 4.0, -1.0, 3.0);
        let x = Vector::<3>::new(1.0, -2.0, 0.5);
        let mut b = a * x;
        assert!(Lu::factor(a).solve_mut(&mut b));
        assert!((b - x).norm() < 1e-14, "{b}");
        let c = a.map(|v| Complex::new(v, 1.0 - v));
        let xc = x.map(|v| Complex::new(v, 2.0 * v));
        let mut bc = c * xc;
        assert!(Lu::factor(c).solve_mut(&mut bc));
        assert!((bc - xc).norm() < 1e-13);
        assert!(!Lu::factor(SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 4.0))
            .solve_mut(&mut Vector::<2>::zeros()));
    }

    #[test]
    fn the_collocation_polynomial_passes_through_the_stages() {
        let z = [
            Vector::<2>::new(1.0, -1.0),
            Vector::<2>::new(2.0, 0.5),
            Vector::<2>::new(3.0, 4.0),
        ];
        assert_eq!(collocation(&z, 0.0), Vector::<2>::zeros());
        for (i, c) in [C1, C2, 1.0].iter().enumerate() {
            assert!((collocation(&z, *c) - z[i]).norm() < 1e-13);
        }
    }

    struct Linear {
        lambda: f64,
        exact: bool,
    }

    impl Equations<1> for Linear {
        fn derivatives(&mut self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = self.lambda * y[0];
        }
        fn jacobian(&mut self, _t: f64, _y: &[f64; 1], j: &mut [[f64; 1]; 1]) -> bool {
            j[0][0] = self.lambda;
            self.exact
        }
    }

    #[test]
    fn an_integration_written_out_and_read_back_goes_on_to_the_bit() {
        use crate::model::CarriedIntegration;
        let mut eq = Linear {
            lambda: -50.0,
            exact: false,
        };
        let mut evaluations = 0;
        let mut r = Radau::start(&mut eq, 0.0, &[1.0], 1e-6, (1e-8, 1e-10), &mut evaluations);
        r.integrate(&mut eq, 0.3, &mut |_, _| false).unwrap();
        let words = r.words();
        assert_eq!(words.len(), super::words(1));
        let mut copy = Radau::<1>::from_words(&words).expect("its own words");
        let (a, b) = (
            r.integrate(&mut eq, 0.7, &mut |_, _| false).unwrap(),
            copy.integrate(&mut eq, 0.7, &mut |_, _| false).unwrap(),
        );
        assert_eq!(
            (a.y, a.accepted, a.evaluations),
            (b.y, b.accepted, b.evaluations)
        );
        // Not its words: another length, a flag that is neither 0 nor 1, a number not finite.
        assert!(Radau::<2>::from_words(&words).is_none());
        let fresh = 2 + 2 + 1;
        for (at, bad) in [(fresh, 0.5), (0, f64::NAN), (3, f64::INFINITY)] {
            let mut w = words.clone();
            w[at] = bad;
            assert!(Radau::<1>::from_words(&w).is_none(), "{at}: {bad}");
        }
    }

    #[test]
    fn it_meets_its_tolerance_on_a_stiff_and_a_mild_decay() {
        for lambda in [-1.0, -1e6] {
            for exact in [false, true] {
                let mut eq = Linear { lambda, exact };
                let mut evaluations = 0;
                let mut r =
                    Radau::start(&mut eq, 0.0, &[1.0], 1e-6, (1e-8, 1e-10), &mut evaluations);
                let mut t = 0.0;
                for _ in 0..10 {
                    t += 0.1;
                    let reached = r.integrate(&mut eq, t, &mut |_, _| false).unwrap();
                    let want = (lambda * t).exp();
                    assert!(
                        (reached.y[0] - want).abs() < 1e-8 + 1e-7 * want.abs(),
                        "{lambda} {t}"
                    );
                    assert_eq!(r.at().0, t);
                }
            }
        }
    }
}
