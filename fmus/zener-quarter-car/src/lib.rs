//! ZenerQuarterCar.fmu: maps one variable table onto fmu-core's quarter car. Everything FMI is in
//! fmu-export; everything physical in fmu-core; this file only says which variable is which.

use fmu_core::damper::{Curve, DamperMap, SETTINGS};
use fmu_core::modal::{exact_optimum, Optimum};
use fmu_core::params::{check, Rule};
use fmu_core::{Configuration, DesignAnalysis, Input, Output, Params, QuarterCar, State};
use fmu_export::bytes::{Reader, Writer};
use fmu_export::{
    Causality, DependencyKind, Experiment, FmuModel, ModelError, ModelInfo, ModelResult, Value,
    Variability, Variable,
};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The default map, shipped in the FMU's resources folder.
const DEFAULT_MAP: &str = "damper_map.csv";
/// The default setting: the middle of 0..=22.
const DEFAULT_SETTING: i32 = 11;

/// What the car was built for: when one of these changes (only before initialization ends, as they
/// are fixed), the car starts again at rest.
#[derive(Clone, Debug, PartialEq)]
struct Structure {
    config: Configuration,
    map: Option<String>,
}

/// The model behind the FMU: parameters as set, the road input as held, and the simulated car.
#[derive(Clone, Debug)]
pub struct ZenerQuarterCar {
    /// Parameters as set by the host; checked as a whole in `update`.
    params: Params,
    /// The paper's constrained rig when true.
    body_fixed: bool,
    /// Road displacement and velocity, held over each step.
    road: Input,
    /// The car, rebuilt from `params` in `update`.
    car: QuarterCar,
    /// Design results, with the parameters and configuration they are for (None until computed).
    analysis: Option<((Params, Configuration), DesignAnalysis)>,
    /// The exact optimum and what it was found for: it does not depend on `c_s`, so tuning `c_s`
    /// does not search again.
    optimum: Option<(Params, Configuration, Optimum)>,
    /// The present damper setting, 0..=22 (used with the map).
    setting: i32,
    /// Whether the shock absorber follows the map rather than `c_s`.
    use_map: bool,
    /// The map file as named by the host: relative to the resources folder, or absolute.
    map_name: String,
    /// The FMU's resources folder, if the host gave one.
    resources: Option<PathBuf>,
    /// The loaded map and the name it was loaded from.
    map: Option<(String, DamperMap)>,
    /// What `car` was built for.
    built_for: Option<Structure>,
}

impl ZenerQuarterCar {
    fn config(&self) -> Configuration {
        if self.body_fixed {
            Configuration::BodyFixed
        } else {
            Configuration::BodyFree
        }
    }

    fn output(&self, o: Output) -> f64 {
        self.car.outputs(&self.road)[o.index()]
    }

    /// Sets one parameter after checking its own rule; rules between parameters wait for `update`.
    fn set_param(
        &mut self,
        name: &'static str,
        value: f64,
        rule: Rule,
        field: fn(&mut Params) -> &mut f64,
    ) -> ModelResult {
        check(name, value, rule).map_err(ModelError::from_display)?;
        *field(&mut self.params) = value;
        Ok(())
    }

    fn set_road(&mut self, index: usize, value: f64) -> ModelResult {
        self.road[index] = value;
        Ok(())
    }

    /// Loads `map_name` unless it is the map already loaded.
    fn load_map(&mut self) -> ModelResult<DamperMap> {
        if let Some((name, map)) = &self.map {
            if *name == self.map_name {
                return Ok(map.clone());
            }
        }
        let named = Path::new(&self.map_name);
        let path = if named.is_absolute() {
            named.to_path_buf()
        } else {
            let dir = self.resources.as_ref().ok_or_else(|| {
                ModelError(format!(
                    "damper.map '{}' is relative to the resources folder, but the host gave no \
                     fmuResourceLocation (or it does not exist)",
                    self.map_name
                ))
            })?;
            dir.join(named)
        };
        let text = std::fs::read_to_string(&path).map_err(|e| {
            ModelError(format!(
                "damper map {}: cannot be read: {e}",
                path.display()
            ))
        })?;
        let map = DamperMap::parse(&text, &path.display().to_string())
            .map_err(ModelError::from_display)?;
        self.map = Some((self.map_name.clone(), map.clone()));
        Ok(map)
    }

    /// The parameters the analysis uses: with the map, `c_s` is the present setting's low-speed
    /// coefficient (mean of compression and rebound).
    fn effective_params(&self) -> Params {
        match (&self.map, self.use_map) {
            (Some((_, map)), true) => {
                let curve = map.curves()[self.setting as usize];
                self.params.with_c_s(curve.low_speed_mean())
            }
            _ => self.params,
        }
    }
}

/// A fixed or tunable parameter row of type Real.
macro_rules! parameter {
    ($name:literal, $field:ident, $rule:expr, $unit:literal, $variability:expr, $description:literal) => {
        Variable {
            name: $name,
            description: $description,
            causality: Causality::Parameter,
            variability: $variability,
            initial: None,
            value: Value::Real {
                unit: $unit,
                start: Some(Params::default().$field),
                min: Some(0.0),
                max: None,
                get: |m: &ZenerQuarterCar| m.params.$field,
                set: Some(|m: &mut ZenerQuarterCar, v| {
                    m.set_param(stringify!($field), v, $rule, |p| &mut p.$field)
                }),
            },
            direct_inputs: &[],
        }
    };
}

/// Both road inputs, with the same dependency kind: the coefficient is a fixed parameter.
const ROAD: &[(&str, DependencyKind)] = &[
    ("road.z", DependencyKind::Fixed),
    ("road.v", DependencyKind::Fixed),
];

/// An output row, read from fmu-core's output vector.
macro_rules! output {
    ($name:literal, $output:ident, $unit:literal, $direct:expr, $description:literal) => {
        Variable {
            name: $name,
            description: $description,
            causality: Causality::Output,
            variability: Variability::Continuous,
            initial: None,
            value: Value::Real {
                unit: $unit,
                start: None,
                min: None,
                max: None,
                get: |m: &ZenerQuarterCar| m.output(Output::$output),
                set: None,
            },
            direct_inputs: $direct,
        }
    };
}

/// A calculated parameter row, read from the design analysis.
macro_rules! analysis {
    ($name:literal, $field:ident, $unit:literal, $variability:expr, $description:literal) => {
        Variable {
            name: $name,
            description: $description,
            causality: Causality::CalculatedParameter,
            variability: $variability,
            initial: None,
            value: Value::Real {
                unit: $unit,
                start: None,
                min: None,
                max: None,
                // `update` runs before every read, so the analysis is there whenever one is made.
                get: |m: &ZenerQuarterCar| m.analysis.map_or(f64::NAN, |(_, a)| a.$field),
                set: None,
            },
            direct_inputs: &[],
        }
    };
}

fn road_input(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    get: fn(&ZenerQuarterCar) -> f64,
    set: fn(&mut ZenerQuarterCar, f64) -> ModelResult,
) -> Variable<ZenerQuarterCar> {
    Variable {
        name,
        description,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: None,
        value: Value::Real {
            unit,
            start: Some(0.0),
            min: None,
            max: None,
            get,
            set: Some(set),
        },
        direct_inputs: &[],
    }
}

fn variables() -> Vec<Variable<ZenerQuarterCar>> {
    use Variability::{Fixed, Tunable};
    vec![
        parameter!("m_u", m_u, Rule::Positive, "kg", Fixed, "Unsprung (wheel hub) mass"),
        parameter!("m_s", m_s, Rule::Positive, "kg", Fixed, "Sprung (body) mass; unused when body_fixed"),
        parameter!("k_s", k_s, Rule::Positive, "N/m", Fixed, "Suspension spring stiffness (hub to node)"),
        parameter!("k_t", k_t, Rule::Positive, "N/m", Fixed, "Tyre stiffness (road to hub)"),
        parameter!("k_tm", k_tm, Rule::Positive, "N/m", Fixed, "Top mount (series) stiffness (node to body)"),
        parameter!("c_t", c_t, Rule::NonNegative, "N.s/m", Fixed, "Tyre damping (the paper neglects it: 0)"),
        parameter!("c_tm", c_tm, Rule::NonNegative, "N.s/m", Fixed, "Top mount damping (the paper neglects it: 0); c_s + c_tm must be > 0"),
        Variable {
            name: "body_fixed",
            description: "true: the body is held still (the paper's constrained rig, eqs 1-4); false: the full quarter car",
            causality: Causality::Parameter,
            variability: Fixed,
            initial: None,
            value: Value::Boolean {
                start: Some(false),
                get: |m| m.body_fixed,
                set: Some(|m, v| {
                    m.body_fixed = v;
                    Ok(())
                }),
            },
            direct_inputs: &[],
        },
        parameter!("c_s", c_s, Rule::NonNegative, "N.s/m", Tunable, "Shock absorber damping coefficient of the linear damper (damper.use_map false); tunable between steps"),
        Variable {
            name: "damper.use_map",
            description: "false: the linear shock absorber c_s (the paper's model); true: the force from damper.map at damper.setting",
            causality: Causality::Parameter,
            variability: Fixed,
            initial: None,
            value: Value::Boolean {
                start: Some(false),
                get: |m| m.use_map,
                set: Some(|m, v| {
                    m.use_map = v;
                    Ok(())
                }),
            },
            direct_inputs: &[],
        },
        Variable {
            name: "damper.map",
            description: "The damper map (CSV): a file in the FMU's resources folder, or an absolute path; read when initialization ends",
            causality: Causality::Parameter,
            variability: Fixed,
            initial: None,
            value: Value::String {
                start: Some(DEFAULT_MAP),
                get: |m| m.map_name.clone(),
                set: Some(|m, v| {
                    m.map_name = v.to_string();
                    Ok(())
                }),
            },
            direct_inputs: &[],
        },
        Variable {
            name: "damper.setting",
            description: "Damper setting, 0 (softest) to 22 (hardest), with damper.use_map; may change at any communication point",
            causality: Causality::Input,
            variability: Variability::Discrete,
            initial: None,
            value: Value::Integer {
                start: Some(DEFAULT_SETTING),
                min: Some(0),
                max: Some(SETTINGS as i32 - 1),
                get: |m| m.setting,
                set: Some(|m, v| {
                    m.setting = v;
                    Ok(())
                }),
            },
            direct_inputs: &[],
        },
        road_input("road.z", "m", "Road displacement under the tyre, up positive, from static equilibrium", |m| m.road[0], |m, v| m.set_road(0, v)),
        road_input("road.v", "m/s", "Road vertical velocity (matters only when c_t > 0)", |m| m.road[1], |m, v| m.set_road(1, v)),
        output!("hub.z", HubZ, "m", &[], "Hub displacement x1, up positive, from static equilibrium"),
        output!("hub.v", HubV, "m/s", &[], "Hub velocity"),
        output!("hub.a", HubA, "m/s2", ROAD, "Hub acceleration"),
        output!("body.z", BodyZ, "m", &[], "Body displacement (0 when body_fixed)"),
        output!("body.v", BodyV, "m/s", &[], "Body velocity (0 when body_fixed)"),
        output!("body.a", BodyA, "m/s2", &[], "Body acceleration (0 when body_fixed)"),
        output!("mount.z", MountZ, "m", &[], "Displacement x2 of the node between shock absorber and top mount"),
        output!("spring.compression", SpringCompression, "m", &[], "Suspension compression hub.z - mount.z"),
        output!("damper.velocity", DamperVelocity, "m/s", &[], "Shock absorber compression velocity, d/dt of spring.compression"),
        output!("damper.force", DamperForce, "N", &[], "Shock absorber force c_s * damper.velocity, compression positive"),
        output!("mount.force", MountForce, "N", &[], "Force the top mount puts into the body, up positive"),
        output!("tyre.force", TyreForce, "N", ROAD, "Tyre force k_t (road.z - hub.z) + c_t (road.v - hub.v), compression positive"),
        analysis!("analysis.c_opt_closed_form", c_opt_closed_form, "N.s/m", Fixed, "Paper eq 13 (with eq 11 corrected): closed-form optimal c_s"),
        analysis!("analysis.c_opt_modal_closed_form", c_opt_modal_closed_form, "N.s/m", Fixed, "Closed form of the exact body-fixed modal optimum, (k_s + k_tm) sqrt(w_0 / w_inf^3) (not in the paper)"),
        analysis!("analysis.c_opt_exact", c_opt_exact, "N.s/m", Fixed, "c_s maximizing the hub-mode damping ratio of the configured model (eigenvalue search)"),
        analysis!("analysis.zeta_hub_max", zeta_hub_max, "1", Fixed, "Hub-mode damping ratio at analysis.c_opt_exact"),
        analysis!("analysis.f_hub", f_hub, "Hz", Tunable, "Hub-mode natural frequency at the present c_s"),
        analysis!("analysis.zeta_hub", zeta_hub, "1", Tunable, "Hub-mode damping ratio at the present c_s"),
        analysis!("analysis.f_body", f_body, "Hz", Tunable, "Body-mode natural frequency at the present c_s (0 when body_fixed)"),
        analysis!("analysis.zeta_body", zeta_body, "1", Tunable, "Body-mode damping ratio at the present c_s (0 when body_fixed)"),
        analysis!("analysis.f_crossover", f_crossover, "Hz", Fixed, "Body-fixed cross-over frequency: all transmissibility curves pass through it"),
        analysis!("analysis.T_crossover", t_crossover, "1", Fixed, "Body-fixed transmissibility |X1/Y| at the cross-over"),
        analysis!("analysis.T_static", t_static, "1", Fixed, "Body-fixed transmissibility as the frequency goes to 0"),
    ]
}

const DOCUMENTATION: &str = include_str!("documentation.html");

impl FmuModel for ZenerQuarterCar {
    fn info() -> &'static ModelInfo<Self> {
        static INFO: OnceLock<ModelInfo<ZenerQuarterCar>> = OnceLock::new();
        INFO.get_or_init(|| ModelInfo {
            model_name: "ZenerQuarterCar",
            model_identifier: "ZenerQuarterCar",
            description: "Relaxation-type (Zener) quarter car with a top mount in series with the shock absorber (Thite et al.)",
            author: "zener-fmu contributors",
            version: env!("CARGO_PKG_VERSION"),
            default_experiment: Experiment {
                start_time: 0.0,
                stop_time: 2.0,
                step_size: 1e-3,
            },
            variables: variables(),
            documentation_html: DOCUMENTATION,
            derived: Default::default(),
        })
    }

    fn instantiate(resources: Option<&Path>) -> ModelResult<Self> {
        let params = Params::default();
        let car =
            QuarterCar::new(params, Configuration::BodyFree).map_err(ModelError::from_display)?;
        Ok(ZenerQuarterCar {
            params,
            body_fixed: false,
            road: Input::zeros(),
            car,
            analysis: None,
            optimum: None,
            setting: DEFAULT_SETTING,
            use_map: false,
            map_name: DEFAULT_MAP.to_string(),
            resources: resources.map(Path::to_path_buf),
            map: None,
            built_for: None,
        })
    }

    fn update(&mut self) -> ModelResult {
        let config = self.config();
        let map = if self.use_map {
            Some(self.load_map()?)
        } else {
            None
        };
        let effective = self.effective_params();
        effective.validate().map_err(ModelError::from_display)?;
        let structure = Structure {
            config,
            map: self.use_map.then(|| self.map_name.clone()),
        };
        if self.built_for.as_ref() != Some(&structure) {
            // Only before initialization ends (these are fixed): start again at rest.
            self.car = match map {
                Some(m) => QuarterCar::with_map(effective, config, m),
                None => QuarterCar::new(effective, config),
            }
            .map_err(ModelError::from_display)?;
            self.built_for = Some(structure);
        } else if !self.use_map && effective != *self.car.params() {
            // A tuned c_s keeps the state.
            self.car
                .set_params(effective)
                .map_err(ModelError::from_display)?;
        }
        if self.use_map {
            self.car
                .set_setting(self.setting as usize)
                .map_err(ModelError::from_display)?;
        }
        if self
            .analysis
            .is_some_and(|(key, _)| key == (effective, config))
        {
            return Ok(());
        }
        let key = effective.with_c_s(0.0);
        let optimum = match self.optimum {
            Some((p, c, o)) if p == key && c == config => o,
            _ => {
                let o = exact_optimum(&effective, config).map_err(ModelError::from_display)?;
                self.optimum = Some((key, config, o));
                o
            }
        };
        let analysis = DesignAnalysis::with_optimum(&effective, config, optimum);
        self.analysis = Some(((effective, config), analysis));
        Ok(())
    }

    fn do_step(&mut self, _time: f64, step: f64) -> ModelResult {
        self.car
            .step_zoh(step, &self.road)
            .map_err(ModelError::from_display)
    }

    fn save(&self, out: &mut Writer) {
        for (_, value, _) in self.params.rules() {
            out.f64(value);
        }
        out.bool(self.body_fixed);
        self.road.iter().for_each(|&v| out.f64(v));
        self.car.state().iter().for_each(|&v| out.f64(v));
        out.i32(self.setting);
        out.bool(self.use_map);
        out.str(&self.map_name);
        // The map itself travels with the state, so a restored run does not depend on the file.
        match &self.map {
            Some((name, map)) if self.use_map => {
                out.bool(true);
                out.str(name);
                for c in map.curves() {
                    for v in c.values() {
                        out.f64(v);
                    }
                }
            }
            _ => out.bool(false),
        }
    }

    fn restore(r: &mut Reader<'_>, resources: Option<&Path>) -> ModelResult<Self> {
        let mut m = Self::instantiate(resources)?;
        let mut values = [0.0; 8];
        for v in values.iter_mut() {
            *v = r.f64()?;
        }
        let [m_u, m_s, k_s, c_s, k_t, c_t, k_tm, c_tm] = values;
        m.params = Params {
            m_u,
            m_s,
            k_s,
            c_s,
            k_t,
            c_t,
            k_tm,
            c_tm,
        };
        m.body_fixed = r.bool()?;
        for i in 0..2 {
            m.road[i] = finite(r.f64()?, "road input")?;
        }
        let mut x = State::zeros();
        for v in x.iter_mut() {
            *v = finite(r.f64()?, "state")?;
        }
        if m.body_fixed && (x[3] != 0.0 || x[4] != 0.0) {
            return Err(ModelError(
                "serialized state: body states must be 0 with body_fixed".into(),
            ));
        }
        m.setting = r.i32()?;
        if !(0..SETTINGS as i32).contains(&m.setting) {
            return Err(ModelError(format!(
                "serialized state: damper setting {} is not in 0..=22",
                m.setting
            )));
        }
        m.use_map = r.bool()?;
        m.map_name = r.str()?.to_string();
        if r.bool()? {
            let name = r.str()?.to_string();
            let mut curves = [Curve::linear(1.0); SETTINGS];
            for c in curves.iter_mut() {
                let mut v = [0.0; 6];
                for x in v.iter_mut() {
                    *x = r.f64()?;
                }
                *c = Curve::from_values(v);
            }
            let map = DamperMap::from_curves(curves, "serialized state")
                .map_err(ModelError::from_display)?;
            m.map = Some((name, map));
        }
        if m.use_map && m.map.as_ref().is_none_or(|(n, _)| *n != m.map_name) {
            return Err(ModelError(
                "serialized state: the damper map is missing".into(),
            ));
        }
        m.update()?;
        m.car.set_state(x);
        Ok(m)
    }
}

fn finite(v: f64, what: &str) -> ModelResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ModelError(format!(
            "serialized state: {what} {v} is not finite"
        )))
    }
}

fmu_export::export_fmu!(ZenerQuarterCar);
