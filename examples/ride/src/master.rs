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
//! quantity that falls as h^2: README, "The full vehicle in SSP tools").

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

/// `result` with the failing call's context (the FMU's log lines are in the error).
fn check<T>(result: Result<T, fmu_host::Error>, what: &str) -> Result<T, String> {
    result.map_err(|e| format!("{what}: {e}"))
}

fn instantiate<'a>(fmu: &'a Fmu, name: &str) -> Result<Instance<'a>, String> {
    check(fmu.instantiate(name, Interface::CoSimulation), name)
}

/// A body instance with its default parameters, initialized (its parameters and static loads can
/// be read).
pub fn default_body(fmus: &Fmus) -> Result<Instance<'_>, String> {
    let body = instantiate(&fmus.body, "defaults")?;
    check(body.initialize(0.0, None), "body init")?;
    Ok(body)
}

/// The body's wheelbase (its default geometry).
pub fn wheelbase(fmus: &Fmus) -> Result<f64, String> {
    let body = default_body(fmus)?;
    let lengths = check(body.get_real(&["cg_to_front", "cg_to_rear"]), "wheelbase")?;
    Ok(lengths[0] + lengths[1])
}

/// Runs the vehicle over `road`; `progress` is called every 1000 steps with the steps done since.
pub fn run(
    fmus: &Fmus,
    road: &Road,
    spec: RunSpec,
    mut progress: impl FnMut(u64),
) -> Result<Series, String> {
    let body = instantiate(&fmus.body, "body")?;
    let corners = CORNERS
        .iter()
        .map(|c| instantiate(&fmus.corner, c))
        .collect::<Result<Vec<_>, _>>()?;
    let stop = spec.duration;
    check(body.initialize(0.0, Some(stop)), "body init")?;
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
