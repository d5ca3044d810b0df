//! IsoRoad.fmu: the road under a car's four wheels, an ISO 8608 random profile per track (left and
//! right) from a seed, the rear wheels following the front ones a wheelbase later. The profile is
//! fmu-core's `road` module, the one the ride study (examples/ride) drives its master with, so the
//! FMU gives the study's road to the bit. Written with `#[derive(FmuModel)]`: its outputs are a
//! function of time alone (no states).

use fmu_core::road::{Road, STUDY_DX};
use fmu_export::derive::{Continuous, OwnStepper};
use fmu_export::{export_fmu, FmuModel, ModelError, ModelResult};
use serde::{Deserialize, Serialize};

/// An ISO 8608 random road under the four wheels of a car driving at constant speed: displacement
/// and vertical velocity at front left, front right, rear left and rear right. Periodic in its
/// length, speed * duration + wheelbase.
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(stop_time = 60.0, step_size = 0.00025, stepper = own)]
pub struct IsoRoad {
    /// Simulation time
    #[variable(causality = independent, unit = "s")]
    time: f64,
    /// Roughness Gd(n0), the displacement PSD at n0 = 0.1 cycles/m: ISO 8608 class A 16e-6, B 64e-6, C 256e-6, D 1024e-6 (geometric means; the class bounds are half and twice these)
    #[variable(causality = parameter, variability = fixed, unit = "m3", min = 0.0, min_exclusive)]
    roughness: f64,
    /// Driving speed
    #[variable(causality = parameter, variability = fixed, unit = "m/s", min = 0.0, min_exclusive)]
    speed: f64,
    /// Wheelbase: the rear wheels see the front wheels' track this far later
    #[variable(causality = parameter, variability = fixed, unit = "m", min = 0.0)]
    wheelbase: f64,
    /// Driving time the road is generated for: the road repeats after speed * duration + wheelbase
    #[variable(causality = parameter, variability = fixed, unit = "s", min = 0.0, min_exclusive)]
    duration: f64,
    /// Grid of the profile, linearly interpolated between points
    #[variable(causality = parameter, variability = fixed, unit = "m", min = 0.0, min_exclusive)]
    dx: f64,
    /// Seed of the random phases (the left and right tracks are two streams of it)
    #[variable(causality = parameter, variability = fixed, min = 0)]
    seed: i32,
    /// Road displacement under the front left wheel, up positive
    #[variable(causality = output, unit = "m", name = "fl.z", depends_on = "")]
    fl_z: f64,
    /// Road vertical velocity under the front left wheel
    #[variable(causality = output, unit = "m/s", name = "fl.v", depends_on = "")]
    fl_v: f64,
    /// Road displacement under the front right wheel, up positive
    #[variable(causality = output, unit = "m", name = "fr.z", depends_on = "")]
    fr_z: f64,
    /// Road vertical velocity under the front right wheel
    #[variable(causality = output, unit = "m/s", name = "fr.v", depends_on = "")]
    fr_v: f64,
    /// Road displacement under the rear left wheel, up positive
    #[variable(causality = output, unit = "m", name = "rl.z", depends_on = "")]
    rl_z: f64,
    /// Road vertical velocity under the rear left wheel
    #[variable(causality = output, unit = "m/s", name = "rl.v", depends_on = "")]
    rl_v: f64,
    /// Road displacement under the rear right wheel, up positive
    #[variable(causality = output, unit = "m", name = "rr.z", depends_on = "")]
    rr_z: f64,
    /// Road vertical velocity under the rear right wheel
    #[variable(causality = output, unit = "m/s", name = "rr.v", depends_on = "")]
    rr_v: f64,
    /// The profile of the present parameters, made when an output is first needed after they
    /// changed; not part of an FMU state (it follows from the parameters).
    #[serde(skip)]
    road: Option<(Key, Road)>,
}

/// The parameters a profile is made from, compared bit for bit.
type Key = [u64; 6];

impl IsoRoad {
    fn key(&self) -> Key {
        [
            self.roughness.to_bits(),
            self.speed.to_bits(),
            self.wheelbase.to_bits(),
            self.duration.to_bits(),
            self.dx.to_bits(),
            self.seed as u64,
        ]
    }

    /// The points of the profile these parameters make, each track.
    fn points(&self) -> f64 {
        ((self.speed * self.duration + self.wheelbase) / self.dx).ceil()
    }
}

/// The most points a track may have: 2^24 (two tracks of two 16 M-point arrays, about 1 GiB while
/// they are summed), so that a slip of a digit in `dx` or `duration` is an error, not an
/// exhausted host.
const MAX_POINTS: f64 = (1u64 << 24) as f64;

impl Default for IsoRoad {
    fn default() -> Self {
        IsoRoad {
            time: 0.0,
            roughness: fmu_core::road::RoadClass::C.gd_n0(),
            speed: 20.0,
            // VehicleBody's default cg_to_front + cg_to_rear.
            wheelbase: 2.7,
            duration: 60.0,
            dx: STUDY_DX,
            seed: 2026,
            fl_z: 0.0,
            fl_v: 0.0,
            fr_z: 0.0,
            fr_v: 0.0,
            rl_z: 0.0,
            rl_v: 0.0,
            rr_z: 0.0,
            rr_v: 0.0,
            road: None,
        }
    }
}

impl Continuous for IsoRoad {
    fn derivatives(&self, _der: &mut [f64]) {}

    fn check(&self) -> ModelResult {
        let points = self.points();
        if !points.is_finite() || points > MAX_POINTS {
            return Err(ModelError(format!(
                "speed * duration + wheelbase = {} m on a grid of dx = {} m is {points} points: \
                 must be at most {MAX_POINTS} (2^24); raise dx or shorten duration",
                self.speed * self.duration + self.wheelbase,
                self.dx
            )));
        }
        Ok(())
    }

    fn outputs(&mut self) {
        let key = self.key();
        if self.road.as_ref().is_none_or(|(k, _)| *k != key) {
            if !self.points().is_finite() || self.points() > MAX_POINTS {
                // check() refuses these parameters at the end of initialization.
                return;
            }
            let road = Road::with_roughness(
                self.roughness,
                self.speed,
                self.wheelbase,
                self.duration,
                self.dx,
                self.seed as u64,
            );
            self.road = Some((key, road));
        }
        let Some((_, road)) = &self.road else { return };
        let [fl, fr, rl, rr] = road.inputs(self.time);
        (self.fl_z, self.fl_v) = fl;
        (self.fr_z, self.fr_v) = fr;
        (self.rl_z, self.rl_v) = rl;
        (self.rr_z, self.rr_v) = rr;
    }
}

/// Nothing to integrate: the exporter moves the time to the step's end and the outputs follow it.
impl OwnStepper for IsoRoad {
    fn step(&mut self, _time: f64, _step: f64, _input_rates: &[f64]) -> ModelResult {
        Ok(())
    }
}

export_fmu!(IsoRoad);
