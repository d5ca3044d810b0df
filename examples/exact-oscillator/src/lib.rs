//! ExactOscillator.fmu: `m x'' + c x' + k x = F`, stepped exactly (zero- or first-order hold on
//! `F`), with Model Exchange, exact Jacobians and output derivatives, exported by the same machinery
//! as ZenerQuarterCar. Its physics is this file: it shares nothing with fmu-core.
//!
//! It is DampedOscillator.fmu (examples/damped-oscillator, written with `#[derive(FmuModel)]`)
//! written against the low-level variable table instead, which the derive generates: the way to
//! go for what the derive does not give, such as an exact stepper with ramped inputs and output
//! derivatives.

use fmu_export::bytes::{Reader, Writer};
use fmu_export::{
    Capabilities, Causality, DependencyKind, Experiment, FmuModel, Lower, ModelError, ModelInfo,
    ModelResult, Once, Value, Variability, Variable,
};
use nalgebra::{Matrix2, Matrix4, Vector2};
use std::path::Path;

/// The oscillator: parameters, input, state, and the cached discretization.
#[derive(Clone, Debug)]
pub struct ExactOscillator {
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
    /// The discretization of the last step size.
    cache: Option<(f64, Discretization)>,
    /// The states have been set from x0, v0 (at the end of initialization).
    started: bool,
}

/// The exact step: `state' = Phi state + Gamma0 F + Gamma1 F'` for `F` ramping over the step.
#[derive(Clone, Copy, Debug)]
struct Discretization {
    phi: Matrix2<f64>,
    gamma0: Vector2<f64>,
    gamma1: Vector2<f64>,
}

impl ExactOscillator {
    fn acceleration(&self) -> f64 {
        (self.force - self.c * self.state[1] - self.k * self.state[0]) / self.m
    }

    /// Sets one state (for a Model Exchange solver); the states no longer follow x0, v0.
    fn set_state(&mut self, i: usize, v: f64) -> ModelResult {
        self.state[i] = v;
        self.started = true;
        Ok(())
    }

    /// The row of `J = d(x, v, a, der(x), der(v)) / d(x, v, F)` for the variable named `unknown`.
    fn jacobian_row(&self, unknown: &str) -> Option<[f64; 3]> {
        let (m, c, k) = (self.m, self.c, self.k);
        Some(match unknown {
            "x" => [1.0, 0.0, 0.0],
            "v" | "der(x)" => [0.0, 1.0, 0.0],
            "a" | "der(v)" => [-k / m, -c / m, 1.0 / m],
            _ => return None,
        })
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

    /// `[[0, 1, 0, 0], [-k/m, -c/m, 1/m, 0], [0, 0, 0, 1], [0, 0, 0, 0]] h` (state, F, F'),
    /// exponentiated: Phi and the responses to F and to its slope.
    fn discretize(&self, h: f64) -> Discretization {
        let mut a = Matrix4::zeros();
        a[(0, 1)] = h;
        a[(1, 0)] = -self.k / self.m * h;
        a[(1, 1)] = -self.c / self.m * h;
        a[(1, 2)] = h / self.m;
        a[(2, 3)] = h;
        let e = a.exp();
        Discretization {
            phi: e.fixed_view::<2, 2>(0, 0).into_owned(),
            gamma0: e.fixed_view::<2, 1>(0, 2).into_owned(),
            gamma1: e.fixed_view::<2, 1>(0, 3).into_owned(),
        }
    }
}

type M = ExactOscillator;

/// A fixed Real parameter stored in `$field`, checked by `$check` (name, value) -> value.
macro_rules! parameter {
    ($name:literal, $field:ident, $unit:literal, $start:expr, $min:expr, $check:expr, $description:literal) => {
        Variable::real_parameter(
            $name,
            $description,
            Variability::Fixed,
            $unit,
            $start,
            $min,
            |s: &M| s.$field,
            |s: &mut M, v| {
                s.$field = $check($name, v)?;
                Ok(())
            },
        )
    };
}

fn any_value(_: &str, v: f64) -> ModelResult<f64> {
    Ok(v)
}

/// A continuous Real that is computed: an output, or (with `derivative_of`) a state derivative.
#[allow(clippy::too_many_arguments)]
fn computed(
    name: &'static str,
    description: &'static str,
    causality: Causality,
    unit: &'static str,
    get: fn(&M) -> f64,
    set: Option<fn(&mut M, f64) -> ModelResult>,
    depends_on: &'static [(&'static str, DependencyKind)],
    derivative_of: Option<&'static str>,
) -> Variable<M> {
    let mut row = Variable::computed(
        name,
        description,
        causality,
        Variability::Continuous,
        unit,
        get,
        depends_on,
        derivative_of,
    );
    if let Value::Real { set: setter, .. } = &mut row.value {
        *setter = set;
    }
    row
}

use DependencyKind::{Constant, Dependent, Fixed};

/// The acceleration and der(v): every known, with fixed factors.
const ACCELERATION: &[(&str, DependencyKind)] = &[
    ("x", Fixed),
    ("v", Fixed),
    ("F", Fixed),
    ("m", Dependent),
    ("c", Dependent),
    ("k", Dependent),
];

fn variables() -> Vec<Variable<M>> {
    vec![
        parameter!("m", m, "kg", 1.0, Lower::Above(0.0), M::positive, "Mass"),
        parameter!(
            "c",
            c,
            "N.s/m",
            0.4,
            Lower::AtLeast(0.0),
            any_value,
            "Viscous damping"
        ),
        parameter!(
            "k",
            k,
            "N/m",
            4.0,
            Lower::Above(0.0),
            M::positive,
            "Spring stiffness"
        ),
        parameter!(
            "x0",
            x0,
            "m",
            0.0,
            Lower::Unbounded,
            any_value,
            "Initial displacement"
        ),
        parameter!(
            "v0",
            v0,
            "m/s",
            0.0,
            Lower::Unbounded,
            any_value,
            "Initial velocity"
        ),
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
            depends_on: &[],
            derivative_of: None,
        },
        Variable::real_input(
            "F",
            "Applied force, positive along x",
            "N",
            0.0,
            |s| s.force,
            |s, v| {
                s.force = v;
                Ok(())
            },
        ),
        computed(
            "x",
            "Displacement (a state; x0 when initialization ends)",
            Causality::Output,
            "m",
            |s| s.state[0],
            Some(|s, v| s.set_state(0, v)),
            &[("x", Constant), ("x0", Dependent)],
            None,
        ),
        computed(
            "v",
            "Velocity (a state; v0 when initialization ends)",
            Causality::Output,
            "m/s",
            |s| s.state[1],
            Some(|s, v| s.set_state(1, v)),
            &[("v", Constant), ("v0", Dependent)],
            None,
        ),
        computed(
            "a",
            "Acceleration (F - c v - k x) / m",
            Causality::Output,
            "m/s2",
            M::acceleration,
            None,
            ACCELERATION,
            None,
        ),
        computed(
            "der(x)",
            "Time derivative of x",
            Causality::Local,
            "m/s",
            |s| s.state[1],
            None,
            &[("v", Constant)],
            Some("x"),
        ),
        computed(
            "der(v)",
            "Time derivative of v",
            Causality::Local,
            "m/s2",
            M::acceleration,
            None,
            ACCELERATION,
            Some("v"),
        ),
    ]
}

impl FmuModel for ExactOscillator {
    fn info() -> &'static ModelInfo<Self> {
        static INFO: Once<ModelInfo<ExactOscillator>> = Once::new();
        INFO.get_or_init(|| ModelInfo {
            model_name: "ExactOscillator",
            model_identifier: "ExactOscillator",
            description: "Mass-spring-damper m x'' + c x' + k x = F, stepped exactly (the low-level table API)",
            author: "zener-fmu contributors",
            version: env!("CARGO_PKG_VERSION"),
            default_experiment: Experiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-2, tolerance: None },
            variables: variables(),
            documentation_html: "<h2>The model</h2><p><code>m x'' + c x' + k x = F</code>, starting from \
                <code>x0</code>, <code>v0</code> when initialization ends. Each Co-Simulation step holds \
                <code>F</code> (or ramps it with the derivative set by fmi2SetRealInputDerivatives) and \
                advances the state by the exact matrix exponential. In Model Exchange the states are \
                <code>x</code> and <code>v</code>. It exists to show that fmu-export exports any model: \
                it shares no code with the quarter car.</p>",
            capabilities: Capabilities {
                event_indicators: 0,
                directional_derivatives: true,
                interpolates_inputs: true,
                output_derivatives: true,
                solver_statistics: false,
            },
            derived: Default::default(),
        })
    }

    // The oscillator reads no file: instantiation need not look the host's resources folder up.
    const READS_RESOURCES: bool = false;

    fn instantiate(_resources: Option<&Path>) -> ModelResult<Self> {
        Ok(ExactOscillator {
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

    fn do_step(&mut self, _time: f64, h: f64, input_rates: &[f64]) -> ModelResult {
        let d = match self.cache {
            Some((ch, d)) if ch == h => d,
            _ => {
                let d = self.discretize(h);
                self.cache = Some((h, d));
                d
            }
        };
        let slope = input_rates.first().copied().unwrap_or(0.0);
        let next = d.phi * self.state + d.gamma0 * self.force + d.gamma1 * slope;
        if !next.iter().all(|v| v.is_finite()) {
            return Err(ModelError(format!(
                "a step of {h} s does not give a finite state (it was kept): use shorter steps"
            )));
        }
        self.state = next;
        self.started = true;
        Ok(())
    }

    fn partial_derivative(&self, unknown: usize, known: usize) -> f64 {
        let vars = &Self::info().variables;
        let column = ["x", "v", "F"].iter().position(|&n| n == vars[known].name);
        match (self.jacobian_row(vars[unknown].name), column) {
            (Some(row), Some(j)) => row[j],
            _ => f64::NAN,
        }
    }

    fn output_rate(&self, output: usize, input_rates: &[f64]) -> f64 {
        let force_rate = input_rates.first().copied().unwrap_or(0.0);
        let a = self.acceleration();
        match Self::info().variables[output].name {
            "x" => self.state[1],
            "v" => a,
            "a" => (force_rate - self.c * a - self.k * self.state[1]) / self.m,
            _ => f64::NAN,
        }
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

fmu_export::export_fmu!(ExactOscillator);
