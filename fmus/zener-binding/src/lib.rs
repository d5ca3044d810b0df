//! The binding of fmu-core's Zener quarter car to fmu-export, for two FMUs of the same physics:
//! ZenerQuarterCar (the body a state, or held by the rig) and ZenerCorner (the body an input, for
//! vehicle models whose body comes from another tool). Everything FMI is in fmu-export; everything
//! physical in fmu-core; this crate only says which variable is which.

use fmu_core::contact::{static_tyre_load, STANDARD_GRAVITY};
use fmu_core::damper::{Curve, DamperMap, SETTINGS};
use fmu_core::modal::{exact_optimum, Optimum};
use fmu_core::model::state as x;
use fmu_core::params::{check, Rule};
use fmu_core::piecewise::SWITCHES;
use fmu_core::{
    Configuration, Contacts, DesignAnalysis, Input, Output, Params, QuarterCar, State, Stop,
    StopSide,
};
use fmu_export::bytes::{Reader, Writer};
use fmu_export::{
    Capabilities, Causality, DependencyKind, Experiment, FmuModel, Lower, ModelError, ModelInfo,
    ModelResult, Once, Value, Variability, Variable,
};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

/// The default map, shipped in the FMU's resources folder.
const DEFAULT_MAP: &str = "damper_map.csv";
/// The default setting: the middle of 0..=22.
const DEFAULT_SETTING: i32 = 11;
/// The stops' default clearance, m: a travel no suspension has, so that they never engage and the
/// paper's results stay as they are. (The exporter takes finite values only, so no infinity.)
const DEFAULT_CLEARANCE: f64 = 1.0;
/// The stops' default stiffness, N/m: none. A stop acts once it is given a stiffness (a rubber
/// bump stop's is of the order of ten times k_s) and a clearance within the travel; with neither,
/// the paper's linear model keeps its exact stepper and its speed.
const DEFAULT_STOP_STIFFNESS: f64 = 0.0;
/// The rig's default preload, N: Table 1's body weight m_s g, so that the tyre's static load on the
/// rig is the car's.
const DEFAULT_RIG_PRELOAD: f64 = 300.0 * STANDARD_GRAVITY;

/// The corner's default static tyre load, N: Table 1's quarter car, (37 + 300) kg times 9.81 m/s2
/// (written out: the product in floating point is 3305.9700000000003).
const DEFAULT_CORNER_LOAD: f64 = 3305.97;

/// The default stop.
const DEFAULT_STOP: Stop = Stop {
    clearance: DEFAULT_CLEARANCE,
    stiffness: DEFAULT_STOP_STIFFNESS,
};

/// What the car was built for: when one of these changes (only before initialization ends, as they
/// are fixed), the car is built again, keeping its (initial) state.
#[derive(Clone, Debug, PartialEq)]
struct Structure {
    config: Configuration,
    map: Option<String>,
    /// With the map, the parameters its pieces were built with (`c_s` does not enter).
    map_params: Option<Params>,
    /// Lift-off and the stops, with the static tyre load in force.
    contacts: Contacts,
}

/// Which FMU of the physics a model is: its variable table and facts, and where its body is.
pub trait Kind: Clone + std::fmt::Debug + 'static {
    /// True for the corner: the body's motion is an input (body.z moving at body.v over each step).
    const CORNER: bool;
    /// The FMU's static facts, built once.
    fn info() -> &'static ModelInfo<Zener<Self>>;
    /// What each table row is in fmu-core's matrices, found once.
    fn roles() -> &'static [Roles];
}

/// The quarter car: the body is the state of the sprung mass (or held, with body_fixed).
#[derive(Clone, Copy, Debug)]
pub struct QuarterCarKind;

/// The corner: the top mount's attachment point on the body moves as the inputs body.z, body.v say.
#[derive(Clone, Copy, Debug)]
pub struct CornerKind;

/// ZenerQuarterCar.fmu's model.
pub type ZenerQuarterCar = Zener<QuarterCarKind>;
/// ZenerCorner.fmu's model.
pub type ZenerCorner = Zener<CornerKind>;

/// The model behind the FMU: parameters as set, the inputs as held, and the simulated car.
#[derive(Clone, Debug)]
pub struct Zener<K: Kind> {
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
    /// Lift-off and the stops as set; for the corner, with its static tyre load (the quarter
    /// car's follows from its masses, `g` and `rig.preload`).
    contacts: Contacts,
    /// Gravity, m/s2 (the quarter car's static tyre load).
    g: f64,
    /// The rig's preload with body_fixed, N.
    rig_preload: f64,
    /// Whether the tyre is on the road and which stop is engaged, as of the last step or event:
    /// discrete outputs change only there.
    latched: (bool, StopSide),
    kind: PhantomData<K>,
}

impl<K: Kind> Zener<K> {
    fn config(&self) -> Configuration {
        Self::configuration(self.body_fixed)
    }

    /// The configuration of this kind with `body_fixed` as set.
    fn configuration(body_fixed: bool) -> Configuration {
        if K::CORNER {
            Configuration::BodyDriven
        } else if body_fixed {
            Configuration::BodyFixed
        } else {
            Configuration::BodyFree
        }
    }

    fn output(&self, o: Output) -> f64 {
        self.car.output(o, &self.road)
    }

    /// The contacts in force: as set, with the quarter car's static tyre load.
    fn contacts_for(&self, params: &Params) -> Contacts {
        let mut c = self.contacts;
        if !K::CORNER {
            c.static_load = static_tyre_load(params, self.config(), self.g, self.rig_preload);
        }
        c
    }

    /// Takes the discrete outputs from the present state.
    fn latch(&mut self) {
        self.latched = (
            self.car.in_contact(&self.road),
            self.car.stop_side(&self.road),
        );
    }

    fn set_road(&mut self, index: usize, value: f64) -> ModelResult {
        self.road[index] = value;
        Ok(())
    }

    /// Sets one state (an initial value, or a Model Exchange solver's state), or for the corner one
    /// of the body inputs (held in the body states). With the body fixed the body states are
    /// decoupled (zero derivative, no effect on anything else), so a solver may move them; initial
    /// values other than 0 are refused when the car is built.
    fn set_state(&mut self, index: usize, value: f64) -> ModelResult {
        let mut state = *self.car.state();
        state[index] = value;
        self.car.set_state(state);
        Ok(())
    }

    fn derivative(&self, index: usize) -> f64 {
        self.car.derivative(&self.road)[index]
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

/// A Real parameter stored at `$field` (a path from the model), checked against its own rule on
/// set; rules between parameters wait for `update`.
macro_rules! real_parameter {
    ($name:literal, $($field:ident).+, $rule:expr, $unit:literal, $variability:expr, $start:expr, $description:literal) => {
        Variable::real_parameter(
            $name,
            $description,
            $variability,
            $unit,
            $start,
            if $rule == Rule::Positive {
                Lower::Above(0.0)
            } else {
                Lower::AtLeast(0.0)
            },
            |m: &Zener<K>| m.$($field).+,
            |m: &mut Zener<K>, v| {
                check($name, v, $rule).map_err(ModelError::from_display)?;
                m.$($field).+ = v;
                Ok(())
            },
        )
    };
}

/// A fixed or tunable parameter of `Params`, named by its paper symbol, starting at Table 1's value.
macro_rules! parameter {
    ($name:literal, $field:ident, $rule:expr, $unit:literal, $variability:expr, $description:literal) => {
        real_parameter!(
            $name,
            params.$field,
            $rule,
            $unit,
            $variability,
            Params::default().$field,
            $description
        )
    };
}

/// The state names, in fmu-core's state order.
const STATE_NAMES: [&str; 5] = ["hub.z", "hub.v", "mount.z", "body.z", "body.v"];

use DependencyKind::{Constant, Dependent, Discrete, Fixed as FixedFactor};

/// The parameters every dynamic quantity is computed from (through the matrices or the map): the
/// quarter car's, then (after `;`) the corner's, which has no sprung mass.
macro_rules! parameters {
    (quarter_car $(, $extra:expr)*) => {
        parameters!(
            @ $($extra,)* ("m_s", Dependent), ("body_fixed", Dependent), ("g", Dependent),
            ("rig.preload", Dependent)
        )
    };
    (corner $(, $extra:expr)*) => {
        parameters!(@ $($extra,)* ("tyre.static_load", Dependent))
    };
    (@ $($extra:expr),*) => {
        &[
            $($extra,)*
            ("m_u", Dependent), ("k_s", Dependent), ("k_t", Dependent), ("k_tm", Dependent),
            ("c_t", Dependent), ("c_tm", Dependent), ("c_s", Dependent),
            ("damper.use_map", Dependent), ("damper.map", Dependent),
            ("tyre.can_lift", Dependent), ("stop.bump.clearance", Dependent),
            ("stop.bump.k", Dependent), ("stop.rebound.clearance", Dependent),
            ("stop.rebound.k", Dependent),
        ]
    };
}

/// Through the force in the suspension, which follows the damper and the stops: every state (and,
/// for the corner, the body inputs) with a factor that changes only at events (tuned c_s, damper
/// setting, branch of the map, a stop engaging), and the road where the tyre's contact changes the
/// node's load.
macro_rules! through_suspension {
    ($kind:ident $(, $extra:expr)*) => {
        parameters!(
            $kind, $($extra,)*
            ("hub.z", Discrete), ("hub.v", Discrete), ("mount.z", Discrete),
            ("body.z", Discrete), ("body.v", Discrete), ("damper.setting", Dependent)
        )
    };
}

/// The dependency lists of one kind's rows, which name its own parameters.
struct Dependencies {
    /// The hub acceleration: the suspension force and the tyre force from the road.
    hub_acceleration: &'static [(&'static str, DependencyKind)],
    /// Quantities of the node and the body: the suspension force only.
    suspension: &'static [(&'static str, DependencyKind)],
    /// The tyre force: hub and road.
    tyre: &'static [(&'static str, DependencyKind)],
    /// The body's velocity (the quarter car's der(body.z)).
    body_velocity: &'static [(&'static str, DependencyKind)],
    /// Design results: parameters and the damper setting.
    analysis: &'static [(&'static str, DependencyKind)],
    /// The stops' force: the compression.
    stop: &'static [(&'static str, DependencyKind)],
    /// The discrete outputs (contact, stops engaged): every state and input, at events.
    latched: &'static [(&'static str, DependencyKind)],
}

macro_rules! dependencies {
    ($kind:ident) => {
        Dependencies {
            // The tyre's factors change where it leaves the road and lands.
            hub_acceleration: through_suspension!(
                $kind,
                ("road.z", Discrete),
                ("road.v", Discrete)
            ),
            suspension: through_suspension!($kind),
            tyre: parameters!(
                $kind,
                ("hub.z", Discrete),
                ("hub.v", Discrete),
                ("road.z", Discrete),
                ("road.v", Discrete)
            ),
            body_velocity: parameters!($kind, ("body.v", FixedFactor)),
            analysis: parameters!($kind, ("damper.setting", Dependent)),
            stop: parameters!($kind, ("hub.z", Discrete), ("mount.z", Discrete)),
            latched: parameters!(
                $kind,
                ("hub.z", Dependent),
                ("hub.v", Dependent),
                ("mount.z", Dependent),
                ("body.z", Dependent),
                ("body.v", Dependent),
                ("road.z", Dependent),
                ("road.v", Dependent)
            ),
        }
    };
}

const QUARTER_CAR_DEPENDENCIES: Dependencies = dependencies!(quarter_car);
const CORNER_DEPENDENCIES: Dependencies = dependencies!(corner);

/// A computed continuous Real row (output, state derivative or calculated parameter).
macro_rules! computed {
    ($name:expr, $description:expr, $causality:expr, $variability:expr, $unit:literal,
     $get:expr, $depends:expr, $derivative_of:expr) => {
        Variable::computed(
            $name,
            $description,
            $causality,
            $variability,
            $unit,
            $get,
            $depends,
            $derivative_of,
        )
    };
}

/// An output row, read from fmu-core's output vector.
macro_rules! output {
    ($name:literal, $output:ident, $unit:literal, $depends:expr, $description:literal) => {
        computed!(
            $name,
            $description,
            Causality::Output,
            Variability::Continuous,
            $unit,
            |m: &Zener<K>| m.output(Output::$output),
            $depends,
            None
        )
    };
}

/// A continuous state, exposed as an output: it starts at `start` (0, static equilibrium) unless
/// set before initialization ends, and a Model Exchange solver sets it through the same row.
macro_rules! state {
    ($name:literal, $index:path, $unit:literal, $nominal:expr, $description:literal) => {
        Variable::state(
            $name,
            $description,
            $unit,
            0.0,
            $nominal,
            |m: &Zener<K>| m.car.state()[$index],
            |m: &mut Zener<K>, v| m.set_state($index, v),
            // The output is the state itself.
            &[($name, Constant)],
        )
    };
}

/// The time derivative of a state (Model Exchange), in the present branch of the damper map.
macro_rules! derivative {
    ($name:literal, $state:literal, $index:path, $unit:literal, $depends:expr) => {
        computed!(
            $name,
            concat!("Time derivative of ", $state),
            Causality::Local,
            Variability::Continuous,
            $unit,
            |m: &Zener<K>| m.derivative($index),
            $depends,
            Some($state)
        )
    };
}

/// A calculated parameter row, read from the design analysis.
macro_rules! analysis {
    ($name:literal, $field:ident, $unit:literal, $variability:expr, $depends:expr, $description:literal) => {
        // `update` runs before every read, so the analysis is there whenever one is made.
        computed!(
            $name,
            $description,
            Causality::CalculatedParameter,
            $variability,
            $unit,
            |m: &Zener<K>| m.analysis.map_or(f64::NAN, |(_, a)| a.$field),
            $depends,
            None
        )
    };
}

/// A fixed Boolean parameter stored in `$field`, false by default.
macro_rules! flag {
    ($name:literal, $($field:ident).+, $description:literal) => {
        Variable {
            name: $name,
            description: $description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: None,
            value: Value::Boolean {
                start: Some(false),
                get: |m: &Zener<K>| m.$($field).+,
                set: Some(|m: &mut Zener<K>, v| {
                    m.$($field).+ = v;
                    Ok(())
                }),
            },
            depends_on: &[],
            derivative_of: None,
        }
    };
}

/// A discrete Boolean output, read from the latched contact state.
macro_rules! latched {
    ($name:literal, $get:expr, $depends:expr, $description:literal) => {
        Variable {
            name: $name,
            description: $description,
            causality: Causality::Output,
            variability: Variability::Discrete,
            initial: None,
            value: Value::Boolean {
                start: None,
                get: $get,
                set: None,
            },
            depends_on: $depends,
            derivative_of: None,
        }
    };
}

/// The rows the corner does not have: its body is an input, with no mass of its own, and its
/// static tyre load is a parameter, not computed from the quarter car's masses.
const NOT_IN_CORNER: [&str; 12] = [
    "m_s",
    "g",
    "rig.preload",
    "tyre.static_load",
    "body_fixed",
    "body.z",
    "body.v",
    "body.a",
    "der(body.z)",
    "der(body.v)",
    "analysis.f_body",
    "analysis.zeta_body",
];

/// The variable table: the quarter car's, or the corner's (the quarter car's without the rows of
/// [`NOT_IN_CORNER`], and with the body inputs after the road inputs).
fn variables<K: Kind>() -> Vec<Variable<Zener<K>>> {
    let all = quarter_car_rows::<K>();
    if !K::CORNER {
        return all;
    }
    let mut rows: Vec<_> = all
        .into_iter()
        .filter(|v| !NOT_IN_CORNER.contains(&v.name))
        .collect();
    let after_road = rows
        .iter()
        .position(|v| v.name == "road.v")
        .map_or(rows.len(), |i| i + 1);
    rows.splice(
        after_road..after_road,
        [
            real_parameter!("tyre.static_load", contacts.static_load, Rule::Positive, "N", Variability::Fixed, DEFAULT_CORNER_LOAD, "The tyre's load at static equilibrium: the corner's share of the body weight plus the unsprung weight m_u g (with tyre.can_lift, the total tyre load is this plus tyre.force, and never below 0)"),
            Variable::real_input("body.z", "Displacement of the top mount's attachment point on the body, up positive, from static equilibrium; it moves at body.v over each step", "m", 0.0, |m: &Zener<K>| m.car.state()[x::BODY_Z], |m: &mut Zener<K>, v| m.set_state(x::BODY_Z, v)),
            Variable::real_input("body.v", "Velocity of the attachment point, held over each step: the rate of body.z (and, when c_tm > 0, of the top mount's damping)", "m/s", 0.0, |m: &Zener<K>| m.car.state()[x::BODY_V], |m: &mut Zener<K>, v| m.set_state(x::BODY_V, v)),
        ],
    );
    rows
}

fn quarter_car_rows<K: Kind>() -> Vec<Variable<Zener<K>>> {
    use Variability::{Fixed, Tunable};
    let deps = if K::CORNER {
        &CORNER_DEPENDENCIES
    } else {
        &QUARTER_CAR_DEPENDENCIES
    };
    vec![
        parameter!("m_u", m_u, Rule::Positive, "kg", Fixed, "Unsprung (wheel hub) mass"),
        parameter!("m_s", m_s, Rule::Positive, "kg", Fixed, "Sprung (body) mass; unused when body_fixed"),
        parameter!("k_s", k_s, Rule::Positive, "N/m", Fixed, "Suspension spring stiffness (hub to node)"),
        parameter!("k_t", k_t, Rule::Positive, "N/m", Fixed, "Tyre stiffness (road to hub)"),
        parameter!("k_tm", k_tm, Rule::Positive, "N/m", Fixed, "Top mount (series) stiffness (node to body)"),
        parameter!("c_t", c_t, Rule::NonNegative, "N.s/m", Fixed, "Tyre damping (the paper neglects it: 0)"),
        parameter!("c_tm", c_tm, Rule::NonNegative, "N.s/m", Fixed, "Top mount damping (the paper neglects it: 0); c_s + c_tm must be > 0"),
        flag!("body_fixed", body_fixed, "true: the body is held still (the paper's constrained rig, eqs 1-4); false: the full quarter car"),
        parameter!("c_s", c_s, Rule::NonNegative, "N.s/m", Tunable, "Shock absorber damping coefficient of the linear damper (damper.use_map false); tunable between steps"),
        flag!("damper.use_map", use_map, "false: the linear shock absorber c_s (the paper's model); true: the force from damper.map at damper.setting"),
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
            depends_on: &[],
            derivative_of: None,
        },
        Variable {
            name: "damper.setting",
            description: "Damper setting, 0 (softest) to 22 (hardest), with damper.use_map; may change at any communication point",
            causality: Causality::Input,
            variability: Variability::Discrete,
            initial: None,
            value: Value::Integer {
                enumeration: None,
                start: Some(DEFAULT_SETTING),
                min: Some(0),
                max: Some(SETTINGS as i32 - 1),
                get: |m| m.setting,
                set: Some(|m, v| {
                    m.setting = v;
                    Ok(())
                }),
            },
            depends_on: &[],
            derivative_of: None,
        },
        Variable::real_input("road.z", "Road displacement under the tyre, up positive, from static equilibrium", "m", 0.0, |m: &Zener<K>| m.road[0], |m: &mut Zener<K>, v| m.set_road(0, v)),
        Variable::real_input("road.v", "Road vertical velocity (matters only when c_t > 0)", "m/s", 0.0, |m: &Zener<K>| m.road[1], |m: &mut Zener<K>, v| m.set_road(1, v)),
        state!("hub.z", x::HUB_Z, "m", 0.01, "Hub displacement x1, up positive, from static equilibrium (a state: settable before initialization ends)"),
        state!("hub.v", x::HUB_V, "m/s", 0.1, "Hub velocity (a state)"),
        output!("hub.a", HubA, "m/s2", deps.hub_acceleration, "Hub acceleration"),
        state!("body.z", x::BODY_Z, "m", 0.01, "Body displacement (a state; 0 when body_fixed)"),
        state!("body.v", x::BODY_V, "m/s", 0.1, "Body velocity (a state; 0 when body_fixed)"),
        output!("body.a", BodyA, "m/s2", deps.suspension, "Body acceleration (0 when body_fixed)"),
        state!("mount.z", x::MOUNT_Z, "m", 0.01, "Displacement x2 of the node between shock absorber and top mount (a state)"),
        output!("spring.compression", SpringCompression, "m", &[("hub.z", Constant), ("mount.z", Constant)], "Suspension compression hub.z - mount.z"),
        output!("damper.velocity", DamperVelocity, "m/s", deps.suspension, "Shock absorber compression velocity, d/dt of spring.compression"),
        output!("damper.force", DamperForce, "N", deps.suspension, "Shock absorber force c_s * damper.velocity (or from the map), compression positive"),
        output!("mount.force", MountForce, "N", deps.suspension, "Force the top mount puts into the body, up positive"),
        output!("tyre.force", TyreForce, "N", deps.tyre, "Tyre force k_t (road.z - hub.z) + c_t (road.v - hub.v), compression positive"),
        derivative!("der(hub.z)", "hub.z", x::HUB_Z, "m/s", &[("hub.v", Constant)]),
        derivative!("der(hub.v)", "hub.v", x::HUB_V, "m/s2", deps.hub_acceleration),
        derivative!("der(mount.z)", "mount.z", x::MOUNT_Z, "m/s", deps.suspension),
        derivative!("der(body.z)", "body.z", x::BODY_Z, "m/s", deps.body_velocity),
        derivative!("der(body.v)", "body.v", x::BODY_V, "m/s2", deps.suspension),
        analysis!("analysis.c_opt_closed_form", c_opt_closed_form, "N.s/m", Fixed, deps.analysis, "Paper eq 13 (with eq 11 corrected): closed-form optimal c_s"),
        analysis!("analysis.c_opt_modal_closed_form", c_opt_modal_closed_form, "N.s/m", Fixed, deps.analysis, "Closed form of the exact body-fixed modal optimum, (k_s + k_tm) sqrt(w_0 / w_inf^3) (not in the paper)"),
        analysis!("analysis.c_opt_exact", c_opt_exact, "N.s/m", Fixed, deps.analysis, "c_s maximizing the hub-mode damping ratio of the configured model (eigenvalue search)"),
        analysis!("analysis.zeta_hub_max", zeta_hub_max, "1", Fixed, deps.analysis, "Hub-mode damping ratio at analysis.c_opt_exact"),
        analysis!("analysis.f_hub", f_hub, "Hz", Tunable, deps.analysis, "Hub-mode natural frequency at the present c_s"),
        analysis!("analysis.zeta_hub", zeta_hub, "1", Tunable, deps.analysis, "Hub-mode damping ratio at the present c_s"),
        analysis!("analysis.f_body", f_body, "Hz", Tunable, deps.analysis, "Body-mode natural frequency at the present c_s (0 when body_fixed)"),
        analysis!("analysis.zeta_body", zeta_body, "1", Tunable, deps.analysis, "Body-mode damping ratio at the present c_s (0 when body_fixed)"),
        analysis!("analysis.f_crossover", f_crossover, "Hz", Fixed, deps.analysis, "Body-fixed cross-over frequency: all transmissibility curves pass through it"),
        analysis!("analysis.T_crossover", t_crossover, "1", Fixed, deps.analysis, "Body-fixed transmissibility |X1/Y| at the cross-over"),
        analysis!("analysis.T_static", t_static, "1", Fixed, deps.analysis, "Body-fixed transmissibility as the frequency goes to 0"),
        // Rows added with lift-off and the stops come last, so that every earlier value reference
        // stays what it was.
        flag!("tyre.can_lift", contacts.can_lift, "true: the tyre leaves the road where its total load would fall below 0 (then only gravity and the suspension act on the wheel); false: the paper's linear tyre, which also pulls"),
        real_parameter!("g", g, Rule::Positive, "m/s2", Fixed, STANDARD_GRAVITY, "Gravitational acceleration (the static tyre load)"),
        real_parameter!("rig.preload", rig_preload, Rule::NonNegative, "N", Fixed, DEFAULT_RIG_PRELOAD, "The load the rig puts on the suspension with body_fixed (default the body weight m_s g of Table 1): the static tyre load is then m_u g + rig.preload"),
        computed!("tyre.static_load", "The tyre's load at static equilibrium: (m_u + m_s) g, or m_u g + rig.preload with body_fixed", Causality::CalculatedParameter, Fixed, "N", |m: &Zener<K>| m.car.contacts().static_load, &[("m_u", Dependent), ("m_s", Dependent), ("g", Dependent), ("rig.preload", Dependent), ("body_fixed", Dependent)], None),
        real_parameter!("stop.bump.clearance", contacts.bump.clearance, Rule::NonNegative, "m", Fixed, DEFAULT_CLEARANCE, "Compression from static equilibrium (spring.compression) at which the bump stop engages; the default never engages"),
        real_parameter!("stop.bump.k", contacts.bump.stiffness, Rule::NonNegative, "N/m", Fixed, DEFAULT_STOP_STIFFNESS, "Bump stop stiffness, linear once engaged, in parallel with the spring; 0: no bump stop"),
        real_parameter!("stop.rebound.clearance", contacts.rebound.clearance, Rule::NonNegative, "m", Fixed, DEFAULT_CLEARANCE, "Extension from static equilibrium (-spring.compression) at which the rebound stop engages; the default never engages"),
        real_parameter!("stop.rebound.k", contacts.rebound.stiffness, Rule::NonNegative, "N/m", Fixed, DEFAULT_STOP_STIFFNESS, "Rebound stop stiffness, linear once engaged, in parallel with the spring; 0: no rebound stop"),
        computed!("tyre.load", "Total tyre load, tyre.static_load + tyre.force, compression positive: 0 while the wheel is airborne (negative where a tyre that cannot lift pulls)", Causality::Output, Variability::Continuous, "N", |m: &Zener<K>| m.car.tyre_load(&m.road), deps.tyre, None),
        output!("stop.force", StopForce, "N", deps.stop, "Force of the travel stops, compression positive: bump stop positive, rebound stop negative, 0 between them"),
        latched!("tyre.contact", |m: &Zener<K>| m.latched.0, deps.latched, "Whether the tyre is on the road (always, unless tyre.can_lift); changes at events"),
        latched!("stop.bump.engaged", |m: &Zener<K>| m.latched.1 == StopSide::Bump, deps.latched, "Whether the suspension is on its bump stop; changes at events"),
        latched!("stop.rebound.engaged", |m: &Zener<K>| m.latched.1 == StopSide::Rebound, deps.latched, "Whether the suspension is on its rebound stop; changes at events"),
    ]
}

/// What a table row is in fmu-core's matrices as an unknown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unknown {
    /// Row of C and D.
    Output(usize),
    /// Row of A and B.
    Derivative(usize),
}

/// What a table row is in fmu-core's matrices as a known. The corner's body inputs are held in
/// the body states, so they are columns of A and C.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Known {
    /// Column of A and C.
    State(usize),
    /// Column of B and D.
    Input(usize),
}

/// A row's roles as an unknown and as a known.
pub type Roles = (Option<Unknown>, Option<Known>);

/// The output names in fmu-core's output order.
const OUTPUT_NAMES: [&str; fmu_core::model::N_OUTPUTS] = [
    "hub.z",
    "hub.v",
    "hub.a",
    "body.z",
    "body.v",
    "body.a",
    "mount.z",
    "spring.compression",
    "damper.velocity",
    "damper.force",
    "mount.force",
    "tyre.force",
    "stop.force",
];

/// The roles of every row of `K`'s table, by name.
fn find_roles<K: Kind>() -> Vec<Roles> {
    K::info()
        .variables
        .iter()
        .map(|v| {
            // The total tyre load is the dynamic force plus a constant: the same row.
            let name = if v.name == "tyre.load" {
                "tyre.force"
            } else {
                v.name
            };
            let output = OUTPUT_NAMES.iter().position(|&n| n == name);
            let derivative = v
                .derivative_of
                .and_then(|s| STATE_NAMES.iter().position(|&n| n == s));
            let state = STATE_NAMES.iter().position(|&n| n == v.name);
            let input = ["road.z", "road.v"].iter().position(|&n| n == v.name);
            (
                output
                    .map(Unknown::Output)
                    .or(derivative.map(Unknown::Derivative)),
                state.map(Known::State).or(input.map(Known::Input)),
            )
        })
        .collect()
}

/// A kind's `Kind` impl: its facts (the rest of the ModelInfo is common) and its statics.
macro_rules! kind {
    ($kind:ty, corner: $corner:expr, $name:literal, $description:literal, $docs:literal,
     schematic: [$($schematic:literal)?]) => {
        impl Kind for $kind {
            const CORNER: bool = $corner;

            #[inline]
            fn info() -> &'static ModelInfo<Zener<Self>> {
                static INFO: Once<ModelInfo<Zener<$kind>>> = Once::new();
                INFO.get_or_init(|| ModelInfo {
                    model_name: $name,
                    model_identifier: $name,
                    description: $description,
                    author: "zener-fmu contributors",
                    version: env!("CARGO_PKG_VERSION"),
                    default_experiment: Experiment {
                        start_time: 0.0,
                        stop_time: 2.0,
                        step_size: 1e-3,
                        tolerance: None,
                    },
                    variables: variables(),
                    // Lift-off and the stops are the same in both FMUs: one section, after each page.
                    // The schematic is the book's picture (docs/), inline: the page is one file.
                    documentation_html: concat!(
                        $("<figure>\n", include_str!($schematic), "</figure>\n",)?
                        include_str!($docs),
                        include_str!("contacts.html")
                    ),
                    capabilities: Capabilities {
                        event_indicators: SWITCHES,
                        directional_derivatives: true,
                        // The corner's body inputs live in the body states, which the exact
                        // step moves at body.v: fmu-core's steppers have no room for their rates.
                        interpolates_inputs: !$corner,
                        output_derivatives: true,
                        solver_statistics: false,
                    },
                    derived: Default::default(),
                })
            }

            fn roles() -> &'static [Roles] {
                static ROLES: Once<Vec<Roles>> = Once::new();
                ROLES.get_or_init(find_roles::<Self>)
            }
        }
    };
}

kind!(
    QuarterCarKind,
    corner: false,
    "ZenerQuarterCar",
    "Relaxation-type (Zener) quarter car with a top mount in series with the shock absorber (Thite et al.)",
    "quarter_car.html",
    schematic: ["../../../docs/quarter-car.svg"]
);

kind!(
    CornerKind,
    corner: true,
    "ZenerCorner",
    "Zener suspension corner (tyre, hub, spring and shock absorber, top mount) whose body motion is an input, for vehicle co-simulation",
    "corner.html",
    schematic: ["../../../docs/corner.svg"]
);

impl<K: Kind> FmuModel for Zener<K> {
    #[inline]
    fn info() -> &'static ModelInfo<Self> {
        K::info()
    }

    fn instantiate(resources: Option<&Path>) -> ModelResult<Self> {
        let params = Params::default();
        let car = QuarterCar::new(params, Self::configuration(false))
            .map_err(ModelError::from_display)?;
        Ok(Zener {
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
            contacts: Contacts {
                can_lift: false,
                static_load: DEFAULT_CORNER_LOAD,
                bump: DEFAULT_STOP,
                rebound: DEFAULT_STOP,
            },
            g: STANDARD_GRAVITY,
            rig_preload: DEFAULT_RIG_PRELOAD,
            latched: (true, StopSide::Free),
            kind: PhantomData,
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
        let contacts = self.contacts_for(&effective);
        contacts.validate().map_err(ModelError::from_display)?;
        let structure = Structure {
            config,
            map: self.use_map.then(|| self.map_name.clone()),
            map_params: self.use_map.then(|| effective.with_c_s(0.0)),
            contacts,
        };
        let state = *self.car.state();
        if self.built_for.as_ref() != Some(&structure) {
            if self.body_fixed && (state[x::BODY_Z] != 0.0 || state[x::BODY_V] != 0.0) {
                return Err(ModelError(format!(
                    "body.z = {} and body.v = {} are invalid initial values: the body states \
                     must be 0 with body_fixed",
                    state[x::BODY_Z],
                    state[x::BODY_V]
                )));
            }
            // Only before initialization ends (these are fixed); the initial state is kept.
            self.car = QuarterCar::with_contacts(effective, config, map, contacts)
                .map_err(ModelError::from_display)?;
            self.car.set_state(state);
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
        self.latch();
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

    fn do_step(&mut self, _time: f64, step: f64, input_rates: &[f64]) -> ModelResult {
        let slope = road_rates(input_rates);
        if slope == Input::zeros() {
            self.car.step_zoh(step, &self.road)
        } else {
            self.car.step(step, &self.road, &slope)
        }
        .map_err(ModelError::from_display)?;
        self.latched = self.car.last_step_ended();
        Ok(())
    }

    fn event_indicator(&self, i: usize) -> f64 {
        // A law that cannot change (a linear damper, a tyre that cannot lift) gives a constant 1.
        self.car.switch_functions(&self.road)[i]
    }

    fn event_update(&mut self, _time: f64) -> ModelResult<bool> {
        // Every force is continuous across every switch: no state jumps, only the discrete
        // outputs follow.
        self.latch();
        Ok(false)
    }

    fn partial_derivative(&self, unknown: usize, known: usize) -> f64 {
        let j = self.car.jacobian(&self.road);
        match (K::roles()[unknown].0, K::roles()[known].1) {
            (Some(Unknown::Output(o)), Some(Known::State(k))) => j.c[(o, k)],
            (Some(Unknown::Output(o)), Some(Known::Input(k))) => j.d[(o, k)],
            (Some(Unknown::Derivative(i)), Some(Known::State(k))) => j.a[(i, k)],
            (Some(Unknown::Derivative(i)), Some(Known::Input(k))) => j.b[(i, k)],
            _ => f64::NAN,
        }
    }

    fn output_rate(&self, output: usize, input_rates: &[f64]) -> f64 {
        match K::roles()[output].0 {
            Some(Unknown::Output(o)) => {
                self.car.output_rates(&self.road, &road_rates(input_rates))[o]
            }
            _ => f64::NAN,
        }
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
        out.bool(self.contacts.can_lift);
        for stop in [self.contacts.bump, self.contacts.rebound] {
            out.f64(stop.clearance);
            out.f64(stop.stiffness);
        }
        out.f64(self.contacts.static_load);
        out.f64(self.g);
        out.f64(self.rig_preload);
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
        m.contacts.can_lift = r.bool()?;
        for stop in [&mut m.contacts.bump, &mut m.contacts.rebound] {
            stop.clearance = finite(r.f64()?, "stop clearance")?;
            stop.stiffness = finite(r.f64()?, "stop stiffness")?;
        }
        m.contacts.static_load = finite(r.f64()?, "static tyre load")?;
        m.g = finite(r.f64()?, "g")?;
        m.rig_preload = finite(r.f64()?, "rig preload")?;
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
        m.latch();
        Ok(m)
    }
}

/// The road's rates among the continuous inputs' (the road inputs come first in both tables; the
/// corner's body inputs have none, as it does not interpolate).
#[inline]
fn road_rates(input_rates: &[f64]) -> Input {
    Input::from_fn(|i, _| input_rates.get(i).copied().unwrap_or(0.0))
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
