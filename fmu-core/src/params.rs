//! Parameters of the Zener quarter car and their validation.

use std::fmt;

/// Whether the sprung mass moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Configuration {
    /// The paper's constrained rig: the top mount is attached to a rigid frame (eqs 1-4).
    BodyFixed,
    /// The full quarter car: the top mount carries the sprung mass `m_s`.
    BodyFree,
    /// A corner of a vehicle whose body comes from elsewhere: the top mount is attached to a point
    /// whose displacement and velocity (the body states) are given at the start of each step and
    /// which moves at that velocity over the step, so `m_s` plays no part. With the body at rest
    /// this is [`Configuration::BodyFixed`].
    BodyDriven,
}

impl Configuration {
    /// Whether the body is held still.
    pub fn body_fixed(self) -> bool {
        self == Configuration::BodyFixed
    }

    /// Whether the body's motion enters the suspension (free or driven).
    pub fn body_coupled(self) -> bool {
        self != Configuration::BodyFixed
    }

    /// Whether the body states follow the sprung mass's equations of motion.
    pub fn body_moves(self) -> bool {
        self == Configuration::BodyFree
    }
}

/// Physical parameters, SI units. Topology, from the road up: tyre (`k_t` parallel `c_t`) to the
/// hub (`m_u`); suspension spring `k_s` parallel shock absorber `c_s` from the hub to a massless node;
/// top mount (`k_tm` parallel `c_tm`) from the node to the body (`m_s`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Unsprung (wheel hub) mass m_u, kg.
    pub m_u: f64,
    /// Sprung (body) mass m_s, kg; unused when the body is fixed.
    pub m_s: f64,
    /// Suspension spring stiffness k_s, N/m.
    pub k_s: f64,
    /// Shock absorber damping coefficient c_s, N.s/m.
    pub c_s: f64,
    /// Tyre stiffness k_t, N/m.
    pub k_t: f64,
    /// Tyre damping c_t, N.s/m (the paper neglects it).
    pub c_t: f64,
    /// Top mount (series) stiffness k_tm, N/m.
    pub k_tm: f64,
    /// Top mount damping c_tm, N.s/m (the paper neglects it).
    pub c_tm: f64,
}

impl Default for Params {
    /// Table 1 of the paper, with tyre and top-mount damping neglected as in the paper's model.
    fn default() -> Self {
        Params {
            m_u: 37.0,
            m_s: 300.0,
            k_s: 30e3,
            c_s: 3000.0,
            k_t: 425e3,
            c_t: 0.0,
            k_tm: 400e3,
            c_tm: 0.0,
        }
    }
}

/// The rule a parameter value broke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Must be a finite number.
    Finite,
    /// Must be finite and strictly positive.
    Positive,
    /// Must be finite and not negative.
    NonNegative,
    /// `c_s + c_tm` must be > 0, because the node between them is massless.
    NodeDamping,
    /// The model's matrices (stiffnesses over masses and over the node damping) must be finite.
    FiniteModel,
    /// A travel stop's clearance: `>= 0`, and infinite for a stop that never engages.
    Clearance,
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Rule::Finite => "must be finite",
            Rule::Positive => "must be finite and > 0",
            Rule::NonNegative => "must be finite and >= 0",
            Rule::NodeDamping => {
                "c_s + c_tm must be > 0 (the node between shock absorber and top mount is massless)"
            }
            Rule::FiniteModel => {
                "the model's matrices must be finite: a mass or a damping this small, or a \
                 stiffness this large, overflows them"
            }
            Rule::Clearance => "must be >= 0 (inf: the stop never engages)",
        })
    }
}

/// A parameter value that breaks a rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter's name (the paper's symbol).
    pub name: &'static str,
    /// The offending value.
    pub value: f64,
    /// The rule it broke.
    pub rule: Rule,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is invalid: {}",
            self.name, self.value, self.rule
        )
    }
}

impl std::error::Error for ParamError {}

/// Checks one parameter value against its rule.
pub fn check(name: &'static str, value: f64, rule: Rule) -> Result<(), ParamError> {
    let ok = match rule {
        Rule::Finite => value.is_finite(),
        Rule::Positive => value.is_finite() && value > 0.0,
        Rule::NonNegative => value.is_finite() && value >= 0.0,
        Rule::NodeDamping => value.is_finite() && value > 0.0,
        Rule::FiniteModel => value.is_finite(),
        Rule::Clearance => value >= 0.0,
    };
    if ok {
        Ok(())
    } else {
        Err(ParamError { name, value, rule })
    }
}

impl Params {
    /// Every parameter with its name and rule, in declaration order.
    pub fn rules(&self) -> [(&'static str, f64, Rule); 8] {
        [
            ("m_u", self.m_u, Rule::Positive),
            ("m_s", self.m_s, Rule::Positive),
            ("k_s", self.k_s, Rule::Positive),
            ("c_s", self.c_s, Rule::NonNegative),
            ("k_t", self.k_t, Rule::Positive),
            ("c_t", self.c_t, Rule::NonNegative),
            ("k_tm", self.k_tm, Rule::Positive),
            ("c_tm", self.c_tm, Rule::NonNegative),
        ]
    }

    /// Checks every rule; the first broken one is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, value, rule) in self.rules() {
            check(name, value, rule)?;
        }
        check("c_s + c_tm", self.c_s + self.c_tm, Rule::NodeDamping)?;
        // Each value may be valid alone and the model still overflow (a mass of 1e-320 kg, say).
        let ss = crate::model::StateSpace::new(self, Configuration::BodyFree);
        let entries = ss.a.iter().chain(&ss.b).chain(&ss.c).chain(&ss.d);
        match entries.copied().find(|v| !v.is_finite()) {
            Some(value) => Err(ParamError {
                name: "a state-space matrix entry",
                value,
                rule: Rule::FiniteModel,
            }),
            None => Ok(()),
        }
    }

    /// These parameters with another shock absorber coefficient.
    pub fn with_c_s(self, c_s: f64) -> Self {
        Params { c_s, ..self }
    }

    /// These parameters with the top-mount stiffness set to `ratio * k_t`.
    pub fn with_stiffness_ratio(self, ratio: f64) -> Self {
        Params {
            k_tm: ratio * self.k_t,
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_table_1_and_valid() {
        let p = Params::default();
        assert_eq!((p.m_u, p.m_s, p.k_s, p.c_s), (37.0, 300.0, 30e3, 3000.0));
        assert_eq!((p.k_t, p.k_tm, p.c_t, p.c_tm), (425e3, 400e3, 0.0, 0.0));
        assert_eq!(p.validate(), Ok(()));
    }

    #[test]
    fn values_valid_alone_that_overflow_the_model_are_refused() {
        for p in [
            Params {
                m_u: 1e-320,
                ..Params::default()
            },
            Params {
                c_s: 1.7e-315,
                ..Params::default()
            },
            Params {
                m_s: 1e-320,
                ..Params::default()
            },
        ] {
            let e = p.validate().unwrap_err();
            assert_eq!(e.rule, Rule::FiniteModel, "{p:?}");
            assert!(
                e.to_string()
                    .contains("the model's matrices must be finite"),
                "{e}"
            );
        }
    }

    #[test]
    fn every_rule_is_enforced_and_named() {
        type Setter = fn(&mut Params, f64);
        let cases: [(Setter, &str, f64, Rule); 14] = [
            (|p, v| p.m_u = v, "m_u", 0.0, Rule::Positive),
            (|p, v| p.m_u = v, "m_u", f64::NAN, Rule::Positive),
            (|p, v| p.m_s = v, "m_s", -300.0, Rule::Positive),
            (|p, v| p.k_s = v, "k_s", f64::INFINITY, Rule::Positive),
            (|p, v| p.k_s = v, "k_s", -1.0, Rule::Positive),
            (|p, v| p.k_t = v, "k_t", 0.0, Rule::Positive),
            (|p, v| p.k_tm = v, "k_tm", -4e5, Rule::Positive),
            (|p, v| p.c_s = v, "c_s", -1.0, Rule::NonNegative),
            (|p, v| p.c_s = v, "c_s", f64::NAN, Rule::NonNegative),
            (|p, v| p.c_t = v, "c_t", -540.0, Rule::NonNegative),
            (
                |p, v| p.c_t = v,
                "c_t",
                f64::NEG_INFINITY,
                Rule::NonNegative,
            ),
            (|p, v| p.c_tm = v, "c_tm", -0.5, Rule::NonNegative),
            (|p, v| p.c_tm = v, "c_tm", f64::INFINITY, Rule::NonNegative),
            (|p, v| p.c_s = v, "c_s + c_tm", 0.0, Rule::NodeDamping),
        ];
        for (set, name, value, rule) in cases {
            let mut p = Params::default();
            set(&mut p, value);
            let err = p.validate().expect_err(name);
            assert_eq!(err.name, name);
            assert_eq!(err.rule, rule);
            assert!(err.value.to_bits() == value.to_bits() || err.value == value);
            let text = err.to_string();
            assert!(text.starts_with(name), "{text}");
            assert!(text.contains(&format!("{value}")), "{text}");
        }
    }

    #[test]
    fn zero_shock_absorber_is_fine_with_top_mount_damping() {
        let p = Params {
            c_s: 0.0,
            c_tm: 540.0,
            ..Params::default()
        };
        assert_eq!(p.validate(), Ok(()));
    }
}
