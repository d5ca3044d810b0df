//! The co-simulation master: one VehicleBody and four ZenerCorner instances, a fixed communication
//! step, values exchanged at each communication point (Jacobi: every FMU steps from the same
//! point with inputs held).
//!
//! At each communication point `t`, in this order:
//! 1. the road under each wheel at `t` goes to that corner's `road.z`, `road.v`;
//! 2. the body's `fl.z`, `fl.v` ... `rr.z`, `rr.v` (its state at `t`) go to the corners' `body.z`,
//!    `body.v`;
//! 3. the corners' `mount.force` (which, through the top mount, already sees the body motion just
//!    set) goes to the body's `fl.force` ... `rr.force`;
//! 4. the sample at `t` is recorded (every value consistent at `t`);
//! 5. all five FMUs step from `t` to `t + h`.
//!
//! fmpy's container FMU does the same when its connections are listed body-to-corners first:
//! it sets the container's inputs (the road), transfers each connection in order, then steps
//! every component.
//!
//! [`Exchange::AfterStep`] is the other common scheme, that of fmpy's SSP loop and of libcosim:
//! every output is read once, right after the step, and only then are the inputs set; a corner's
//! `mount.force`, which feeds through from its `body.z` input, then reaches the body computed with
//! the body motion of the previous point, one step late (the two schemes' results differ by a
//! quantity that falls as h^2: docs/ssp.md).

use crate::road::Road;
use fmu_host::{Fmu, Instance, Interface};
use std::path::Path;

/// The corners, in the body's order.
pub const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// Standard gravity, m/s2 (as VehicleBody's static loads use it).
pub const GRAVITY: f64 = 9.806_65;

/// The two FMUs, loaded once per thread.
pub struct Fmus {
    /// VehicleBody.fmu.
    pub body: Fmu,
    /// ZenerCorner.fmu.
    pub corner: Fmu,
}

impl Fmus {
    /// Loads `VehicleBody.fmu` and `ZenerCorner.fmu` from `dir`.
    pub fn load(dir: &Path) -> Result<Fmus, String> {
        let load = |name: &str| {
            Fmu::load(dir.join(format!("{name}.fmu"))).map_err(|e| {
                format!("{e} (build the FMUs: cargo run --release -p cargo-fmu -- build)")
            })
        };
        Ok(Fmus {
            body: load("VehicleBody")?,
            corner: load("ZenerCorner")?,
        })
    }

    /// The shipped damper map inside ZenerCorner.fmu's resources.
    pub fn damper_map(&self) -> Result<fmu_core::damper::DamperMap, String> {
        let path = self.corner.dir().join("resources/damper_map.csv");
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        fmu_core::damper::DamperMap::parse(&text, &path.display().to_string())
            .map_err(|e| e.to_string())
    }
}

/// One recorded quantity per column, a row per communication point.
pub const COLUMNS: [&str; 29] = [
    "time",
    "fl.road.z",
    "fl.road.v",
    "fr.road.z",
    "fr.road.v",
    "rl.road.z",
    "rl.road.v",
    "rr.road.z",
    "rr.road.v",
    "heave.z",
    "pitch.angle",
    "roll.angle",
    "seat.a",
    "fl.hub.z",
    "fl.tyre.force",
    "fl.spring.compression",
    "fl.mount.force",
    "fr.hub.z",
    "fr.tyre.force",
    "fr.spring.compression",
    "fr.mount.force",
    "rl.hub.z",
    "rl.tyre.force",
    "rl.spring.compression",
    "rl.mount.force",
    "rr.hub.z",
    "rr.tyre.force",
    "rr.spring.compression",
    "rr.mount.force",
];

/// What a run recorded.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Rows of [`COLUMNS`].
    pub rows: Vec<[f64; COLUMNS.len()]>,
    /// The static tyre load of each corner (body share plus unsprung weight), N.
    pub static_tyre_loads: [f64; 4],
    /// The bump and rebound stops' clearances, m, when the corners have them.
    pub stops: Option<(f64, f64)>,
    /// The variant's parameters as the FMUs had them, `body.NAME` and `corner.NAME`.
    pub parameters: Vec<(String, f64)>,
}

impl Series {
    /// One column by name, from row `from` on.
    pub fn column(&self, name: &str, from: usize) -> Vec<f64> {
        let i = COLUMNS
            .iter()
            .position(|&c| c == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().skip(from).map(|r| r[i]).collect()
    }

    /// The series as CSV.
    pub fn to_csv(&self) -> String {
        let mut out = COLUMNS.join(",");
        out.push('\n');
        for r in &self.rows {
            let line: Vec<String> = r.iter().map(|v| format!("{v:.17e}")).collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }
}

/// When the outputs are read, relative to the inputs being set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Exchange {
    /// The order of the module's documentation: a corner's `mount.force` is read after its body
    /// inputs at the same point are set.
    #[default]
    InOrder,
    /// Every output read before any input is set (SSP importers such as fmpy's and libcosim).
    AfterStep,
}

/// The run's settings.
#[derive(Clone, Copy, Debug)]
pub struct RunSpec {
    /// Damper setting 0..=22 (all four corners, with the shipped damper map).
    pub setting: i32,
    /// Communication step, s.
    pub step: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Tyre lift-off and the travel stops of [`BUMP_STOP`], [`REBOUND_STOP`] and [`STOP_STIFFNESS`] (false: the paper's
    /// linear tyre, which also pulls, and no stops).
    pub contacts: bool,
    /// The exchange scheme.
    pub exchange: Exchange,
}

/// The corners' bump stop clearance, m: engaged by the softest settings' largest strokes on the
/// study's road (their peak travel is 70 to 95 mm), not by the hard ones'.
pub const BUMP_STOP: f64 = 0.07;
/// The corners' rebound stop clearance, m.
pub const REBOUND_STOP: f64 = 0.08;
/// The stops' stiffness, N/m: ten times the corner's k_s, a rubber bump stop's order.
pub const STOP_STIFFNESS: f64 = 3e5;
/// Quantities recorded per corner (the columns after the body's): whether a wheel is airborne and
/// a stop engaged follows from them (an airborne tyre's dynamic force is exactly minus its static
/// load; a stop engages beyond its clearance), so they need no columns of their own.
pub const RECORDED: usize = 4;

/// Parameter values the FMUs get instead of their start values: a vehicle variant (a load, a
/// stiffer tyre), set in initialization mode before the master's own settings.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Vehicle {
    /// VehicleBody parameters by name (`mass`, `cg_to_front` ...).
    pub body: Vec<(String, f64)>,
    /// ZenerCorner parameters by name, the same for all four corners (`m_u`, `k_t` ...).
    pub corner: Vec<(String, f64)>,
}

/// The corner parameters the master sets itself (the damper setting, the contacts, the static
/// load from the body), which a variant cannot override.
pub const MASTER_SET: [&str; 8] = [
    "damper.use_map",
    "damper.setting",
    "tyre.can_lift",
    "tyre.static_load",
    "stop.bump.clearance",
    "stop.rebound.clearance",
    "stop.bump.k",
    "stop.rebound.k",
];

impl Vehicle {
    /// Adds `body.NAME=VALUE` or `corner.NAME=VALUE`.
    pub fn set(&mut self, assignment: &str) -> Result<(), String> {
        let rule = "must be body.NAME=VALUE or corner.NAME=VALUE, VALUE a finite number";
        let (name, value) = assignment
            .split_once('=')
            .ok_or(format!("--set {assignment}: {rule}"))?;
        let value = value
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or(format!("--set {assignment}: {rule}"))?;
        let list = match name.trim().split_once('.') {
            Some(("body", n)) => (&mut self.body, n),
            Some(("corner", n)) => (&mut self.corner, n),
            _ => return Err(format!("--set {assignment}: {rule}")),
        };
        list.0.retain(|(n, _)| n != list.1);
        list.0.push((list.1.to_string(), value));
        Ok(())
    }

    /// Refuses a name that is not a Real parameter of its FMU, or that the master sets.
    pub fn check(&self, fmus: &Fmus) -> Result<(), String> {
        let lists = [
            ("body", &fmus.body, &self.body),
            ("corner", &fmus.corner, &self.corner),
        ];
        for (prefix, fmu, list) in lists {
            for (name, _) in list.iter() {
                let v = check(fmu.variable(name), &format!("{prefix}.{name}"))?;
                let real = matches!(v.kind, model_description::VariableKind::Real(_));
                if v.causality() != model_description::Causality::Parameter || !real {
                    return Err(format!(
                        "{prefix}.{name}: not a Real parameter of {} (a variant sets Real parameters only)",
                        fmu.description().model_name
                    ));
                }
                if prefix == "corner" && MASTER_SET.contains(&name.as_str()) {
                    return Err(format!(
                        "{prefix}.{name}: set by the master (the damper setting, the contacts and the static load are the study's)"
                    ));
                }
            }
        }
        Ok(())
    }

    /// The body's and the corners' values of the variant's parameters, as the FMUs report them
    /// after initialization, `body.NAME` and `corner.NAME`.
    fn read_back(&self, body: &Instance, corner: &Instance) -> Result<Vec<(String, f64)>, String> {
        let mut out = Vec::new();
        for (prefix, instance, list) in
            [("body", body, &self.body), ("corner", corner, &self.corner)]
        {
            for (name, _) in list {
                out.push((
                    format!("{prefix}.{name}"),
                    check(instance.real(name), name)?,
                ));
            }
        }
        Ok(out)
    }
}

/// Sets a variant's parameters (in initialization mode).
fn set_all(instance: &Instance, list: &[(String, f64)], what: &str) -> Result<(), String> {
    let pairs: Vec<(&str, f64)> = list.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    check(instance.set_real(&pairs), what)
}

/// `result` with the failing call's context (the FMU's log lines are in the error).
fn check<T>(result: Result<T, fmu_host::Error>, what: &str) -> Result<T, String> {
    result.map_err(|e| format!("{what}: {e}"))
}

fn instantiate<'a>(fmu: &'a Fmu, name: &str) -> Result<Instance<'a>, String> {
    check(fmu.instantiate(name, Interface::CoSimulation), name)
}

/// A body instance with the variant's parameters, initialized (its parameters and static loads
/// can be read).
pub fn vehicle_body<'a>(
    fmus: &'a Fmus,
    vehicle: &Vehicle,
    stop: Option<f64>,
) -> Result<Instance<'a>, String> {
    let body = instantiate(&fmus.body, "body")?;
    check(body.setup_experiment(None, 0.0, stop), "body setup")?;
    check(body.enter_initialization_mode(), "body init")?;
    set_all(&body, &vehicle.body, "the variant's body parameters")?;
    check(body.exit_initialization_mode(), "body init")?;
    Ok(body)
}

/// The variant's wheelbase.
pub fn wheelbase(fmus: &Fmus, vehicle: &Vehicle) -> Result<f64, String> {
    let body = vehicle_body(fmus, vehicle, None)?;
    let lengths = check(body.get_real(&["cg_to_front", "cg_to_rear"]), "wheelbase")?;
    Ok(lengths[0] + lengths[1])
}

/// Runs `vehicle` over `road`; `progress` is called every 1000 steps with the steps done since.
pub fn run(
    fmus: &Fmus,
    road: &Road,
    spec: RunSpec,
    vehicle: &Vehicle,
    mut progress: impl FnMut(u64),
) -> Result<Series, String> {
    let stop = spec.duration;
    let body = vehicle_body(fmus, vehicle, Some(stop))?;
    let corners = CORNERS
        .iter()
        .map(|c| instantiate(&fmus.corner, c))
        .collect::<Result<Vec<_>, _>>()?;
    let refs = |fmu: &Fmu, names: &[String]| -> Result<Vec<u32>, String> {
        names
            .iter()
            .map(|n| check(fmu.value_reference(n), "value reference"))
            .collect()
    };
    let names = |suffixes: &[&str]| -> Vec<String> {
        CORNERS
            .iter()
            .flat_map(|c| suffixes.iter().map(move |s| format!("{c}.{s}")))
            .collect()
    };
    // The static tyre load of each corner: its share of the body weight plus the unsprung weight.
    let mut static_loads = [0.0; 4];
    check(
        body.get_real_refs(
            &refs(&fmus.body, &names(&["static_load"]))?,
            &mut static_loads,
        ),
        "static loads",
    )?;
    let mut static_tyre_loads = [0.0; 4];
    for (i, c) in corners.iter().enumerate() {
        check(c.setup_experiment(None, 0.0, Some(stop)), "corner setup")?;
        check(c.enter_initialization_mode(), "corner init")?;
        set_all(c, &vehicle.corner, "the variant's corner parameters")?;
        check(c.set_boolean(&[("damper.use_map", true)]), "damper.use_map")?;
        check(
            c.set_integer(&[("damper.setting", spec.setting)]),
            "damper.setting",
        )?;
        static_tyre_loads[i] = static_loads[i] + check(c.real("m_u"), "m_u")? * GRAVITY;
        if spec.contacts {
            check(c.set_boolean(&[("tyre.can_lift", true)]), "tyre.can_lift")?;
            check(
                c.set_real(&[
                    ("tyre.static_load", static_tyre_loads[i]),
                    ("stop.bump.clearance", BUMP_STOP),
                    ("stop.rebound.clearance", REBOUND_STOP),
                    ("stop.bump.k", STOP_STIFFNESS),
                    ("stop.rebound.k", STOP_STIFFNESS),
                ]),
                "contacts",
            )?;
        }
        check(c.exit_initialization_mode(), "corner init")?;
    }
    let body_motion = refs(&fmus.body, &names(&["z", "v"]))?;
    let body_forces = refs(&fmus.body, &names(&["force"]))?;
    let body_record = refs(
        &fmus.body,
        &["heave.z", "pitch.angle", "roll.angle", "seat.a"].map(String::from),
    )?;
    let corner_road = refs(&fmus.corner, &["road.z", "road.v"].map(String::from))?;
    let corner_body = refs(&fmus.corner, &["body.z", "body.v"].map(String::from))?;
    let corner_force = refs(&fmus.corner, &["mount.force".to_string()])?;
    let corner_record = refs(
        &fmus.corner,
        &["hub.z", "tyre.force", "spring.compression", "mount.force"].map(String::from),
    )?;

    let steps = (spec.duration / spec.step).round() as u64;
    let mut series = Series {
        rows: Vec::with_capacity(steps as usize + 1),
        static_tyre_loads,
        stops: spec.contacts.then_some((BUMP_STOP, REBOUND_STOP)),
        parameters: vehicle.read_back(&body, &corners[0])?,
    };
    let mut motion = [0.0; 8];
    let mut forces = [0.0; 4];
    let read_forces = |forces: &mut [f64; 4]| -> Result<(), String> {
        for (i, c) in corners.iter().enumerate() {
            check(
                c.get_real_refs(&corner_force, &mut forces[i..i + 1]),
                "mount.force",
            )?;
        }
        Ok(())
    };
    for k in 0..=steps {
        let t = k as f64 * spec.step;
        let mut row = [0.0; COLUMNS.len()];
        row[0] = t;
        // (After-step exchange: the forces as the step left them, before any input changes.)
        if spec.exchange == Exchange::AfterStep {
            read_forces(&mut forces)?;
        }
        // 1. The road.
        for (i, (z, v)) in road.inputs(t).into_iter().enumerate() {
            check(corners[i].set_real_refs(&corner_road, &[z, v]), "road")?;
            row[1 + 2 * i] = z;
            row[2 + 2 * i] = v;
        }
        // 2. Body motion to the corners.
        check(body.get_real_refs(&body_motion, &mut motion), "body motion")?;
        for (i, c) in corners.iter().enumerate() {
            check(
                c.set_real_refs(&corner_body, &motion[2 * i..2 * i + 2]),
                "body.z",
            )?;
        }
        // 3. Corner forces to the body.
        if spec.exchange == Exchange::InOrder {
            read_forces(&mut forces)?;
        }
        check(body.set_real_refs(&body_forces, &forces), "forces")?;
        // 4. The sample at t.
        check(body.get_real_refs(&body_record, &mut row[9..13]), "body")?;
        for (i, c) in corners.iter().enumerate() {
            let at = 13 + RECORDED * i;
            check(
                c.get_real_refs(&corner_record, &mut row[at..at + RECORDED]),
                "corner",
            )?;
        }
        series.rows.push(row);
        if k == steps {
            break;
        }
        // 5. Step everything from t.
        check(body.do_step(t, spec.step), "body step")?;
        for c in &corners {
            check(c.do_step(t, spec.step), "corner step")?;
        }
        if (k + 1) % 1000 == 0 {
            progress(1000);
        }
    }
    progress(steps % 1000);
    for c in &corners {
        check(c.terminate(), "corner terminate")?;
    }
    check(body.terminate(), "body terminate")?;
    Ok(series)
}
