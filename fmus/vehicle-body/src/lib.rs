//! VehicleBody.fmu: a rigid body in heave, pitch and roll with four attachment points, for
//! full-vehicle co-simulation with four ZenerCorner FMUs. Its physics is physics.rs; this file
//! only says which variable is which.

pub mod physics;

use fmu_export::bytes::{Reader, Writer};
use fmu_export::{
    Capabilities, Causality, DependencyKind, Experiment, FmuModel, Lower, ModelError, ModelInfo,
    ModelResult, Once, Variability, Variable,
};
use physics::{BodyParams, Corners, RigidBody};
use std::path::Path;

/// The model behind the FMU: parameters as set, the corner forces as held, and the body.
#[derive(Clone, Debug)]
pub struct VehicleBody {
    /// Parameters as set by the host; checked as a whole in `update`.
    params: BodyParams,
    /// Forces the corners put into the body, up positive, N.
    forces: Corners,
    /// The body, rebuilt from `params` in `update` (keeping its state).
    body: RigidBody,
}

impl VehicleBody {
    fn accelerations(&self) -> physics::Coordinates {
        self.body.acceleration(&self.forces)
    }

    fn seat_acceleration(&self) -> f64 {
        let p = &self.params;
        self.body
            .point_acceleration(p.seat_x, p.seat_y, &self.forces)
    }

    /// Sets coordinate `i` (0 heave, 1 pitch, 2 roll) of the position or, with `rate`, the velocity.
    fn set_coordinate(&mut self, i: usize, rate: bool, v: f64) -> ModelResult {
        if rate {
            self.body.velocity[i] = v;
        } else {
            self.body.position[i] = v;
        }
        Ok(())
    }

    fn validate(p: &BodyParams) -> ModelResult {
        let positive = [
            ("mass", p.mass),
            ("pitch_inertia", p.pitch_inertia),
            ("roll_inertia", p.roll_inertia),
            ("cg_to_front", p.cg_to_front),
            ("cg_to_rear", p.cg_to_rear),
            ("track_front", p.track_front),
            ("track_rear", p.track_rear),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError(format!(
                    "{name} = {v} is invalid: must be finite and > 0"
                )));
            }
        }
        for (name, v) in [("seat.x", p.seat_x), ("seat.y", p.seat_y)] {
            if !v.is_finite() {
                return Err(ModelError(format!(
                    "{name} = {v} is invalid: must be finite"
                )));
            }
        }
        Ok(())
    }
}

type M = VehicleBody;

/// A fixed Real parameter of the body.
macro_rules! parameter {
    ($name:literal, $field:ident, $unit:literal, $min:expr, $description:literal) => {
        Variable::real_parameter(
            $name,
            $description,
            Variability::Fixed,
            $unit,
            BodyParams::default().$field,
            $min,
            |m: &M| m.params.$field,
            |m: &mut M, v| {
                m.params.$field = v;
                Ok(())
            },
        )
    };
}

/// A corner force input.
macro_rules! force {
    ($name:literal, $i:expr, $description:literal) => {
        Variable::real_input(
            $name,
            $description,
            "N",
            0.0,
            |m: &M| m.forces[$i],
            |m: &mut M, v| {
                m.forces[$i] = v;
                Ok(())
            },
        )
    };
}

/// A state (position or velocity of heave, pitch or roll), exposed as an output.
macro_rules! state {
    ($name:literal, $i:expr, $rate:expr, $unit:literal, $nominal:expr, $description:literal) => {
        Variable::state(
            $name,
            $description,
            $unit,
            0.0,
            $nominal,
            |m: &M| {
                if $rate {
                    m.body.velocity[$i]
                } else {
                    m.body.position[$i]
                }
            },
            |m: &mut M, v| m.set_coordinate($i, $rate, v),
            &[($name, Constant)],
        )
    };
}

/// A computed continuous Real: an output, or (with `derivative_of`) a state derivative.
macro_rules! computed {
    ($name:expr, $causality:expr, $variability:expr, $unit:literal, $get:expr, $depends:expr, $derivative_of:expr, $description:expr) => {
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

/// A corner's static load, a calculated parameter.
macro_rules! static_load {
    ($name:literal, $i:expr) => {
        computed!(
            $name,
            Causality::CalculatedParameter,
            Variability::Fixed,
            "N",
            |m: &M| m.params.static_corner_loads()[$i],
            GEOMETRY,
            None,
            "Static vertical load the body puts on this corner (weight shared by the axle distances)"
        )
    };
}

/// A state derivative (Model Exchange).
macro_rules! derivative {
    ($name:literal, $state:literal, $unit:literal, $get:expr, $depends:expr) => {
        computed!(
            $name,
            Causality::Local,
            Variability::Continuous,
            $unit,
            $get,
            $depends,
            Some($state),
            concat!("Time derivative of ", $state)
        )
    };
}

use DependencyKind::{Constant, Dependent, Fixed};

/// The parameters every motion depends on.
const GEOMETRY: &[(&str, DependencyKind)] = &[
    ("mass", Dependent),
    ("pitch_inertia", Dependent),
    ("roll_inertia", Dependent),
    ("cg_to_front", Dependent),
    ("cg_to_rear", Dependent),
    ("track_front", Dependent),
    ("track_rear", Dependent),
];

/// Accelerations: the four forces, with fixed factors.
const ACCELERATION: &[(&str, DependencyKind)] = &[
    ("fl.force", Fixed),
    ("fr.force", Fixed),
    ("rl.force", Fixed),
    ("rr.force", Fixed),
    ("mass", Dependent),
    ("pitch_inertia", Dependent),
    ("roll_inertia", Dependent),
    ("cg_to_front", Dependent),
    ("cg_to_rear", Dependent),
    ("track_front", Dependent),
    ("track_rear", Dependent),
    ("seat.x", Dependent),
    ("seat.y", Dependent),
];

/// A corner's displacement: heave, pitch and roll.
const CORNER_DISPLACEMENT: &[(&str, DependencyKind)] = &[
    ("heave.z", Fixed),
    ("pitch.angle", Fixed),
    ("roll.angle", Fixed),
    ("cg_to_front", Dependent),
    ("cg_to_rear", Dependent),
    ("track_front", Dependent),
    ("track_rear", Dependent),
];

/// A corner's velocity: the rates.
const CORNER_VELOCITY: &[(&str, DependencyKind)] = &[
    ("heave.v", Fixed),
    ("pitch.rate", Fixed),
    ("roll.rate", Fixed),
    ("cg_to_front", Dependent),
    ("cg_to_rear", Dependent),
    ("track_front", Dependent),
    ("track_rear", Dependent),
];

/// The corner motion outputs: displacement and velocity of one attachment point.
macro_rules! corner_motion {
    ($z:literal, $v:literal, $i:expr) => {
        [
            computed!(
                $z,
                Causality::Output,
                Variability::Continuous,
                "m",
                |m: &M| m.body.corner_displacements()[$i],
                CORNER_DISPLACEMENT,
                None,
                "Vertical displacement of this attachment point, up positive (to the corner's body.z)"
            ),
            computed!(
                $v,
                Causality::Output,
                Variability::Continuous,
                "m/s",
                |m: &M| m.body.corner_velocities()[$i],
                CORNER_VELOCITY,
                None,
                "Vertical velocity of this attachment point (to the corner's body.v)"
            ),
        ]
    };
}

#[rustfmt::skip]
fn variables() -> Vec<Variable<M>> {
    use Causality::Output;
    let mut v = vec![
        parameter!("mass", mass, "kg", Lower::Above(0.0), "Body (sprung) mass"),
        parameter!("pitch_inertia", pitch_inertia, "kg.m2", Lower::Above(0.0), "Moment of inertia about the pitch (y) axis through the centre of gravity"),
        parameter!("roll_inertia", roll_inertia, "kg.m2", Lower::Above(0.0), "Moment of inertia about the roll (x) axis through the centre of gravity"),
        parameter!("cg_to_front", cg_to_front, "m", Lower::Above(0.0), "Centre of gravity forward to the front axle"),
        parameter!("cg_to_rear", cg_to_rear, "m", Lower::Above(0.0), "Centre of gravity back to the rear axle"),
        parameter!("track_front", track_front, "m", Lower::Above(0.0), "Front track: distance between the front attachment points"),
        parameter!("track_rear", track_rear, "m", Lower::Above(0.0), "Rear track"),
        parameter!("seat.x", seat_x, "m", Lower::Unbounded, "Seat point, forward of the centre of gravity"),
        parameter!("seat.y", seat_y, "m", Lower::Unbounded, "Seat point, left of the centre of gravity"),
        force!("fl.force", 0, "Force the front left corner puts into the body, up positive (the corner's mount.force)"),
        force!("fr.force", 1, "Force the front right corner puts into the body, up positive"),
        force!("rl.force", 2, "Force the rear left corner puts into the body, up positive"),
        force!("rr.force", 3, "Force the rear right corner puts into the body, up positive"),
        state!("heave.z", 0, false, "m", 0.01, "Heave: vertical displacement of the centre of gravity, up positive, from static equilibrium (a state)"),
        state!("heave.v", 0, true, "m/s", 0.1, "Heave velocity (a state)"),
        state!("pitch.angle", 1, false, "rad", 0.01, "Pitch angle, positive nose down (a state)"),
        state!("pitch.rate", 1, true, "rad/s", 0.1, "Pitch rate (a state)"),
        state!("roll.angle", 2, false, "rad", 0.01, "Roll angle, positive left side up (a state)"),
        state!("roll.rate", 2, true, "rad/s", 0.1, "Roll rate (a state)"),
        computed!("heave.a", Output, Variability::Continuous, "m/s2", |m: &M| m.accelerations()[0], ACCELERATION, None, "Heave acceleration"),
        computed!("pitch.acceleration", Output, Variability::Continuous, "rad/s2", |m: &M| m.accelerations()[1], ACCELERATION, None, "Pitch angular acceleration"),
        computed!("roll.acceleration", Output, Variability::Continuous, "rad/s2", |m: &M| m.accelerations()[2], ACCELERATION, None, "Roll angular acceleration"),
        computed!("seat.a", Output, Variability::Continuous, "m/s2", M::seat_acceleration, ACCELERATION, None, "Vertical acceleration at the seat point (seat.x, seat.y): the input to the ISO 2631-1 comfort measure"),
    ];
    v.extend(corner_motion!("fl.z", "fl.v", 0));
    v.extend(corner_motion!("fr.z", "fr.v", 1));
    v.extend(corner_motion!("rl.z", "rl.v", 2));
    v.extend(corner_motion!("rr.z", "rr.v", 3));
    v.extend([
        static_load!("fl.static_load", 0),
        static_load!("fr.static_load", 1),
        static_load!("rl.static_load", 2),
        static_load!("rr.static_load", 3),
    ]);
    v.extend([
        derivative!("der(heave.z)", "heave.z", "m/s", |m: &M| m.body.velocity[0], &[("heave.v", Constant)]),
        derivative!("der(heave.v)", "heave.v", "m/s2", |m: &M| m.accelerations()[0], ACCELERATION),
        derivative!("der(pitch.angle)", "pitch.angle", "rad/s", |m: &M| m.body.velocity[1], &[("pitch.rate", Constant)]),
        derivative!("der(pitch.rate)", "pitch.rate", "rad/s2", |m: &M| m.accelerations()[1], ACCELERATION),
        derivative!("der(roll.angle)", "roll.angle", "rad/s", |m: &M| m.body.velocity[2], &[("roll.rate", Constant)]),
        derivative!("der(roll.rate)", "roll.rate", "rad/s2", |m: &M| m.accelerations()[2], ACCELERATION),
    ]);
    v
}

impl FmuModel for VehicleBody {
    fn info() -> &'static ModelInfo<Self> {
        static INFO: Once<ModelInfo<VehicleBody>> = Once::new();
        INFO.get_or_init(|| ModelInfo {
            model_name: "VehicleBody",
            model_identifier: "VehicleBody",
            description: "Rigid vehicle body in heave, pitch and roll, driven by the vertical forces of four suspension corners",
            author: "zener-fmu contributors",
            version: env!("CARGO_PKG_VERSION"),
            default_experiment: Experiment {
                start_time: 0.0,
                stop_time: 10.0,
                step_size: 1e-3,
                tolerance: None,
            },
            variables: variables(),
            documentation_html: include_str!("documentation.html"),
            capabilities: Capabilities {
                event_indicators: 0,
                directional_derivatives: false,
                interpolates_inputs: false,
                output_derivatives: false,
                solver_statistics: false,
            },
            derived: Default::default(),
        })
    }

    // The body reads no file: instantiation need not look the host's resources folder up.
    const READS_RESOURCES: bool = false;

    fn instantiate(_resources: Option<&Path>) -> ModelResult<Self> {
        let params = BodyParams::default();
        Ok(VehicleBody {
            params,
            forces: Corners::zeros(),
            body: RigidBody::new(params),
        })
    }

    fn update(&mut self) -> ModelResult {
        if *self.body.params() != self.params {
            M::validate(&self.params)?;
            let (position, velocity) = (self.body.position, self.body.velocity);
            self.body = RigidBody::new(self.params);
            self.body.position = position;
            self.body.velocity = velocity;
        }
        Ok(())
    }

    fn do_step(&mut self, _time: f64, h: f64, _input_rates: &[f64]) -> ModelResult {
        let before = self.body;
        self.body.step(h, &self.forces);
        let all = self.body.position.iter().chain(self.body.velocity.iter());
        if all.copied().all(f64::is_finite) {
            Ok(())
        } else {
            self.body = before;
            Err(ModelError(format!(
                "a step of {h} s under forces {:?} N does not give a finite state (it was kept)",
                self.forces.as_slice()
            )))
        }
    }

    fn save(&self, out: &mut Writer) {
        let params = self.params.to_array();
        let state = self.body.position.iter().chain(self.body.velocity.iter());
        for &v in params.iter().chain(self.forces.iter()).chain(state) {
            out.f64(v);
        }
    }

    fn restore(r: &mut Reader<'_>, resources: Option<&Path>) -> ModelResult<Self> {
        let mut m = Self::instantiate(resources)?;
        let mut values = [0.0; 9 + 4 + 6];
        for v in values.iter_mut() {
            *v = r.f64()?;
        }
        if let Some(bad) = values[9..].iter().find(|v| !v.is_finite()) {
            return Err(ModelError(format!(
                "serialized state: value {bad} is not finite"
            )));
        }
        m.params = BodyParams::from_array(std::array::from_fn(|i| values[i]));
        m.forces = Corners::from_column_slice(&values[9..13]);
        m.update()?;
        m.body.position = physics::Coordinates::from_column_slice(&values[13..16]);
        m.body.velocity = physics::Coordinates::from_column_slice(&values[16..19]);
        Ok(m)
    }
}

fmu_export::export_fmu!(VehicleBody);
