//! A full-vehicle ride study built from FMUs: four ZenerCorner FMUs under a VehicleBody FMU, driven
//! over ISO 8608 random roads by a small fixed-step co-simulation master, and judged as the field
//! judges ride: ISO 2631-1 frequency-weighted vertical acceleration at the seat (comfort), dynamic
//! tyre load over static load (road holding), and suspension travel.
//!
//! - [`road`]: ISO 8608 profiles, reproducible from a seed;
//! - [`comfort`]: the ISO 2631-1 Wk weighting and the weighted RMS;
//! - [`master`]: the co-simulation of body and corners;
//! - [`study`]: the sweep over damper settings and its Pareto front.

pub mod comfort;
pub mod master;
/// The road generator lives in fmu-core, beside the physics, so that the IsoRoad FMU steps the
/// very code this study uses.
pub use fmu_core::road;
pub mod study;

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Largest absolute value.
pub fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}
