//! The linear state-space model `x' = A x + B u`, `y = C x + D u`.
//!
//! State `x = [x1, x1', x2, xb, xb']`: hub displacement and velocity, node (top-mount base)
//! displacement, body displacement and velocity. Input `u = [y, y']`: road displacement and velocity.
//! Positions are measured from static equilibrium, up positive, gravity excluded.
//!
//! The node is massless, so the force through spring and shock absorber equals the force in the top
//! mount: `k_s (x1 - x2) + c_s (x1' - x2') = k_tm (x2 - xb) + c_tm (x2' - xb')`, which gives
//! `(c_s + c_tm) x2' = k_s x1 + c_s x1' - (k_s + k_tm) x2 + k_tm xb + c_tm xb'`. With the body fixed
//! and `c_tm = 0` this is row 3 of the paper's eq 3, and the hub equation reduces to its row 2,
//! `m_u x1'' = -k_t x1 - k_tm x2 + k_t y`.

use crate::params::{Configuration, Params};
use nalgebra::{SMatrix, SVector};

/// Number of states.
pub const N_STATES: usize = 5;
/// Number of inputs (road displacement and velocity).
pub const N_INPUTS: usize = 2;
/// Number of outputs, in the order of [`Output`].
pub const N_OUTPUTS: usize = 13;

/// State vector `[x1, x1', x2, xb, xb']`.
pub type State = SVector<f64, N_STATES>;
/// Input vector `[y, y']`.
pub type Input = SVector<f64, N_INPUTS>;
/// Output vector, indexed by [`Output`].
pub type Outputs = SVector<f64, N_OUTPUTS>;
/// State matrix.
pub type MatA = SMatrix<f64, N_STATES, N_STATES>;
/// Input matrix.
pub type MatB = SMatrix<f64, N_STATES, N_INPUTS>;
/// Output matrix.
pub type MatC = SMatrix<f64, N_OUTPUTS, N_STATES>;
/// Feedthrough matrix.
pub type MatD = SMatrix<f64, N_OUTPUTS, N_INPUTS>;

/// Index of each state in [`State`].
pub mod state {
    /// Hub displacement x1, m.
    pub const HUB_Z: usize = 0;
    /// Hub velocity x1', m/s.
    pub const HUB_V: usize = 1;
    /// Node displacement x2, m.
    pub const MOUNT_Z: usize = 2;
    /// Body displacement xb, m.
    pub const BODY_Z: usize = 3;
    /// Body velocity xb', m/s.
    pub const BODY_V: usize = 4;
}

/// The outputs, each a linear function of state and input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(usize)]
pub enum Output {
    /// Hub displacement x1, m.
    HubZ,
    /// Hub velocity, m/s.
    HubV,
    /// Hub acceleration, m/s2.
    HubA,
    /// Body displacement, m (zero with the body fixed).
    BodyZ,
    /// Body velocity, m/s.
    BodyV,
    /// Body acceleration, m/s2.
    BodyA,
    /// Node (top-mount base) displacement x2, m.
    MountZ,
    /// Suspension spring compression x1 - x2, m.
    SpringCompression,
    /// Shock absorber compression velocity x1' - x2', m/s.
    DamperVelocity,
    /// Shock absorber force c_s (x1' - x2'), compression positive, N.
    DamperForce,
    /// Force the top mount puts into the body, up positive, N.
    MountForce,
    /// Tyre force k_t (y - x1) + c_t (y' - x1'), compression positive, N: the dynamic force from
    /// static equilibrium (see [`crate::contact`] for the airborne wheel).
    TyreForce,
    /// Force of the travel stops, compression positive, N (zero between them, so always in this
    /// linear model; see [`crate::contact`]).
    StopForce,
}

impl Output {
    /// Every output in vector order.
    pub const ALL: [Output; N_OUTPUTS] = [
        Output::HubZ,
        Output::HubV,
        Output::HubA,
        Output::BodyZ,
        Output::BodyV,
        Output::BodyA,
        Output::MountZ,
        Output::SpringCompression,
        Output::DamperVelocity,
        Output::DamperForce,
        Output::MountForce,
        Output::TyreForce,
        Output::StopForce,
    ];

    /// Position in [`Outputs`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The matrices of one parameter set and configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateSpace {
    /// State matrix A.
    pub a: MatA,
    /// Input matrix B.
    pub b: MatB,
    /// Output matrix C.
    pub c: MatC,
    /// Feedthrough matrix D.
    pub d: MatD,
}

impl StateSpace {
    /// Builds the model. The parameters must be valid ([`Params::validate`]).
    pub fn new(p: &Params, config: Configuration) -> Self {
        use state::*;
        let coupled = config.body_coupled();
        let free = config.body_moves();
        let node_damping = p.c_s + p.c_tm;

        // x2' as a row over the states; the node equation has no input term.
        let mut node_rate = SMatrix::<f64, 1, N_STATES>::zeros();
        node_rate[HUB_Z] = p.k_s / node_damping;
        node_rate[HUB_V] = p.c_s / node_damping;
        node_rate[MOUNT_Z] = -(p.k_s + p.k_tm) / node_damping;
        if coupled {
            node_rate[BODY_Z] = p.k_tm / node_damping;
            node_rate[BODY_V] = p.c_tm / node_damping;
        }

        let mut damper_velocity = -node_rate;
        damper_velocity[HUB_V] += 1.0;
        let mut compression = SMatrix::<f64, 1, N_STATES>::zeros();
        compression[HUB_Z] = 1.0;
        compression[MOUNT_Z] = -1.0;
        // Force through the suspension (spring plus shock absorber), equal to the top-mount force.
        let damper_force = p.c_s * damper_velocity;
        let suspension_force = p.k_s * compression + damper_force;

        let mut tyre_force_x = SMatrix::<f64, 1, N_STATES>::zeros();
        tyre_force_x[HUB_Z] = -p.k_t;
        tyre_force_x[HUB_V] = -p.c_t;
        let tyre_force_u = SMatrix::<f64, 1, N_INPUTS>::new(p.k_t, p.c_t);

        let hub_accel = (tyre_force_x - suspension_force) / p.m_u;
        let body_accel = if free {
            suspension_force / p.m_s
        } else {
            SMatrix::<f64, 1, N_STATES>::zeros()
        };

        let mut a = MatA::zeros();
        a[(HUB_Z, HUB_V)] = 1.0;
        a.set_row(HUB_V, &hub_accel);
        a.set_row(MOUNT_Z, &node_rate);
        if coupled {
            // A driven body moves at its given velocity (its acceleration is not known here).
            a[(BODY_Z, BODY_V)] = 1.0;
        }
        if free {
            a.set_row(BODY_V, &body_accel);
        }
        let mut b = MatB::zeros();
        b.set_row(HUB_V, &(tyre_force_u / p.m_u));

        let mut c = MatC::zeros();
        let mut d = MatD::zeros();
        c[(Output::HubZ.index(), HUB_Z)] = 1.0;
        c[(Output::HubV.index(), HUB_V)] = 1.0;
        c.set_row(Output::HubA.index(), &hub_accel);
        d.set_row(Output::HubA.index(), &(tyre_force_u / p.m_u));
        c[(Output::BodyZ.index(), BODY_Z)] = 1.0;
        c[(Output::BodyV.index(), BODY_V)] = 1.0;
        c.set_row(Output::BodyA.index(), &body_accel);
        c[(Output::MountZ.index(), MOUNT_Z)] = 1.0;
        c.set_row(Output::SpringCompression.index(), &compression);
        c.set_row(Output::DamperVelocity.index(), &damper_velocity);
        c.set_row(Output::DamperForce.index(), &damper_force);
        c.set_row(Output::MountForce.index(), &suspension_force);
        c.set_row(Output::TyreForce.index(), &tyre_force_x);
        d.set_row(Output::TyreForce.index(), &tyre_force_u);
        StateSpace { a, b, c, d }
    }

    /// `x' = A x + B u`.
    pub fn derivative(&self, x: &State, u: &Input) -> State {
        self.a * x + self.b * u
    }

    /// `y = C x + D u`.
    pub fn outputs(&self, x: &State, u: &Input) -> Outputs {
        self.c * x + self.d * u
    }

    /// One output, `C[o] x + D[o] u`: bit for bit `outputs(x, u)[o]` (the sums in nalgebra's
    /// order), one row of the product instead of all [`N_OUTPUTS`].
    #[inline]
    pub fn output(&self, o: Output, x: &State, u: &Input) -> f64 {
        let i = o.index();
        let cx = (1..N_STATES).fold(x[0] * self.c[(i, 0)], |s, j| x[j] * self.c[(i, j)] + s);
        let du = (1..N_INPUTS).fold(u[0] * self.d[(i, 0)], |s, j| u[j] * self.d[(i, j)] + s);
        cx + du
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A configuration with every element active, so that no coefficient hides behind a zero.
    fn damped() -> Params {
        Params {
            c_t: 540.0,
            c_tm: 540.0,
            ..Params::default()
        }
    }

    #[test]
    fn body_fixed_matches_paper_eq_3() {
        let p = Params::default();
        let ss = StateSpace::new(&p, Configuration::BodyFixed);
        let (m_u, k_t, k_s, k_tm, c_s) = (p.m_u, p.k_t, p.k_s, p.k_tm, p.c_s);
        let eq3 = [
            [0.0, 1.0, 0.0],
            [-k_t / m_u, 0.0, -k_tm / m_u],
            [k_s / c_s, 1.0, -(k_s + k_tm) / c_s],
        ];
        for (i, row) in eq3.iter().enumerate() {
            for (j, want) in row.iter().enumerate() {
                let got = ss.a[(i, j)];
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "A[{i},{j}]"
                );
            }
        }
        // Eq 4: F = [0, k_t y / m_u, 0].
        assert_eq!(ss.b[(1, 0)], k_t / m_u);
        assert_eq!(ss.b.column(0).sum(), k_t / m_u);
        // The body rows and columns play no part.
        assert!(ss.a.rows(3, 2).iter().all(|&v| v == 0.0));
        assert!(ss.a.columns(3, 2).iter().all(|&v| v == 0.0));
    }

    /// Forces from their physical definitions, written independently of the matrix assembly.
    #[test]
    fn outputs_obey_newton_and_the_node_balance() {
        let p = damped();
        let ss = StateSpace::new(&p, Configuration::BodyFree);
        let x = State::new(0.011, -0.3, 0.004, -0.002, 0.07);
        let u = Input::new(0.02, 0.5);
        let xd = ss.derivative(&x, &u);
        let y = ss.outputs(&x, &u);
        let get = |o: Output| y[o.index()];
        let x2_rate = xd[state::MOUNT_Z];
        let suspension = p.k_s * (x[0] - x[2]) + p.c_s * (x[1] - x2_rate);
        let mount = p.k_tm * (x[2] - x[3]) + p.c_tm * (x2_rate - x[4]);
        let tyre = p.k_t * (u[0] - x[0]) + p.c_t * (u[1] - x[1]);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        assert!(
            close(suspension, mount),
            "massless node: {suspension} vs {mount}"
        );
        assert!(close(get(Output::MountForce), mount));
        assert!(close(get(Output::TyreForce), tyre));
        assert!(close(get(Output::DamperForce), p.c_s * (x[1] - x2_rate)));
        assert!(close(get(Output::DamperVelocity), x[1] - x2_rate));
        assert!(close(get(Output::SpringCompression), x[0] - x[2]));
        assert!(close(p.m_u * get(Output::HubA), tyre - suspension));
        assert!(close(p.m_s * get(Output::BodyA), mount));
        assert!(close(get(Output::HubA), xd[state::HUB_V]));
        assert!(close(get(Output::BodyA), xd[state::BODY_V]));
        assert_eq!(get(Output::HubZ), x[0]);
        assert_eq!(get(Output::BodyV), x[4]);
        assert_eq!(get(Output::MountZ), x[2]);
    }

    #[test]
    fn one_output_is_the_whole_products_entry_bit_for_bit() {
        let mut k = 0u64;
        let mut next = move || {
            k += 1;
            ((k as f64 * 0.754_877_666_246_693).fract() - 0.5) * 10f64.powi((k % 7) as i32 - 3)
        };
        for config in [
            Configuration::BodyFree,
            Configuration::BodyFixed,
            Configuration::BodyDriven,
        ] {
            let ss = StateSpace::new(&damped(), config);
            for _ in 0..2000 {
                let x = State::from_fn(|_, _| next());
                let u = Input::from_fn(|_, _| next());
                let all = ss.outputs(&x, &u);
                for o in Output::ALL {
                    assert_eq!(
                        ss.output(o, &x, &u).to_bits(),
                        all[o.index()].to_bits(),
                        "{o:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn body_fixed_keeps_body_outputs_zero() {
        let ss = StateSpace::new(&damped(), Configuration::BodyFixed);
        let x = State::new(0.01, 0.2, 0.003, 0.0, 0.0);
        let u = Input::new(0.02, 0.5);
        let y = ss.outputs(&x, &u);
        for o in [Output::BodyZ, Output::BodyV, Output::BodyA] {
            assert_eq!(y[o.index()], 0.0);
        }
        let xd = ss.derivative(&x, &u);
        assert_eq!((xd[3], xd[4]), (0.0, 0.0));
    }

    /// The driven body moves at its given velocity (no acceleration) and enters the node balance as
    /// in the free car.
    #[test]
    fn driven_body_is_held_and_couples_through_the_top_mount() {
        let p = damped();
        let driven = StateSpace::new(&p, Configuration::BodyDriven);
        let free = StateSpace::new(&p, Configuration::BodyFree);
        let fixed = StateSpace::new(&p, Configuration::BodyFixed);
        assert_eq!(driven.a[(state::BODY_Z, state::BODY_V)], 1.0);
        let body_rows = driven.a.rows(3, 2).iter().filter(|&&v| v != 0.0).count();
        assert_eq!(body_rows, 1, "only the body velocity moves the body");
        assert_eq!(
            driven.a.fixed_view::<3, 3>(0, 0),
            fixed.a.fixed_view::<3, 3>(0, 0)
        );
        assert_eq!(
            driven.a.fixed_view::<3, 5>(0, 0),
            free.a.fixed_view::<3, 5>(0, 0)
        );
        let nd = p.c_s + p.c_tm;
        assert_eq!(driven.a[(state::MOUNT_Z, state::BODY_Z)], p.k_tm / nd);
        assert_eq!(driven.a[(state::MOUNT_Z, state::BODY_V)], p.c_tm / nd);
        // The mount force at a displaced body: k_tm (x2 - xb) + c_tm (x2' - xb').
        let x = State::new(0.0, 0.0, 0.0, 0.01, 0.2);
        let y = driven.outputs(&x, &Input::zeros());
        let x2_rate = driven.derivative(&x, &Input::zeros())[state::MOUNT_Z];
        let want = p.k_tm * (0.0 - 0.01) + p.c_tm * (x2_rate - 0.2);
        let got = y[Output::MountForce.index()];
        assert!((got - want).abs() < 1e-9 * want.abs(), "{got} vs {want}");
        assert_eq!(y[Output::BodyA.index()], 0.0);
    }
}
