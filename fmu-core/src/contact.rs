//! Where the quarter car's forces change law: the tyre leaving the road, and the suspension reaching
//! its bump and rebound stops.
//!
//! Positions stay measured from static equilibrium. At equilibrium the tyre carries its static load
//! `F0`, so its total load is `F0 + f_t`, with `f_t = k_t (y - x1) + c_t (y' - x1')` the dynamic
//! force of the linear model. A tyre that can lift never pulls: where `F0 + f_t` would fall below zero
//! the wheel is airborne, the total load is zero and the dynamic force is `-F0` (in equilibrium
//! coordinates gravity and the static forces then leave only `-F0` on the hub: with the body free
//! `F0 = (m_u + m_s) g`, and the body's weight reaches the hub through the suspension's static
//! force).
//!
//! A stop acts in parallel with the suspension spring, on its compression `s = x1 - x2`: the bump
//! stop with `k_bump (s - clearance)` beyond its clearance in compression, the rebound stop with
//! `k_rebound (s + clearance)` beyond its clearance in extension. Both are linear once engaged, so
//! that every piece of the model stays affine and is stepped exactly (a progressive stop would need
//! a nonlinear solver inside its piece; its stiffening is approximated by the contact itself, which
//! goes from zero force to the stop's rate in one switch).
//!
//! Every force is continuous across every switch (the stop's force is zero at its clearance, the
//! tyre's total load is zero where it lifts), so a switch is a kink, as at the damper map's knees.

use crate::params::{check, Configuration, ParamError, Params, Rule};

/// Gravity by default, m/s2.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// One travel stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    /// Travel from static equilibrium before the stop engages, m (>= 0; infinite: never).
    pub clearance: f64,
    /// The stop's stiffness once engaged, N/m (>= 0).
    pub stiffness: f64,
}

impl Stop {
    /// A stop that never engages.
    pub const NONE: Stop = Stop {
        clearance: f64::INFINITY,
        stiffness: 0.0,
    };

    /// Whether the stop can ever act: within reach and with a stiffness.
    pub fn can_engage(&self) -> bool {
        self.clearance.is_finite() && self.stiffness > 0.0
    }
}

/// Tyre lift-off and the travel stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contacts {
    /// Whether the tyre can leave the road (false: the paper's linear tyre, which also pulls).
    pub can_lift: bool,
    /// The tyre's load at static equilibrium F0, N (> 0).
    pub static_load: f64,
    /// The bump stop, on compression.
    pub bump: Stop,
    /// The rebound stop, on extension.
    pub rebound: Stop,
}

impl Default for Contacts {
    /// The paper's model: a tyre that never lifts, stops that never engage, and the static load of
    /// Table 1's quarter car, (m_u + m_s) g.
    fn default() -> Self {
        Contacts {
            can_lift: false,
            static_load: static_tyre_load(
                &Params::default(),
                Configuration::BodyFree,
                STANDARD_GRAVITY,
                0.0,
            ),
            bump: Stop::NONE,
            rebound: Stop::NONE,
        }
    }
}

/// Which side of its stops the suspension is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StopSide {
    /// On the rebound stop (extended beyond its clearance).
    Rebound,
    /// Between the stops.
    Free,
    /// On the bump stop (compressed beyond its clearance).
    Bump,
}

impl StopSide {
    /// Every side, in the order of compression.
    pub const ALL: [StopSide; 3] = [StopSide::Rebound, StopSide::Free, StopSide::Bump];
}

impl Contacts {
    /// Whether any of them can change the linear model's law.
    pub fn engaged(&self) -> bool {
        self.can_lift || self.bump.can_engage() || self.rebound.can_engage()
    }

    /// Every value with its name and rule.
    pub fn rules(&self) -> [(&'static str, f64, Rule); 5] {
        [
            ("tyre.static_load", self.static_load, Rule::Positive),
            ("stop.bump.clearance", self.bump.clearance, Rule::Clearance),
            ("stop.bump.k", self.bump.stiffness, Rule::NonNegative),
            (
                "stop.rebound.clearance",
                self.rebound.clearance,
                Rule::Clearance,
            ),
            ("stop.rebound.k", self.rebound.stiffness, Rule::NonNegative),
        ]
    }

    /// Checks every rule; the first broken one is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.rules()
            .into_iter()
            .try_for_each(|(name, value, rule)| check(name, value, rule))
    }

    /// The stop engaged at spring compression `s`, m (a clearance itself counts as free).
    pub fn side(&self, s: f64) -> StopSide {
        if s > self.bump.clearance {
            StopSide::Bump
        } else if s < -self.rebound.clearance {
            StopSide::Rebound
        } else {
            StopSide::Free
        }
    }

    /// The stop's force on side `side` as `stiffness * s + offset`, compression positive: its
    /// stiffness and offset (both zero between the stops).
    pub fn stop_law(&self, side: StopSide) -> (f64, f64) {
        match side {
            StopSide::Free => (0.0, 0.0),
            StopSide::Bump => (
                self.bump.stiffness,
                -self.bump.stiffness * self.bump.clearance,
            ),
            StopSide::Rebound => (
                self.rebound.stiffness,
                self.rebound.stiffness * self.rebound.clearance,
            ),
        }
    }

    /// The compression interval of `side`, m.
    pub fn interval(&self, side: StopSide) -> (f64, f64) {
        let (bump, rebound) = (self.bump.clearance, -self.rebound.clearance);
        match side {
            StopSide::Free => (rebound, bump),
            StopSide::Bump => (bump, f64::INFINITY),
            StopSide::Rebound => (f64::NEG_INFINITY, rebound),
        }
    }
}

/// The quarter car's static tyre load, N: `(m_u + m_s) g` with the body free, `m_u g` plus the rig's
/// `preload` (N) with the body held by the rig. A corner's comes from the vehicle it belongs to.
pub fn static_tyre_load(p: &Params, config: Configuration, g: f64, preload: f64) -> f64 {
    match config {
        Configuration::BodyFixed => p.m_u * g + preload,
        _ => (p.m_u + p.m_s) * g,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_never_change_the_linear_model() {
        let c = Contacts::default();
        assert!(!c.engaged());
        assert_eq!(c.validate(), Ok(()));
        assert!((c.static_load - 337.0 * 9.81).abs() < 1e-9);
        for s in [-10.0, 0.0, 10.0] {
            assert_eq!(c.side(s), StopSide::Free);
        }
    }

    #[test]
    fn stop_forces_are_zero_at_their_clearance_and_grow_beyond() {
        let c = Contacts {
            bump: Stop {
                clearance: 0.05,
                stiffness: 2e5,
            },
            rebound: Stop {
                clearance: 0.08,
                stiffness: 1e5,
            },
            ..Contacts::default()
        };
        let force = |s: f64| {
            let (k, f0) = c.stop_law(c.side(s));
            k * s + f0
        };
        assert_eq!(force(0.05), 0.0);
        assert!((force(0.06) - 2e5 * 0.01).abs() < 1e-9);
        assert!((force(-0.09) + 1e5 * 0.01).abs() < 1e-9);
        assert_eq!(force(-0.08), 0.0);
        assert_eq!(force(0.0), 0.0);
        for side in StopSide::ALL {
            let (lo, hi) = c.interval(side);
            let (k, f0) = c.stop_law(side);
            // Each law gives zero force at the interval's finite ends.
            for end in [lo, hi].into_iter().filter(|e| e.is_finite()) {
                assert!((k * end + f0).abs() < 1e-9, "{side:?} at {end}");
            }
        }
    }

    #[test]
    fn bad_values_are_named() {
        let mut c = Contacts::default();
        c.rebound.clearance = -0.01;
        let e = c.validate().unwrap_err();
        assert_eq!(e.name, "stop.rebound.clearance");
        assert!(e.to_string().contains("-0.01"), "{e}");
        c.rebound.clearance = f64::NAN;
        assert!(c.validate().is_err());
        let c = Contacts {
            static_load: 0.0,
            ..Contacts::default()
        };
        assert_eq!(c.validate().unwrap_err().name, "tyre.static_load");
    }
}
