//! ISO 8608 random road profiles. The displacement PSD of a class is
//! `Gd(n) = Gd(n0) (n / n0)^-2` with `n0 = 0.1` cycles/m and `Gd(n0)` the class's geometric mean;
//! a track is the sum of cosines at the frequencies `k / L` of its (periodic) length `L`, with the
//! amplitudes `sqrt(2 Gd(n) dn)` of the PSD and phases drawn uniformly from a seeded ChaCha8
//! generator, summed by one inverse FFT.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// The reference spatial frequency n0, cycles/m.
pub const N0: f64 = 0.1;

/// The grid of the ride study's road profiles, m: at 20 m/s one point per 0.25 ms step, and 70
/// points to the shortest wavelength the ISO band keeps (1 / 2.83 m).
pub const STUDY_DX: f64 = 0.005;

/// The spatial-frequency band over which ISO 8608 classifies roads, cycles/m.
pub const ISO_BAND: (f64, f64) = (0.011, 2.83);

/// An ISO 8608 road class.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadClass {
    /// Very good.
    A,
    /// Good.
    B,
    /// Average.
    C,
    /// Poor.
    D,
}

impl RoadClass {
    /// `Gd(n0)`, the geometric mean of the class, m^3 (m^2 per cycle/m).
    pub fn gd_n0(self) -> f64 {
        match self {
            RoadClass::A => 16e-6,
            RoadClass::B => 64e-6,
            RoadClass::C => 256e-6,
            RoadClass::D => 1024e-6,
        }
    }

    /// The class's bounds on `Gd(n0)`: a factor 2 either side of its geometric mean.
    pub fn gd_n0_bounds(self) -> (f64, f64) {
        (self.gd_n0() / 2.0, self.gd_n0() * 2.0)
    }

    /// The class of a letter A to D.
    pub fn parse(s: &str) -> Option<RoadClass> {
        match s {
            "A" | "a" => Some(RoadClass::A),
            "B" | "b" => Some(RoadClass::B),
            "C" | "c" => Some(RoadClass::C),
            "D" | "d" => Some(RoadClass::D),
            _ => None,
        }
    }

    /// The displacement PSD `Gd(n)` (one-sided), m^3.
    pub fn psd(self, n: f64) -> f64 {
        psd(self.gd_n0(), n)
    }
}

/// The ISO 8608 displacement PSD `Gd(n) = Gd(n0) (n / n0)^-2` of a road of roughness `gd_n0`
/// (`Gd(n0)`, m^3) at the spatial frequency `n` (cycles/m), m^3.
pub fn psd(gd_n0: f64, n: f64) -> f64 {
    gd_n0 * (n / N0).powi(-2)
}

/// One wheel track: displacement and slope on a uniform grid, periodic in its length.
#[derive(Clone, Debug)]
pub struct Track {
    dx: f64,
    z: Vec<f64>,
    slope: Vec<f64>,
}

impl Track {
    /// A track of at least `length` m on a grid of `dx` m (rounded up to a power-of-two number of
    /// points), with the class's PSD over `band` (cycles/m), from `seed` and `stream` (left and
    /// right tracks are different streams of one seed, so independent).
    pub fn generate(
        class: RoadClass,
        length: f64,
        dx: f64,
        band: (f64, f64),
        seed: u64,
        stream: u64,
    ) -> Track {
        Track::with_roughness(class.gd_n0(), length, dx, band, seed, stream)
    }

    /// [`Track::generate`] for any roughness `gd_n0` (`Gd(n0)`, m^3), between the classes too.
    pub fn with_roughness(
        gd_n0: f64,
        length: f64,
        dx: f64,
        band: (f64, f64),
        seed: u64,
        stream: u64,
    ) -> Track {
        let n = ((length / dx).ceil() as usize).max(2).next_power_of_two();
        let dn = 1.0 / (n as f64 * dx);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        let mut z = vec![Complex64::new(0.0, 0.0); n];
        let mut slope = z.clone();
        for k in 1..n / 2 {
            // Every phase is drawn, in or out of the band, so the band does not shift the stream.
            let phase = 2.0 * PI * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let freq = k as f64 * dn;
            if freq < band.0 || freq > band.1 {
                continue;
            }
            let half = (2.0 * psd(gd_n0, freq) * dn).sqrt() / 2.0;
            let c = Complex64::from_polar(half, phase);
            let d = c * Complex64::new(0.0, 2.0 * PI * freq);
            z[k] = c;
            z[n - k] = c.conj();
            slope[k] = d;
            slope[n - k] = d.conj();
        }
        let ifft = FftPlanner::new().plan_fft_inverse(n);
        ifft.process(&mut z);
        ifft.process(&mut slope);
        Track {
            dx,
            z: z.iter().map(|c| c.re).collect(),
            slope: slope.iter().map(|c| c.re).collect(),
        }
    }

    /// The grid spacing, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// The displacements on the grid, m.
    pub fn displacements(&self) -> &[f64] {
        &self.z
    }

    /// Displacement (m) and slope (m/m) at `x` m, interpolated linearly between grid points.
    pub fn at(&self, x: f64) -> (f64, f64) {
        let n = self.z.len();
        let s = x / self.dx;
        let i = s.floor();
        let w = s - i;
        let i0 = (i as i64).rem_euclid(n as i64) as usize;
        let i1 = (i0 + 1) % n;
        let lerp = |v: &[f64]| v[i0] * (1.0 - w) + v[i1] * w;
        (lerp(&self.z), lerp(&self.slope))
    }
}

/// The road under a car: two independent tracks; the rear wheels follow the front ones on the
/// same track, `wheelbase / speed` later.
#[derive(Clone, Debug)]
pub struct Road {
    /// Left and right tracks.
    pub tracks: [Track; 2],
    /// Driving speed, m/s.
    pub speed: f64,
    /// Wheelbase, m.
    pub wheelbase: f64,
}

impl Road {
    /// A road of `class` long enough for `duration` s at `speed`, on a grid of `dx` m.
    pub fn generate(
        class: RoadClass,
        speed: f64,
        wheelbase: f64,
        duration: f64,
        dx: f64,
        seed: u64,
    ) -> Road {
        Road::with_roughness(class.gd_n0(), speed, wheelbase, duration, dx, seed)
    }

    /// [`Road::generate`] for any roughness `gd_n0` (`Gd(n0)`, m^3).
    pub fn with_roughness(
        gd_n0: f64,
        speed: f64,
        wheelbase: f64,
        duration: f64,
        dx: f64,
        seed: u64,
    ) -> Road {
        let length = speed * duration + wheelbase;
        let track = |stream| Track::with_roughness(gd_n0, length, dx, ISO_BAND, seed, stream);
        Road {
            tracks: [track(0), track(1)],
            speed,
            wheelbase,
        }
    }

    /// Displacement and vertical velocity under each wheel at `t` s, in the order front left,
    /// front right, rear left, rear right. The front wheels start `wheelbase` m into the road.
    pub fn inputs(&self, t: f64) -> [(f64, f64); 4] {
        let front = self.speed * t + self.wheelbase;
        let rear = self.speed * t;
        let at = |track: usize, x: f64| {
            let (z, slope) = self.tracks[track].at(x);
            (z, slope * self.speed)
        };
        [at(0, front), at(1, front), at(0, rear), at(1, rear)]
    }
}
