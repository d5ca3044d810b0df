//! Time stepping where the quarter car's forces change law: the bilinear shock absorber of a
//! [`DamperMap`], the tyre leaving the road and the travel stops ([`crate::contact`]).
//!
//! Within one piece (one piece of the force curve, `F = c v + f0`, the tyre on the road or not, the
//! suspension on a stop or between them) the quarter car is linear plus constant forces: an affine
//! system, stepped exactly by the matrix exponential of `[[A, B, g], [0, 0, 0]]`. The piece changes
//! where one of three guards leaves its interval: the damper velocity (at zero and the knees), the
//! tyre's total load (at zero) and the spring compression (at the stops' clearances). Each
//! communication step is covered by sub-steps of at most [`MAX_SUB_STEP`]; a sub-step that ends in
//! another piece is halved, down to [`SWITCH_RESOLUTION_LEVELS`] further levels (a switch located to
//! about 1e-10 s), always with cached exponentials of dyadic fractions of the step. Every force is
//! continuous across every switch, so the error of the located switch is of second order in that
//! time.
//!
//! Most sub-steps end in the piece they start in, and the search needs only the guards at their ends,
//! linear functions of the state and input where they start. So from each state the stepper
//! predicts, in one product per guard, the guards at the end of each of the next (up to
//! [`JUMP_MAX`]) sub-steps, and jumps over all those that stay in the piece with one exponential of
//! their total length; only the first sub-step that leaves the piece is stepped and halved as above.
//! The guards looked at, and so every switch found, are those of the sub-step by sub-step search;
//! the states differ from it by rounding only (the exponential of `k` sub-steps is computed
//! directly, not as a product of `k` of them), which the tests bound. Guards that cannot change
//! (a linear damper, a tyre that cannot lift, stops that never engage) are not looked at.

use crate::contact::{Contacts, StopSide};
use crate::damper::{Curve, DamperMap, Piece, SETTINGS};
use crate::model::{
    state, Input, MatA, MatB, Output, Outputs, State, StateSpace, N_INPUTS, N_STATES,
};
use crate::params::{Configuration, Params};
use crate::stepper::{check_finite, check_step_size, StepError};
use nalgebra::{SMatrix, SVector};
use std::cell::Cell;

/// Longest sub-step, s: no switch is looked for inside one.
pub const MAX_SUB_STEP: f64 = 1e-4;
/// Halvings below the base sub-step used to locate a switch.
pub const SWITCH_RESOLUTION_LEVELS: usize = 20;
/// At most `2^MAX_BASE_LEVEL` sub-steps per step: steps longer than about 6.5 s use longer sub-steps
/// (each still exact within its piece; switches inside one sub-step are then found only at its end).
pub const MAX_BASE_LEVEL: usize = 16;
/// A sub-step that ends this close to a kink of the damper (m/s) counts as ending in its piece:
/// rounding noise around a kink (a car at rest sits on the zero-velocity kink) must not send the
/// search for the switch down every branch. The force is continuous at the kink, so the error is
/// negligible.
pub const SWITCH_TOLERANCE: f64 = 1e-9;
/// As [`SWITCH_TOLERANCE`], for the tyre's total load (N) and the spring compression (m): about a
/// thousand times their rounding at the loads and travels of a car.
pub const LOAD_TOLERANCE: f64 = 1e-6;
/// See [`LOAD_TOLERANCE`].
pub const COMPRESSION_TOLERANCE: f64 = 1e-12;
/// At most this many sub-step advances per base sub-step, on average, however the pieces change:
/// every step ends in bounded time (past it, a switch is taken at the end of its sub-step).
pub const ADVANCES_PER_SUB_STEP: usize = 64;
/// At most this many sub-steps are jumped over at once (the sixteen of a 1 ms step).
pub const JUMP_MAX: usize = 16;
/// A damper velocity predicted from the start of a sub-step (m/s) is trusted only this far inside
/// or outside the piece, a thousand times its rounding: nearer, the state is computed and checked as
/// without the prediction, so that every decision is the one the sub-step search makes.
pub const PREDICTION_MARGIN: f64 = 1e-12;

/// The number of event indicators [`PiecewiseStepper::switch_functions`] gives: the damper's three
/// kinks, the tyre's contact, the bump stop and the rebound stop.
pub const SWITCHES: usize = 6;

/// The guards, in this order: damper velocity, tyre load, spring compression.
const GUARDS: usize = 3;
const VELOCITY: usize = 0;
const LOAD: usize = 1;
const COMPRESSION: usize = 2;
/// Each guard's [`SWITCH_TOLERANCE`].
const TOLERANCE: [f64; GUARDS] = [SWITCH_TOLERANCE, LOAD_TOLERANCE, COMPRESSION_TOLERANCE];
/// Each guard's [`PREDICTION_MARGIN`] (the same thousandth of its tolerance).
const MARGIN: [f64; GUARDS] = [
    PREDICTION_MARGIN,
    LOAD_TOLERANCE * 1e-3,
    COMPRESSION_TOLERANCE * 1e-3,
];

/// The laws of one piece.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// The damper's piece (of [`Curve::pieces`], or the one line of a linear damper).
    pub damper: Piece,
    /// Whether the tyre is off the road.
    pub airborne: bool,
    /// Where the suspension is between its stops.
    pub stop: StopSide,
}

/// The affine model of one piece: `x' = A x + B u + g`, `y = C x + D u + e`, and its guards,
/// `guards x + guard_inputs u + guard_constants`, with the interval each must stay in.
#[derive(Clone, Debug)]
struct PieceModel {
    mode: Mode,
    ss: StateSpace,
    g: State,
    e: Outputs,
    guards: SMatrix<f64, GUARDS, N_STATES>,
    guard_inputs: SMatrix<f64, GUARDS, N_INPUTS>,
    guard_constants: SVector<f64, GUARDS>,
    low: [f64; GUARDS],
    high: [f64; GUARDS],
}

impl PieceModel {
    /// With `F = c v + f0` and a stop force `k_stop s + f_stop` in parallel with the spring, the node
    /// balance gives `(c + c_tm) x2' = [linear part, with k_s + k_stop] + f`, `f = f0 + f_stop`; so
    /// the constant parts are `f / (c + c_tm)` in `x2'`, `-f / (c + c_tm)` in the damper velocity,
    /// `f c_tm / (c + c_tm)` in the force through the suspension (the mount force), `f0 - c f /
    /// (c + c_tm)` in the damper's and `f_stop` in the stop's. Airborne, the tyre's stiffness and
    /// damping drop out and its force is `-F0`. The accelerations follow from the forces.
    fn new(p: &Params, config: Configuration, contacts: &Contacts, mode: Mode) -> Self {
        let (k_stop, stop_offset) = contacts.stop_law(mode.stop);
        let mut law = p.with_c_s(mode.damper.slope);
        law.k_s += k_stop;
        if mode.airborne {
            law.k_t = 0.0;
            law.c_t = 0.0;
        }
        let mut ss = StateSpace::new(&law, config);
        let compression = ss.c.row(Output::SpringCompression.index()).into_owned();
        ss.c.set_row(Output::StopForce.index(), &(compression * k_stop));

        let d = mode.damper.slope + p.c_tm;
        let offset = mode.damper.offset + stop_offset;
        let suspension = offset * p.c_tm / d;
        let tyre = if mode.airborne {
            -contacts.static_load
        } else {
            0.0
        };
        let mut g = State::zeros();
        let mut e = Outputs::zeros();
        g[state::MOUNT_Z] = offset / d;
        g[state::HUB_V] = (tyre - suspension) / p.m_u;
        if config.body_moves() {
            g[state::BODY_V] = suspension / p.m_s;
        }
        e[Output::DamperVelocity.index()] = -offset / d;
        e[Output::DamperForce.index()] =
            (mode.damper.offset * p.c_tm - mode.damper.slope * stop_offset) / d;
        e[Output::MountForce.index()] = suspension;
        e[Output::StopForce.index()] = stop_offset;
        e[Output::TyreForce.index()] = tyre;
        e[Output::HubA.index()] = g[state::HUB_V];
        e[Output::BodyA.index()] = g[state::BODY_V];

        // The tyre's load and the compression are the same functions in every piece: the load of
        // the tyre on the road, whether or not it is there.
        let on_road = StateSpace::new(p, config);
        let tyre_row = Output::TyreForce.index();
        let mut guards = SMatrix::<f64, GUARDS, N_STATES>::zeros();
        let mut guard_inputs = SMatrix::<f64, GUARDS, N_INPUTS>::zeros();
        guards.set_row(VELOCITY, &ss.c.row(Output::DamperVelocity.index()));
        guards.set_row(LOAD, &on_road.c.row(tyre_row));
        guard_inputs.set_row(LOAD, &on_road.d.row(tyre_row));
        guards.set_row(COMPRESSION, &compression);
        let guard_constants = SVector::<f64, GUARDS>::new(
            e[Output::DamperVelocity.index()],
            contacts.static_load,
            0.0,
        );
        let (s_low, s_high) = contacts.interval(mode.stop);
        let (l_low, l_high) = if mode.airborne {
            (f64::NEG_INFINITY, 0.0)
        } else {
            (0.0, f64::INFINITY)
        };
        PieceModel {
            mode,
            ss,
            g,
            e,
            guards,
            guard_inputs,
            guard_constants,
            low: [mode.damper.low, l_low, s_low],
            high: [mode.damper.high, l_high, s_high],
        }
    }

    /// Guard `j` at state `x`, input `u`.
    #[inline]
    fn guard(&self, j: usize, x: &State, u: &Input) -> f64 {
        let row = (self.guards.row(j) * x)[0];
        if j == VELOCITY {
            // The damper velocity has no input term.
            row + self.guard_constants[j]
        } else {
            row + (self.guard_inputs.row(j) * u)[0] + self.guard_constants[j]
        }
    }

    /// Whether guard `j`'s value `v` is in the piece or within its tolerance of it.
    #[inline]
    fn holds_nearly(&self, j: usize, v: f64) -> bool {
        self.low[j] - TOLERANCE[j] <= v && v <= self.high[j] + TOLERANCE[j]
    }

    /// Whether a predicted value is its margin inside [`PieceModel::holds_nearly`].
    #[inline]
    fn surely_holds(&self, j: usize, v: f64) -> bool {
        let margin = TOLERANCE[j] - MARGIN[j];
        self.low[j] - margin <= v && v <= self.high[j] + margin
    }

    /// Whether a predicted value is its margin outside [`PieceModel::holds_nearly`].
    #[inline]
    fn surely_leaves(&self, j: usize, v: f64) -> bool {
        let margin = TOLERANCE[j] + MARGIN[j];
        v < self.low[j] - margin || v > self.high[j] + margin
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

/// Entries of `[x, u, slope, 1]`.
const TERMS: usize = N_STATES + 2 * N_INPUTS + 1;

/// The coefficients of `[x, u, slope, 1]` at the start of a sub-step in each guard at its end.
type GuardTerms = [[f64; TERMS]; GUARDS];

/// Each guard at the end of a sub-step of length `tau` of piece `m` with blocks `b`, as
/// coefficients of `[x, u, slope, 1]` at its start: its rows times the blocks, plus its input row
/// times the input at the end, `u + tau slope`.
fn guard_terms(m: &PieceModel, b: &Blocks, tau: f64) -> GuardTerms {
    let mut all = [[0.0; TERMS]; GUARDS];
    for (j, terms) in all.iter_mut().enumerate() {
        let row = m.guards.row(j).into_owned();
        let input = m.guard_inputs.row(j).into_owned();
        let (phi, gamma0, gamma1) = (row * b.0, row * b.1 + input, row * b.2 + input * tau);
        let coefficients = phi
            .iter()
            .chain(gamma0.iter())
            .chain(gamma1.iter())
            .copied();
        for (t, v) in terms.iter_mut().zip(coefficients) {
            *t = v;
        }
        terms[TERMS - 1] = (row * b.3)[0] + m.guard_constants[j];
    }
    all
}

/// `[x, u, slope, 1]`.
#[inline]
fn term_inputs(x: &State, u: &Input, slope: &Input) -> [f64; TERMS] {
    [
        x[0], x[1], x[2], x[3], x[4], u[0], u[1], slope[0], slope[1], 1.0,
    ]
}

/// The slope's entries in [`term_inputs`], left out for a held input.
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

/// The jumps of one piece over 1 to [`JUMP_MAX`] sub-steps, and each guard at the end of each as
/// a linear function of where it starts.
#[derive(Clone, Debug)]
struct Jumps {
    /// `steps[k - 1]` covers `k` sub-steps.
    steps: Vec<AffineStep>,
    /// `guards[g][j][k - 1]` is the coefficient of entry `j` of `[x, u, slope, 1]` in guard `g`
    /// after `k` sub-steps.
    guards: [[[f64; JUMP_MAX]; TERMS]; GUARDS],
}

impl Jumps {
    fn new(m: &PieceModel, sub_step: f64, count: usize) -> Self {
        let mut guards = [[[0.0; JUMP_MAX]; TERMS]; GUARDS];
        let steps = (1..=count)
            .map(|k| {
                let tau = k as f64 * sub_step;
                let blocks = affine_exponential(m, tau);
                for (g, terms) in guard_terms(m, &blocks, tau).into_iter().enumerate() {
                    for (j, t) in terms.into_iter().enumerate() {
                        guards[g][j][k - 1] = t;
                    }
                }
                AffineStep::from_blocks(&blocks)
            })
            .collect();
        Jumps { steps, guards }
    }

    /// How many of the next `ahead` (<= JUMP_MAX) sub-steps from `x`, with the input `u + slope t`,
    /// surely end with every guard of `active` in piece `m`: the count before the first that may not.
    #[inline]
    #[allow(clippy::too_many_arguments)] // The step's context, passed down as it is.
    fn stay(
        &self,
        m: &PieceModel,
        active: &[usize],
        x: &State,
        u: &Input,
        slope: &Input,
        held: bool,
        ahead: usize,
    ) -> usize {
        let z = term_inputs(x, u, slope);
        let mut stay = ahead;
        for &g in active {
            let mut v = [0.0; JUMP_MAX];
            let v = &mut v[..stay];
            for (j, zj) in z.iter().enumerate() {
                if held && SLOPE_TERMS.contains(&j) {
                    continue;
                }
                for (v, c) in v.iter_mut().zip(&self.guards[g][j]) {
                    *v += c * zj;
                }
            }
            stay = v
                .iter()
                .position(|&v| !m.surely_holds(g, v))
                .unwrap_or(stay);
        }
        stay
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

/// The pieces of one setting, with their discretizations for the present step size.
#[derive(Clone, Debug)]
struct SettingModels {
    /// Indexed by [`PiecewiseStepper::index`].
    pieces: Vec<PieceModel>,
    /// `steps[level][piece]` advances by `h / 2^level`; empty until first used with this `h`.
    steps: Vec<Vec<AffineStep>>,
    /// The jumps of each piece over whole base sub-steps; empty until first used with this `h`.
    jumps: Vec<Jumps>,
    /// `terms[level][piece]`: [`guard_terms`] of `steps[level][piece]`.
    terms: Vec<Vec<GuardTerms>>,
}

/// The shock absorber a [`PiecewiseStepper`] steps.
#[derive(Clone, Debug, PartialEq)]
pub enum Damper {
    /// The linear shock absorber `c_s`.
    Linear(f64),
    /// A damper map, at one of its settings.
    Map(Box<DamperMap>),
}

/// Steps a quarter car whose shock absorber follows a [`DamperMap`], or whose tyre can lift or
/// suspension reach its stops.
#[derive(Clone, Debug)]
pub struct PiecewiseStepper {
    damper: Damper,
    contacts: Contacts,
    settings: Vec<SettingModels>,
    /// The guards that can leave their interval, in [`GUARDS`] order.
    active: Vec<usize>,
    /// How many laws each force has here: damper pieces, tyre (1 or 2), stops (1 or 3).
    counts: [usize; 3],
    /// The step size the discretizations are for, and the level of the base sub-step.
    h: f64,
    base_level: usize,
    /// `lengths[level]` is `h / 2^level`.
    lengths: Vec<f64>,
    /// The piece the state was in at the end of the last step (a hint for the next).
    piece: usize,
    /// The present setting, 0..=22 (0 for the linear damper).
    setting: usize,
    /// The last answer of the piece search, for the setting, hint, state and input it was for: a
    /// host reads the outputs one at a time between two steps, and each read would otherwise
    /// evaluate the guards again (an eighth of the ride study's time).
    found: Cell<Option<Found>>,
}

/// A piece search's question (setting, hint, state, input) and its answer.
type Found = (usize, usize, State, Input, usize);

impl PiecewiseStepper {
    /// A stepper for `params` (its `c_s` is not used) with `map`'s curves. The parameters must be
    /// valid with any of the map's slopes in place of `c_s` (they are: slopes are > 0).
    pub fn new(params: &Params, config: Configuration, map: DamperMap) -> Self {
        Self::with_contacts(
            params,
            config,
            Damper::Map(Box::new(map)),
            Contacts::default(),
        )
    }

    /// A stepper for `params` with `damper` and `contacts` (which must be valid).
    pub fn with_contacts(
        params: &Params,
        config: Configuration,
        damper: Damper,
        contacts: Contacts,
    ) -> Self {
        let curves: Vec<Vec<Piece>> = match &damper {
            Damper::Linear(c) => vec![vec![Piece {
                slope: *c,
                offset: 0.0,
                low: f64::NEG_INFINITY,
                high: f64::INFINITY,
            }]],
            Damper::Map(map) => map.curves().iter().map(|c| c.pieces().to_vec()).collect(),
        };
        let tyres: &[bool] = if contacts.can_lift {
            &[false, true]
        } else {
            &[false]
        };
        let stops: &[StopSide] = if contacts.bump.can_engage() || contacts.rebound.can_engage() {
            &StopSide::ALL
        } else {
            &[StopSide::Free]
        };
        let counts = [curves[0].len(), tyres.len(), stops.len()];
        let active = (0..GUARDS).filter(|&g| counts[g] > 1).collect();
        let settings = curves
            .iter()
            .map(|pieces| {
                let mut models = vec![];
                for &stop in stops {
                    for &airborne in tyres {
                        for &damper in pieces {
                            let mode = Mode {
                                damper,
                                airborne,
                                stop,
                            };
                            models.push(PieceModel::new(params, config, &contacts, mode));
                        }
                    }
                }
                SettingModels {
                    pieces: models,
                    steps: vec![],
                    jumps: vec![],
                    terms: vec![],
                }
            })
            .collect();
        let (setting, piece) = match damper {
            Damper::Linear(_) => (0, 0),
            Damper::Map(_) => (SETTINGS / 2, 2),
        };
        PiecewiseStepper {
            damper,
            contacts,
            settings,
            active,
            counts,
            h: f64::NAN,
            base_level: 0,
            lengths: vec![],
            piece,
            setting,
            found: Cell::new(None),
        }
    }

    /// The piece index of the damper's piece `d`, the tyre's law `t` and the stops' `s` (each an
    /// index into the laws this stepper has).
    #[inline]
    fn index(&self, d: usize, t: usize, s: usize) -> usize {
        d + self.counts[0] * (t + self.counts[1] * s)
    }

    /// The present setting.
    pub fn setting(&self) -> usize {
        self.setting
    }

    /// Selects the curve of `setting` from now on; outside 0..=22, or with a linear damper, it is
    /// refused and nothing changes.
    pub fn set_setting(&mut self, setting: usize) -> Result<(), StepError> {
        if matches!(self.damper, Damper::Linear(_)) {
            return Err(StepError::NoMap);
        }
        if setting >= SETTINGS {
            return Err(StepError::Setting(setting));
        }
        self.setting = setting;
        Ok(())
    }

    /// The map, if the damper follows one.
    pub fn map(&self) -> Option<&DamperMap> {
        match &self.damper {
            Damper::Map(m) => Some(m),
            Damper::Linear(_) => None,
        }
    }

    /// The present curve, if the damper follows a map.
    pub fn curve(&self) -> Option<&Curve> {
        self.map().map(|m| &m.curves()[self.setting])
    }

    /// The contacts.
    pub fn contacts(&self) -> &Contacts {
        &self.contacts
    }

    /// The piece of the present setting that holds the state `x` with input `u`: the stops' law
    /// from the compression, the tyre's from its load, then the damper's piece (the node equation
    /// has one solution).
    fn piece_of(&self, x: &State, u: &Input) -> usize {
        // The same question (compared as numbers: a NaN is never the same one, and is searched).
        if let Some((setting, hint, fx, fu, piece)) = self.found.get() {
            if setting == self.setting && hint == self.piece && fx == *x && fu == *u {
                return piece;
            }
        }
        let piece = self.search_piece(x, u);
        self.found
            .set(Some((self.setting, self.piece, *x, *u, piece)));
        piece
    }

    fn search_piece(&self, x: &State, u: &Input) -> usize {
        let pieces = &self.settings[self.setting].pieces;
        let any = &pieces[0];
        let s = if self.counts[2] > 1 {
            match self.contacts.side(any.guard(COMPRESSION, x, u)) {
                StopSide::Rebound => 0,
                StopSide::Free => 1,
                StopSide::Bump => 2,
            }
        } else {
            0
        };
        let t = usize::from(self.counts[1] > 1 && any.guard(LOAD, x, u) < 0.0);
        let n = self.counts[0];
        let first = self.index(0, t, s);
        let hint = self.piece % n;
        std::iter::once(hint)
            .chain(0..n)
            .map(|d| first + d)
            .find(|&i| {
                let m = &pieces[i];
                let v = m.guard(VELOCITY, x, u);
                m.low[VELOCITY] <= v && v <= m.high[VELOCITY]
            })
            .unwrap_or(first + hint)
    }

    /// The outputs at state `x`, input `u`, with the present curve.
    pub fn outputs(&self, x: &State, u: &Input) -> Outputs {
        let m = self.active(x, u);
        m.ss.c * x + m.ss.d * u + m.e
    }

    /// One output at state `x`, input `u`: bit for bit `outputs(x, u)[o]`.
    pub fn output(&self, o: Output, x: &State, u: &Input) -> f64 {
        let m = self.active(x, u);
        m.ss.output(o, x, u) + m.e[o.index()]
    }

    fn active(&self, x: &State, u: &Input) -> &PieceModel {
        &self.settings[self.setting].pieces[self.piece_of(x, u)]
    }

    /// The laws in force at the end of the last step (no search: the step found them).
    pub fn last_mode(&self) -> Mode {
        let pieces = &self.settings[self.setting].pieces;
        pieces[self.piece.min(pieces.len() - 1)].mode
    }

    /// The laws in force at state `x` with input `u`.
    pub fn mode(&self, x: &State, u: &Input) -> Mode {
        self.active(x, u).mode
    }

    /// The linear part of the model in the piece that holds `x`: its `A`, `B`, `C`, `D` are the
    /// exact Jacobians there (the constant forces of the piece do not enter them).
    pub fn jacobian(&self, x: &State, u: &Input) -> &StateSpace {
        &self.active(x, u).ss
    }

    /// `x' = A x + B u + g` in the piece that holds `x`.
    pub fn derivative(&self, x: &State, u: &Input) -> State {
        let m = self.active(x, u);
        m.ss.a * x + m.ss.b * u + m.g
    }

    /// Functions of state and input that change sign exactly where a law changes (for the event
    /// indicators of a Model Exchange solver), in this order: the damper velocity plus the rebound
    /// knee, the damper velocity, the damper velocity minus the compression knee, the tyre's total
    /// load, the bump stop's clearance minus the compression, the compression plus the rebound
    /// stop's clearance. A law that cannot change (a linear damper, a tyre that cannot lift, a stop
    /// that never engages) gives a constant 1.
    pub fn switch_functions(&self, x: &State, u: &Input) -> [f64; SWITCHES] {
        let m = self.active(x, u);
        let mut f = [1.0; SWITCHES];
        if let Some(c) = self.curve() {
            let v = m.guard(VELOCITY, x, u);
            f[..3].copy_from_slice(&[v + c.v_reb_knee, v, v - c.v_comp_knee]);
        }
        if self.contacts.can_lift {
            f[3] = m.guard(LOAD, x, u);
        }
        let s = m.guard(COMPRESSION, x, u);
        if self.contacts.bump.can_engage() {
            f[4] = self.contacts.bump.clearance - s;
        }
        if self.contacts.rebound.can_engage() {
            f[5] = s + self.contacts.rebound.clearance;
        }
        f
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
            let blocks: Vec<Vec<Blocks>> = self
                .lengths
                .iter()
                .map(|&tau| {
                    s.pieces
                        .iter()
                        .map(|p| affine_exponential(p, tau))
                        .collect()
                })
                .collect();
            s.steps = blocks
                .iter()
                .map(|b| b.iter().map(AffineStep::from_blocks).collect())
                .collect();
            s.terms = blocks
                .iter()
                .zip(&self.lengths)
                .map(|(b, &tau)| {
                    s.pieces
                        .iter()
                        .zip(b)
                        .map(|(p, b)| guard_terms(p, b, tau))
                        .collect()
                })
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

    /// Whether every active guard of `m` holds, nearly, at `x` with `u`, or the state is not
    /// finite (it has no piece: halving would not find one, and the caller refuses it).
    #[inline]
    fn ends_in(&self, m: &PieceModel, x: &State, u: &Input) -> bool {
        self.active.iter().all(|&g| {
            let v = m.guard(g, x, u);
            m.holds_nearly(g, v) || !v.is_finite()
        })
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
            let terms = &s.terms[k][*piece];
            let z = term_inputs(x, &u, road.slope);
            let leaves = self.active.iter().any(|&g| {
                let predicted = (0..TERMS)
                    .filter(|j| !(held && SLOPE_TERMS.contains(j)))
                    .fold(0.0, |v, j| v + terms[g][j] * z[j]);
                m.surely_leaves(g, predicted)
            });
            if leaves {
                return halve(x, piece, budget);
            }
        }
        let next = s.steps[k][*piece].advance(x, &u, road.slope, held);
        let end = road.at(t + self.lengths[k]);
        if self.ends_in(m, &next, &end) {
            *x = next;
        } else if last {
            *x = next;
            *piece = self.piece_of(x, &end);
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
        let mut piece = self.piece_of(x, u0);
        let base = self.h * 0.5f64.powi(self.base_level as i32);
        let sub_steps = 1usize << self.base_level;
        let mut budget = ADVANCES_PER_SUB_STEP * sub_steps;
        let s = &self.settings[self.setting];
        let mut i = 0;
        while i < sub_steps {
            let ahead = (sub_steps - i).min(JUMP_MAX);
            let u = road.at(i as f64 * base);
            let jumps = &s.jumps[piece];
            let stay = jumps.stay(&s.pieces[piece], &self.active, x, &u, slope, held, ahead);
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
            let mut piece = self.piece_of(x, u0);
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
            let end = road.at(t + self.lengths[k]);
            if self.ends_in(&s.pieces[*piece], &next, &end) {
                *x = next;
            } else if k + 1 == s.steps.len() || *budget == 0 {
                *x = next;
                *piece = self.piece_of(x, &end);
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

    /// The remembered piece is the one a search finds, whatever came between: steps (which move
    /// the hint), a setting changed, the same state read with another input; and a read repeated
    /// is remembered.
    #[test]
    fn the_remembered_piece_is_the_searched_one() {
        let mut stepper = PiecewiseStepper::with_contacts(
            &Params::default(),
            Configuration::BodyFree,
            Damper::Map(Box::new(map())),
            reachable(),
        );
        let mut x = State::zeros();
        let mut hits = 0;
        for k in 0..3000 {
            let (u, rate) = road(k as f64 * 1e-3);
            if k % 97 == 0 {
                stepper.set_setting(k % SETTINGS).expect("a valid setting");
            }
            for input in [u, u + rate * 1e-3, u] {
                for _ in 0..2 {
                    hits += usize::from(stepper.found.get().is_some_and(|(s, h, fx, fu, _)| {
                        s == stepper.setting && h == stepper.piece && fx == x && fu == input
                    }));
                    assert_eq!(
                        stepper.piece_of(&x, &input),
                        stepper.search_piece(&x, &input)
                    );
                }
            }
            stepper.step_ramp(&mut x, 1e-3, &u, &rate).expect("valid");
        }
        assert!(hits >= 3 * 3000, "a repeated read is remembered: {hits}");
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

    /// Lift-off and both stops within reach of [`road`]: a light wheel load and stops 6 mm away.
    fn reachable() -> Contacts {
        let stop = crate::contact::Stop {
            clearance: 0.006,
            stiffness: 2e5,
        };
        Contacts {
            can_lift: true,
            static_load: 1200.0,
            bump: stop,
            rebound: stop,
        }
    }

    /// From the same state, one step with jumps and predictions and one sub-step by sub-step end
    /// in the same piece and differ by rounding only: the exponential of `k` sub-steps is computed
    /// directly instead of as `k` products, each accurate to a few units in the last place of the
    /// state's scale. (The predictions change no decision: they are trusted only far from it.)
    /// Held and ramped inputs, 1 ms and 0.25 ms steps (16 and 4 sub-steps), three settings, and a
    /// step of 3 ms (48 sub-steps: three jumps of at most 16); the map alone, the map with lift-off
    /// and stops, and the linear damper with them.
    #[test]
    fn jumps_agree_with_the_sub_step_search_to_rounding() {
        let p = Params::default();
        let mut worst = 0.0f64;
        // Changes of the damper's piece, of contact and of the stops' side.
        let mut switches = [0usize; 3];
        let variants = [
            (Damper::Map(Box::new(map())), Contacts::default()),
            (Damper::Map(Box::new(map())), reachable()),
            (Damper::Linear(p.c_s), reachable()),
        ];
        for (damper, contacts) in variants {
            let settings: &[usize] = match damper {
                Damper::Map(_) => &[0, 11, 22],
                Damper::Linear(_) => &[0],
            };
            for &setting in settings {
                for (h, ramped) in [(1e-3, false), (1e-3, true), (2.5e-4, false), (3e-3, true)] {
                    let mut fast = PiecewiseStepper::with_contacts(
                        &p,
                        Configuration::BodyFree,
                        damper.clone(),
                        contacts,
                    );
                    if setting != 0 || fast.map().is_some() {
                        fast.set_setting(setting).expect("a valid setting");
                    }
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
                        let end = u + slope * h;
                        let (before, after) = (fast.mode(&x, &u), fast.mode(&b, &end));
                        switches[0] += usize::from(before.damper != after.damper);
                        switches[1] += usize::from(before.airborne != after.airborne);
                        switches[2] += usize::from(before.stop != after.stop);
                        x = b;
                    }
                }
            }
        }
        assert!(
            switches.iter().all(|&s| s > 500),
            "the road switches every law often: {switches:?}"
        );
        assert!(
            worst < 5e-14,
            "largest difference {worst:e} of the state's scale"
        );
    }
}
