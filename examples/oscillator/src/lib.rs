//! DampedOscillator.fmu: `m x'' + c x' + k x = F`, stepped exactly (zero-order hold on `F`), exported
//! by the same machinery as ZenerQuarterCar. Its physics is this file: it shares nothing with
//! fmu-core.

use fmu_export::bytes::{Reader, Writer};
use fmu_export::{
    Causality, DependencyKind, Experiment, FmuModel, ModelError, ModelInfo, ModelResult, Value,
    Variability, Variable,
};
use nalgebra::{Matrix2, Matrix3, Vector2};
use std::path::Path;
use std::sync::OnceLock;

/// The oscillator: parameters, input, state, and the cached discretization.
#[derive(Clone, Debug)]
pub struct DampedOscillator {
    /// Mass m, kg.
    m: f64,
    /// Damping c, N.s/m.
    c: f64,
    /// Stiffness k, N/m.
    k: f64,
    /// Initial displacement, m.
    x0: f64,
    /// Initial velocity, m/s.
    v0: f64,
    /// Free-text note, kept with the model.
    note: String,
    /// Applied force F, N.
    force: f64,
    /// State [x, v].
    state: Vector2<f64>,
    /// (h, Phi, Gamma) of the last step size.
    cache: Option<(f64, Matrix2<f64>, Vector2<f64>)>,
    /// The states have been set from x0, v0 (at the end of initialization).
    started: bool,
}

impl DampedOscillator {
    fn acceleration(&self) -> f64 {
        (self.force - self.c * self.state[1] - self.k * self.state[0]) / self.m
    }

    fn positive(name: &str, v: f64) -> ModelResult<f64> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(ModelError(format!(
                "{name} = {v} is invalid: must be finite and > 0"
            )))
        }
    }

    /// `[[0, 1, 0], [-k/m, -c/m, 1/m], [0, 0, 0]] h`, exponentiated: Phi and the response to F.
    fn discretize(&self, h: f64) -> (Matrix2<f64>, Vector2<f64>) {
        let mut a = Matrix3::zeros();
        a[(0, 1)] = h;
        a[(1, 0)] = -self.k / self.m * h;
        a[(1, 1)] = -self.c / self.m * h;
        a[(1, 2)] = h / self.m;
        let e = a.exp();
        (
            e.fixed_view::<2, 2>(0, 0).into_owned(),
            e.fixed_view::<2, 1>(0, 2).into_owned(),
        )
    }
}

type M = DampedOscillator;

/// A fixed Real parameter stored in `$field`, checked by `$check` (name, value) -> value.
macro_rules! parameter {
    ($name:literal, $field:ident, $unit:literal, $start:expr, $min:expr, $check:expr, $description:literal) => {
        Variable {
            name: $name,
            description: $description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            value: Value::Real {
                unit: $unit,
                start: Some($start),
                min: $min,
                max: None,
                get: |s: &M| s.$field,
                set: Some(|s: &mut M, v| {
                    s.$field = $check($name, v)?;
                    Ok(())
                }),
            },
            direct_inputs: &[],
        }
    };
}

fn any_value(_: &str, v: f64) -> ModelResult<f64> {
    Ok(v)
}

fn output(
    name: &'static str,
    description: &'static str,
    unit: &'static str,
    get: fn(&M) -> f64,
    direct_inputs: &'static [(&'static str, DependencyKind)],
) -> Variable<M> {
    Variable {
        name,
        description,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: None,
        value: Value::Real {
            unit,
            start: None,
            min: None,
            max: None,
            get,
            set: None,
        },
        direct_inputs,
    }
}

fn variables() -> Vec<Variable<M>> {
    vec![
        parameter!("m", m, "kg", 1.0, Some(0.0), M::positive, "Mass"),
        parameter!(
            "c",
            c,
            "N.s/m",
            0.4,
            Some(0.0),
            any_value,
            "Viscous damping"
        ),
        parameter!(
            "k",
            k,
            "N/m",
            4.0,
            Some(0.0),
            M::positive,
            "Spring stiffness"
        ),
        parameter!("x0", x0, "m", 0.0, None, any_value, "Initial displacement"),
        parameter!("v0", v0, "m/s", 0.0, None, any_value, "Initial velocity"),
        Variable {
            name: "note",
            description: "Free text kept with the model (shows the exporter's String handling)",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            value: Value::String {
                start: Some("mass-spring-damper"),
                get: |s| s.note.clone(),
                set: Some(|s, v| {
                    s.note = v.to_string();
                    Ok(())
                }),
            },
            direct_inputs: &[],
        },
        Variable {
            name: "F",
            description: "Applied force, positive along x",
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: None,
            value: Value::Real {
                unit: "N",
                start: Some(0.0),
                min: None,
                max: None,
                get: |s| s.force,
                set: Some(|s, v| {
                    s.force = v;
                    Ok(())
                }),
            },
            direct_inputs: &[],
        },
        output("x", "Displacement", "m", |s| s.state[0], &[]),
        output("v", "Velocity", "m/s", |s| s.state[1], &[]),
        output(
            "a",
            "Acceleration (F - c v - k x) / m",
            "m/s2",
            M::acceleration,
            &[("F", DependencyKind::Fixed)],
        ),
    ]
}

impl FmuModel for DampedOscillator {
    fn info() -> &'static ModelInfo<Self> {
        static INFO: OnceLock<ModelInfo<DampedOscillator>> = OnceLock::new();
        INFO.get_or_init(|| ModelInfo {
            model_name: "DampedOscillator",
            model_identifier: "DampedOscillator",
            description: "Mass-spring-damper m x'' + c x' + k x = F, stepped exactly",
            author: "zener-fmu contributors",
            version: env!("CARGO_PKG_VERSION"),
            default_experiment: Experiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-2 },
            variables: variables(),
            documentation_html: "<h2>The model</h2><p><code>m x'' + c x' + k x = F</code>, starting from \
                <code>x0</code>, <code>v0</code> when initialization ends. Each communication step holds \
                <code>F</code> and advances the state by the exact matrix exponential. It exists to show \
                that fmu-export exports any model: it shares no code with the quarter car.</p>",
            derived: Default::default(),
        })
    }

    fn instantiate(_resources: Option<&Path>) -> ModelResult<Self> {
        Ok(DampedOscillator {
            m: 1.0,
            c: 0.4,
            k: 4.0,
            x0: 0.0,
            v0: 0.0,
            note: "mass-spring-damper".into(),
            force: 0.0,
            state: Vector2::zeros(),
            cache: None,
            started: false,
        })
    }

    fn update(&mut self) -> ModelResult {
        if !(self.c.is_finite() && self.c >= 0.0) {
            return Err(ModelError(format!(
                "c = {} is invalid: must be finite and >= 0",
                self.c
            )));
        }
        if !self.started {
            self.state = Vector2::new(self.x0, self.v0);
        }
        Ok(())
    }

    fn do_step(&mut self, _time: f64, h: f64) -> ModelResult {
        self.started = true;
        let (phi, gamma) = match self.cache {
            Some((ch, phi, gamma)) if ch == h => (phi, gamma),
            _ => {
                let (phi, gamma) = self.discretize(h);
                self.cache = Some((h, phi, gamma));
                (phi, gamma)
            }
        };
        self.state = phi * self.state + gamma * self.force;
        Ok(())
    }

    fn save(&self, out: &mut Writer) {
        for v in [
            self.m,
            self.c,
            self.k,
            self.x0,
            self.v0,
            self.force,
            self.state[0],
            self.state[1],
        ] {
            out.f64(v);
        }
        out.str(&self.note);
        out.bool(self.started);
    }

    fn restore(r: &mut Reader<'_>, resources: Option<&Path>) -> ModelResult<Self> {
        let mut s = Self::instantiate(resources)?;
        s.m = M::positive("m", r.f64()?)?;
        s.c = r.f64()?;
        s.k = M::positive("k", r.f64()?)?;
        s.x0 = r.f64()?;
        s.v0 = r.f64()?;
        s.force = r.f64()?;
        s.state = Vector2::new(r.f64()?, r.f64()?);
        s.note = r.str()?.to_string();
        s.started = r.bool()?;
        let all = [s.c, s.x0, s.v0, s.force, s.state[0], s.state[1]];
        if let Some(bad) = all.iter().find(|v| !v.is_finite()) {
            return Err(ModelError(format!(
                "serialized state: value {bad} is not finite"
            )));
        }
        s.update()?;
        Ok(s)
    }
}

fmu_export::export_fmu!(DampedOscillator);
