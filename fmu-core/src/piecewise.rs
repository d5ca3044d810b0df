//! Time stepping with the nonlinear (bilinear) shock absorber of a [`DamperMap`].
//!
//! Within one piece of the force curve, `F = c v + f0`, the quarter car is linear with `c_s = c` plus a
//! constant force `f0` at the node: an affine system, stepped exactly by the matrix exponential of
//! `[[A, B, g], [0, 0, 0]]`. The piece changes where the damper velocity crosses zero or a knee. Each
//! communication step is covered by sub-steps of at most [`MAX_SUB_STEP`]; a sub-step that ends in
//! another piece is halved, down to [`SWITCH_RESOLUTION_LEVELS`] further levels (a switch located to
//! about 1e-10 s), always with cached exponentials of dyadic fractions of the step. The force is
//! continuous across a switch, so the error of the located switch is of second order in that time.
//!
//! Most sub-steps end in the piece they start in, and the search needs only the damper velocity at
//! their ends, a linear function of the state where they start. So from each state the stepper
//! predicts, in one product, the velocity at the end of each of the next (up to [`JUMP_MAX`])
//! sub-steps, and jumps over all those that stay in the piece with one exponential of their total
//! length; only the first sub-step that leaves the piece is stepped and halved as above. The
//! velocities looked at, and so every switch found, are those of the sub-step by sub-step search;
//! the states differ from it by rounding only (the exponential of `k` sub-steps is computed
//! directly, not as a product of `k` of them), which the tests bound.

use crate::damper::{Curve, DamperMap, Piece, SETTINGS};
use crate::model::{
    state, Input, MatA, MatB, Output, Outputs, State, StateSpace, N_INPUTS, N_STATES,
};
use crate::params::{Configuration, Params};
use crate::stepper::{check_finite, check_step_size, StepError};
use nalgebra::SMatrix;

/// Longest sub-step, s: no velocity switch is looked for inside one.
pub const MAX_SUB_STEP: f64 = 1e-4;
/// Halvings below the base sub-step used to locate a switch.
pub const SWITCH_RESOLUTION_LEVELS: usize = 20;
/// At most `2^MAX_BASE_LEVEL` sub-steps per step: steps longer than about 6.5 s use longer sub-steps
/// (each still exact within its piece; switches inside one sub-step are then found only at its end).
pub const MAX_BASE_LEVEL: usize = 16;
/// A sub-step that ends this close to a kink (m/s) counts as ending in its piece: rounding noise
/// around a kink (a car at rest sits on the zero-velocity kink) must not send the search for the
/// switch down every branch. The force is continuous at the kink, so the error is negligible.
pub const SWITCH_TOLERANCE: f64 = 1e-9;
/// At most this many sub-step advances per base sub-step, on average, however the pieces change:
/// every step ends in bounded time (past it, a switch is taken at the end of its sub-step).
pub const ADVANCES_PER_SUB_STEP: usize = 64;
/// At most this many sub-steps are jumped over at once (the sixteen of a 1 ms step).
pub const JUMP_MAX: usize = 16;
/// A velocity predicted from the start of a sub-step (m/s) is trusted only this far inside or
/// outside the piece, a thousand times its rounding: nearer, the state is computed and checked as
/// without the prediction, so that every decision is the one the sub-step search makes.
pub const PREDICTION_MARGIN: f64 = 1e-12;

/// The affine model of one piece: `x' = A x + B u + g`, `y = C x + D u + e`.
#[derive(Clone, Debug)]
struct PieceModel {
    piece: Piece,
    ss: StateSpace,
    g: State,
    e: Outputs,
}

impl PieceModel {
    /// With `F = c v + f0` the node balance gives `(c + c_tm) x2' = [linear part] + f0`, so the constant
    /// parts are `f0 / (c + c_tm)` in `x2'`, `-f0 / (c + c_tm)` in the damper velocity, and
    /// `f0 c_tm / (c + c_tm)` in the force through the suspension (and so in the damper and mount
    /// forces and, divided by the masses, in the accelerations).
    fn new(p: &Params, config: Configuration, piece: Piece) -> Self {
        let ss = StateSpace::new(&p.with_c_s(piece.slope), config);
        let d = piece.slope + p.c_tm;
        let force = piece.offset * p.c_tm / d;
        let mut g = State::zeros();
        let mut e = Outputs::zeros();
        g[state::MOUNT_Z] = piece.offset / d;
        g[state::HUB_V] = -force / p.m_u;
        if config.body_moves() {
            g[state::BODY_V] = force / p.m_s;
        }
        e[Output::DamperVelocity.index()] = -piece.offset / d;
        e[Output::DamperForce.index()] = force;
        e[Output::MountForce.index()] = force;
        e[Output::HubA.index()] = g[state::HUB_V];
        e[Output::BodyA.index()] = g[state::BODY_V];
        PieceModel { piece, ss, g, e }
    }

    fn velocity(&self, x: &State) -> f64 {
        let i = Output::DamperVelocity.index();
        (self.ss.c.row(i) * x)[0] + self.e[i]
    }

    fn holds(&self, v: f64) -> bool {
        self.piece.low <= v && v <= self.piece.high
    }

    /// Whether `v` is in the piece or within [`SWITCH_TOLERANCE`] of it.
    fn holds_nearly(&self, v: f64) -> bool {
        self.piece.low - SWITCH_TOLERANCE <= v && v <= self.piece.high + SWITCH_TOLERANCE
    }

    /// Whether a predicted velocity is [`PREDICTION_MARGIN`] inside [`PieceModel::holds_nearly`].
    fn surely_holds(&self, v: f64) -> bool {
        let margin = SWITCH_TOLERANCE - PREDICTION_MARGIN;
        self.piece.low - margin <= v && v <= self.piece.high + margin
    }

    /// Whether a predicted velocity is [`PREDICTION_MARGIN`] outside [`PieceModel::holds_nearly`].
    fn surely_leaves(&self, v: f64) -> bool {
        let margin = SWITCH_TOLERANCE + PREDICTION_MARGIN;
        v < self.piece.low - margin || v > self.piece.high + margin
    }
}

/// Exact discretization of an affine piece over one sub-step, for an input that ramps over it:
/// `x(tau) = phi x + gamma0 u + gamma1 slope + constant` with the input `u + slope t`.
#[derive(Clone, Copy, Debug)]
struct AffineStep {
    phi: MatA,
    gamma0: MatB,
    gamma1: MatB,
    constant: State,
}

/// The blocks `phi`, `gamma0`, `gamma1` and `constant` of an affine step's exponential.
type Blocks = (MatA, MatB, MatB, State);

/// The exponential of `[[A, B, 0, g], [0, 0, I, 0], [0, 0, 0, 0], [0, 0, 0, 0]] tau` (state, input,
/// input slope, constant one), as its [`Blocks`].
fn affine_exponential(m: &PieceModel, tau: f64) -> Blocks {
    const U: usize = N_STATES;
    const S: usize = N_STATES + N_INPUTS;
    const N: usize = N_STATES + 2 * N_INPUTS + 1;
    let mut a = SMatrix::<f64, N, N>::zeros();
    a.fixed_view_mut::<N_STATES, N_STATES>(0, 0)
        .copy_from(&(m.ss.a * tau));
    a.fixed_view_mut::<N_STATES, N_INPUTS>(0, U)
        .copy_from(&(m.ss.b * tau));
    a.fixed_view_mut::<N_INPUTS, N_INPUTS>(U, S)
        .copy_from(&(SMatrix::<f64, N_INPUTS, N_INPUTS>::identity() * tau));
    a.fixed_view_mut::<N_STATES, 1>(0, N - 1)
        .copy_from(&(m.g * tau));
    let e = a.exp();
    (
        e.fixed_view::<N_STATES, N_STATES>(0, 0).into_owned(),
        e.fixed_view::<N_STATES, N_INPUTS>(0, U).into_owned(),
        e.fixed_view::<N_STATES, N_INPUTS>(0, S).into_owned(),
        e.fixed_view::<N_STATES, 1>(0, N - 1).into_owned(),
    )
}

/// The damper velocity at the end of a sub-step of piece `m` with blocks `b`, as coefficients of
/// `[x, u, slope, 1]` at its start: the velocity row of the outputs times the blocks.
fn velocity_terms(m: &PieceModel, b: &Blocks) -> [f64; VELOCITY_TERMS] {
    let row = m.ss.c.row(Output::DamperVelocity.index()).into_owned();
    let mut terms = [0.0; VELOCITY_TERMS];
    let (phi, gamma0, gamma1) = (row * b.0, row * b.1, row * b.2);
    let all = phi
        .iter()
        .chain(gamma0.iter())
        .chain(gamma1.iter())
        .copied();
    for (t, v) in terms.iter_mut().zip(all) {
        *t = v;
    }
    terms[VELOCITY_TERMS - 1] = (row * b.3)[0] + m.e[Output::DamperVelocity.index()];
    terms
}

/// `[x, u, slope, 1]`.
#[inline]
fn velocity_inputs(x: &State, u: &Input, slope: &Input) -> [f64; VELOCITY_TERMS] {
    [
        x[0], x[1], x[2], x[3], x[4], u[0], u[1], slope[0], slope[1], 1.0,
    ]
}

/// The slope's entries in [`velocity_inputs`], left out for a held input.
const SLOPE_TERMS: std::ops::Range<usize> = N_STATES + N_INPUTS..N_STATES + 2 * N_INPUTS;

impl AffineStep {
    fn from_blocks(&(phi, gamma0, gamma1, constant): &Blocks) -> Self {
        AffineStep {
            phi,
            gamma0,
            gamma1,
            constant,
        }
    }

    /// `phi x + gamma0 u + gamma1 slope + constant`; with `held` the slope is zero and its term
    /// (a zero) is left out, which can change the sign of a zero sum and nothing else.
    #[inline]
    fn advance(&self, x: &State, u: &Input, slope: &Input, held: bool) -> State {
        if held {
            self.phi * x + self.gamma0 * u + self.constant
        } else {
            self.phi * x + self.gamma0 * u + self.gamma1 * slope + self.constant
        }
    }
}

/// The jumps of one piece over 1 to [`JUMP_MAX`] sub-steps, and the damper velocity at the end of
/// each as a linear function of where it starts.
#[derive(Clone, Debug)]
struct Jumps {
    /// `steps[k - 1]` covers `k` sub-steps.
    steps: Vec<AffineStep>,
    /// `velocity[j][k - 1]` is the coefficient of entry `j` of `[x, u, slope, 1]` in the velocity
    /// after `k` sub-steps: the velocity row of the outputs times the blocks of that jump.
    velocity: [[f64; JUMP_MAX]; VELOCITY_TERMS],
}

/// Entries of `[x, u, slope, 1]`.
const VELOCITY_TERMS: usize = N_STATES + 2 * N_INPUTS + 1;

impl Jumps {
    fn new(m: &PieceModel, sub_step: f64, count: usize) -> Self {
        let mut velocity = [[0.0; JUMP_MAX]; VELOCITY_TERMS];
        let steps = (1..=count)
            .map(|k| {
                let blocks = affine_exponential(m, k as f64 * sub_step);
                for (j, t) in velocity_terms(m, &blocks).into_iter().enumerate() {
                    velocity[j][k - 1] = t;
                }
                AffineStep::from_blocks(&blocks)
            })
            .collect();
        Jumps { steps, velocity }
    }

    /// How many of the next `ahead` (<= JUMP_MAX) sub-steps from `x`, with the input `u + slope t`,
    /// surely end with a velocity that piece `m` holds: the count before the first that may not.
    #[inline]
    fn stay(
        &self,
        m: &PieceModel,
        x: &State,
        u: &Input,
        slope: &Input,
        held: bool,
        ahead: usize,
    ) -> usize {
        let z = velocity_inputs(x, u, slope);
        let mut v = [0.0; JUMP_MAX];
        let v = &mut v[..ahead];
        for (j, zj) in z.iter().enumerate() {
            if held && SLOPE_TERMS.contains(&j) {
                continue;
            }
            for (v, c) in v.iter_mut().zip(&self.velocity[j]) {
                *v += c * zj;
            }
        }
        v.iter().position(|&v| !m.surely_holds(v)).unwrap_or(ahead)
    }
}

/// The road input over one step: `u0 + slope t`, `t` from the start of the step.
#[derive(Clone, Copy)]
struct Ramp<'a> {
    u0: &'a Input,
    slope: &'a Input,
}

impl Ramp<'_> {
    #[inline]
    fn at(&self, t: f64) -> Input {
        self.u0 + self.slope * t
    }
}

/// The four pieces of one setting, with their discretizations for the present step size.
#[derive(Clone, Debug)]
struct SettingModels {
    pieces: [PieceModel; 4],
    /// `steps[level][piece]` advances by `h / 2^level`; empty until first used with this `h`.
    steps: Vec<[AffineStep; 4]>,
    /// The jumps of each piece over whole base sub-steps; empty until first used with this `h`.
    jumps: Vec<Jumps>,
    /// `velocity[level][piece]`: [`velocity_terms`] of `steps[level][piece]`.
    velocity: Vec<[[f64; VELOCITY_TERMS]; 4]>,
}

/// Steps a quarter car whose shock absorber follows a [`DamperMap`].
#[derive(Clone, Debug)]
pub struct PiecewiseStepper {
    map: DamperMap,
    settings: Vec<SettingModels>,
    /// The step size the discretizations are for, and the level of the base sub-step.
    h: f64,
    base_level: usize,
    /// `lengths[level]` is `h / 2^level`.
    lengths: Vec<f64>,
    /// The piece the state was in at the end of the last step (a hint for the next).
    piece: usize,
    /// The present setting, 0..=22.
    setting: usize,
}

impl PiecewiseStepper {
    /// A stepper for `params` (its `c_s` is not used) with `map`'s curves. The parameters must be
    /// valid with any of the map's slopes in place of `c_s` (they are: slopes are > 0).
    pub fn new(params: &Params, config: Configuration, map: DamperMap) -> Self {
        let settings = map
            .curves()
            .iter()
            .map(|c| SettingModels {
                pieces: c.pieces().map(|p| PieceModel::new(params, config, p)),
                steps: vec![],
                jumps: vec![],
                velocity: vec![],
            })
            .collect();
        PiecewiseStepper {
            map,
            settings,
            h: f64::NAN,
            base_level: 0,
            lengths: vec![],
            piece: 2,
            setting: SETTINGS / 2,
        }
    }

    /// The present setting.
    pub fn setting(&self) -> usize {
        self.setting
    }

    /// Selects the curve of `setting` from now on; outside 0..=22 it is refused and nothing changes.
    pub fn set_setting(&mut self, setting: usize) -> Result<(), StepError> {
        if setting >= SETTINGS {
            return Err(StepError::Setting(setting));
        }
        self.setting = setting;
        Ok(())
    }

    /// The map.
    pub fn map(&self) -> &DamperMap {
        &self.map
    }

    /// The present curve.
    pub fn curve(&self) -> &Curve {
        &self.map.curves()[self.setting]
    }

    /// The piece of the present curve that holds the state `x` (the node equation has one solution).
    fn piece_of(&self, x: &State) -> usize {
        let pieces = &self.settings[self.setting].pieces;
        let first = self.piece.min(3);
        let order = [first, 0, 1, 2, 3];
        order
            .into_iter()
            .find(|&i| pieces[i].holds(pieces[i].velocity(x)))
            .unwrap_or(first)
    }

    /// The outputs at state `x`, input `u`, with the present curve.
    pub fn outputs(&self, x: &State, u: &Input) -> Outputs {
        let m = self.active(x);
        m.ss.c * x + m.ss.d * u + m.e
    }

    /// One output at state `x`, input `u`: bit for bit `outputs(x, u)[o]`.
    pub fn output(&self, o: Output, x: &State, u: &Input) -> f64 {
        let m = self.active(x);
        m.ss.output(o, x, u) + m.e[o.index()]
    }

    fn active(&self, x: &State) -> &PieceModel {
        &self.settings[self.setting].pieces[self.piece_of(x)]
    }

    /// The linear part of the model in the piece that holds `x`: its `A`, `B`, `C`, `D` are the
    /// exact Jacobians there (the constant force of the piece does not enter them).
    pub fn jacobian(&self, x: &State) -> &StateSpace {
        &self.active(x).ss
    }

    /// `x' = A x + B u + g` in the piece that holds `x`.
    pub fn derivative(&self, x: &State, u: &Input) -> State {
        let m = self.active(x);
        m.ss.a * x + m.ss.b * u + m.g
    }

    /// Functions of the state that change sign exactly where the force curve has a kink: the damper
    /// velocity plus the rebound knee, the damper velocity, and the damper velocity minus the
    /// compression knee (for event indicators of a Model Exchange solver).
    pub fn switch_functions(&self, x: &State) -> [f64; 3] {
        let v = self.active(x).velocity(x);
        let c = self.curve();
        [v + c.v_reb_knee, v, v - c.v_comp_knee]
    }

    /// Builds the present setting's discretizations for `h`, unless they are cached.
    fn prepare(&mut self, h: f64) {
        if h != self.h {
            self.h = h;
            let level = (h / MAX_SUB_STEP).log2().ceil().max(0.0);
            self.base_level = (level as usize).min(MAX_BASE_LEVEL);
            let levels = self.base_level + SWITCH_RESOLUTION_LEVELS + 1;
            self.lengths = (0..levels).map(|k| h * 0.5f64.powi(k as i32)).collect();
            for s in &mut self.settings {
                s.steps.clear();
                s.jumps.clear();
            }
        }
        let s = &mut self.settings[self.setting];
        if s.steps.is_empty() {
            let blocks: Vec<[Blocks; 4]> = self
                .lengths
                .iter()
                .map(|&tau| [0, 1, 2, 3].map(|p| affine_exponential(&s.pieces[p], tau)))
                .collect();
            s.steps = blocks
                .iter()
                .map(|b| b.each_ref().map(AffineStep::from_blocks))
                .collect();
            s.velocity = blocks
                .iter()
                .map(|b| [0, 1, 2, 3].map(|p| velocity_terms(&s.pieces[p], &b[p])))
                .collect();
            let count = (1usize << self.base_level).min(JUMP_MAX);
            let base = self.lengths[self.base_level];
            s.jumps = s
                .pieces
                .iter()
                .map(|p| Jumps::new(p, base, count))
                .collect();
        }
    }

    /// Advances `x` by one sub-step of level `k` starting `t` into the step, halving where the
    /// piece changes, within the `budget` of advances left.
    #[allow(clippy::too_many_arguments)] // The recursion's state, passed down as it is.
    fn advance(
        &self,
        x: &mut State,
        road: Ramp,
        t: f64,
        piece: &mut usize,
        k: usize,
        budget: &mut usize,
        held: bool,
    ) {
        *budget = budget.saturating_sub(1);
        let s = &self.settings[self.setting];
        let m = &s.pieces[*piece];
        let u = road.at(t);
        let last = k + 1 == s.steps.len() || *budget == 0;
        let halve = |x: &mut State, piece: &mut usize, budget: &mut usize| {
            let half = self.lengths[k + 1];
            self.advance(x, road, t, piece, k + 1, budget, held);
            self.advance(x, road, t + half, piece, k + 1, budget, held);
        };
        // A sub-step that surely leaves the piece is halved without its end state.
        if !last {
            let terms = &s.velocity[k][*piece];
            let z = velocity_inputs(x, &u, road.slope);
            let predicted = (0..VELOCITY_TERMS)
                .filter(|j| !(held && SLOPE_TERMS.contains(j)))
                .fold(0.0, |v, j| v + terms[j] * z[j]);
            if m.surely_leaves(predicted) {
                return halve(x, piece, budget);
            }
        }
        let next = s.steps[k][*piece].advance(x, &u, road.slope, held);
        let v = m.velocity(&next);
        // A non-finite state has no piece: halving would not find one (the caller refuses it).
        if m.holds_nearly(v) || !v.is_finite() {
            *x = next;
        } else if last {
            *x = next;
            *piece = self.piece_of(x);
        } else {
            halve(x, piece, budget);
        }
    }

    /// Advances `x` by `h` with the road input held at `u` and the present curve.
    pub fn step(&mut self, x: &mut State, h: f64, u: &Input) -> Result<(), StepError> {
        self.step_ramp(x, h, u, &Input::zeros())
    }

    /// Advances `x` by `h` with the road input `u0 + slope t` over the step (a first-order hold),
    /// exact within each piece.
    // Never inlined: its frame (several kilobytes of predicted states, probed page by page) would
    // otherwise become the frame of `QuarterCar::step`, and the linear damper's 10 ns step would
    // pay for it on every call.
    #[inline(never)]
    pub fn step_ramp(
        &mut self,
        x: &mut State,
        h: f64,
        u0: &Input,
        slope: &Input,
    ) -> Result<(), StepError> {
        check_step_size(h)?;
        check_finite(u0, 0)?;
        check_finite(slope, N_INPUTS)?;
        self.prepare(h);
        let road = Ramp { u0, slope };
        let held = *slope == Input::zeros();
        let mut piece = self.piece_of(x);
        let base = self.h * 0.5f64.powi(self.base_level as i32);
        let sub_steps = 1usize << self.base_level;
        let mut budget = ADVANCES_PER_SUB_STEP * sub_steps;
        let s = &self.settings[self.setting];
        let mut i = 0;
        while i < sub_steps {
            let ahead = (sub_steps - i).min(JUMP_MAX);
            let u = road.at(i as f64 * base);
            let jumps = &s.jumps[piece];
            let stay = jumps.stay(&s.pieces[piece], x, &u, slope, held, ahead);
            if stay > 0 {
                *x = jumps.steps[stay - 1].advance(x, &u, slope, held);
                i += stay;
                budget = budget.saturating_sub(1);
            }
            if stay < ahead {
                let t = i as f64 * base;
                self.advance(x, road, t, &mut piece, self.base_level, &mut budget, held);
                i += 1;
            }
        }
        self.piece = piece;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::damper::HEADER;

    /// The shipped map's formula (as in the benchmark).
    fn map() -> DamperMap {
        let mut text = format!("{HEADER}\n");
        for s in 0..SETTINGS {
            let c = 400.0 * 20f64.powf(s as f64 / 22.0);
            let (high, reb) = (0.35 * c, 1.5 * c);
            text += &format!("{s},{c},0.10,{high},{reb},0.12,{}\n", 0.35 * reb);
        }
        DamperMap::parse(&text, "test").expect("a valid map")
    }

    impl PiecewiseStepper {
        /// The straightforward formulation that the jumps and predictions replace: every base
        /// sub-step stepped and checked in turn, halved where it leaves its piece, each sub-step's
        /// end state computed in full (`phi x + gamma0 u + gamma1 slope + constant`).
        fn step_by_sub_steps(&mut self, x: &mut State, h: f64, u0: &Input, slope: &Input) {
            self.prepare(h);
            let road = Ramp { u0, slope };
            let mut piece = self.piece_of(x);
            let sub_steps = 1usize << self.base_level;
            let mut budget = ADVANCES_PER_SUB_STEP * sub_steps;
            for i in 0..sub_steps {
                let t = i as f64 * self.lengths[self.base_level];
                self.plain_advance(x, road, t, &mut piece, self.base_level, &mut budget);
            }
            self.piece = piece;
        }

        fn plain_advance(
            &self,
            x: &mut State,
            road: Ramp,
            t: f64,
            piece: &mut usize,
            k: usize,
            budget: &mut usize,
        ) {
            *budget = budget.saturating_sub(1);
            let s = &self.settings[self.setting];
            let next = s.steps[k][*piece].advance(x, &road.at(t), road.slope, false);
            let m = &s.pieces[*piece];
            let v = m.velocity(&next);
            if m.holds_nearly(v) || !v.is_finite() {
                *x = next;
            } else if k + 1 == s.steps.len() || *budget == 0 {
                *x = next;
                *piece = self.piece_of(x);
            } else {
                let half = self.lengths[k + 1];
                self.plain_advance(x, road, t, piece, k + 1, budget);
                self.plain_advance(x, road, t + half, piece, k + 1, budget);
            }
        }
    }

    #[test]
    fn one_output_is_the_whole_products_entry_bit_for_bit() {
        let stepper = PiecewiseStepper::new(&Params::default(), Configuration::BodyFree, map());
        for k in 0..4000 {
            let f = |a: f64| ((k as f64 * a).fract() - 0.5) * 0.4;
            let x = State::new(f(0.31), f(0.57), f(0.13), f(0.91), f(0.77));
            let u = Input::new(f(0.43), f(0.29));
            let all = stepper.outputs(&x, &u);
            for o in Output::ALL {
                assert_eq!(
                    stepper.output(o, &x, &u).to_bits(),
                    all[o.index()].to_bits()
                );
            }
        }
    }

    /// A rough road with wheel hop, with its velocity: many switches per second.
    fn road(t: f64) -> (Input, Input) {
        let waves = [(0.012, 7.0, 0.3), (0.004, 23.0, 1.1), (0.0015, 61.0, 2.0)];
        let mut z = Input::zeros();
        let mut rate = Input::zeros();
        for (a, f, p) in waves {
            let w = 2.0 * std::f64::consts::PI * f;
            z += Input::new(a * (w * t + p).sin(), a * w * (w * t + p).cos());
            rate += Input::new(a * w * (w * t + p).cos(), -a * w * w * (w * t + p).sin());
        }
        (z, rate)
    }

    /// From the same state, one step with jumps and predictions and one sub-step by sub-step end
    /// in the same piece and differ by rounding only: the exponential of `k` sub-steps is computed
    /// directly instead of as `k` products, each accurate to a few units in the last place of the
    /// state's scale. (The predictions change no decision: they are trusted only far from it.)
    /// Held and ramped inputs, 1 ms and 0.25 ms steps (16 and 4 sub-steps), three settings, and a
    /// step of 3 ms (48 sub-steps: three jumps of at most 16).
    #[test]
    fn jumps_agree_with_the_sub_step_search_to_rounding() {
        let p = Params::default();
        let mut worst = 0.0f64;
        let mut switches = 0;
        for setting in [0, 11, 22] {
            for (h, ramped) in [(1e-3, false), (1e-3, true), (2.5e-4, false), (3e-3, true)] {
                let mut fast = PiecewiseStepper::new(&p, Configuration::BodyFree, map());
                fast.set_setting(setting).expect("a valid setting");
                let mut plain = fast.clone();
                let mut x = State::zeros();
                let scale = State::new(0.05, 2.0, 0.05, 0.05, 1.0);
                for k in 0..2000 {
                    let (u, rate) = road(k as f64 * h);
                    let slope = if ramped { rate } else { Input::zeros() };
                    let (mut a, mut b) = (x, x);
                    fast.step_ramp(&mut a, h, &u, &slope).expect("valid");
                    plain.step_by_sub_steps(&mut b, h, &u, &slope);
                    assert_eq!(fast.piece, plain.piece, "piece after step {k}");
                    for i in 0..N_STATES {
                        worst = worst.max((a[i] - b[i]).abs() / scale[i]);
                    }
                    switches += usize::from(fast.piece_of(&x) != fast.piece);
                    x = b;
                }
            }
        }
        assert!(
            switches > 1000,
            "the road switches pieces often: {switches}"
        );
        assert!(
            worst < 5e-14,
            "largest difference {worst:e} of the state's scale"
        );
    }
}
