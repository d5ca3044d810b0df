//! The adjustable shock absorber: one bilinear force curve per setting, read from a CSV map.
//!
//! Damper velocity `v` is the compression velocity (hub up relative to the node), force compression
//! positive. For `0 <= v <= v_comp_knee` the force is `c_comp_low v`; above the knee
//! `c_comp_low v_comp_knee + c_comp_high (v - v_comp_knee)`. Rebound (`v < 0`) mirrors it with the
//! `c_reb_*` coefficients and `v_reb_knee`. Each of the four pieces is affine, `F = c v + f0`.

use std::fmt;

/// Number of settings, 0 (softest) to 22 (hardest), as on the paper's adjustable damper.
pub const SETTINGS: usize = 23;

/// The header a map file must start with.
pub const HEADER: &str =
    "setting,c_comp_low,v_comp_knee,c_comp_high,c_reb_low,v_reb_knee,c_reb_high";

/// The force curve of one setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Curve {
    /// Compression coefficient below the knee, N.s/m.
    pub c_comp_low: f64,
    /// Compression knee velocity, m/s (> 0).
    pub v_comp_knee: f64,
    /// Compression coefficient above the knee, N.s/m.
    pub c_comp_high: f64,
    /// Rebound coefficient below the knee, N.s/m.
    pub c_reb_low: f64,
    /// Rebound knee velocity, m/s (> 0, as a speed).
    pub v_reb_knee: f64,
    /// Rebound coefficient above the knee, N.s/m.
    pub c_reb_high: f64,
}

/// One affine piece of a curve: `F = slope v + offset` for `v` in `[low, high]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Damping coefficient of the piece, N.s/m.
    pub slope: f64,
    /// Force at zero velocity of the piece's line, N.
    pub offset: f64,
    /// Lowest velocity of the piece, m/s.
    pub low: f64,
    /// Highest velocity of the piece, m/s.
    pub high: f64,
}

/// The names of a curve's six values, in the order of the map's columns.
pub const COLUMNS: [&str; 6] = [
    "c_comp_low",
    "v_comp_knee",
    "c_comp_high",
    "c_reb_low",
    "v_reb_knee",
    "c_reb_high",
];

impl Curve {
    /// The curve of six values in the order of [`COLUMNS`] (not checked).
    pub fn from_values(v: [f64; 6]) -> Self {
        Curve {
            c_comp_low: v[0],
            v_comp_knee: v[1],
            c_comp_high: v[2],
            c_reb_low: v[3],
            v_reb_knee: v[4],
            c_reb_high: v[5],
        }
    }

    /// The six values in the order of [`COLUMNS`].
    pub fn values(&self) -> [f64; 6] {
        [
            self.c_comp_low,
            self.v_comp_knee,
            self.c_comp_high,
            self.c_reb_low,
            self.v_reb_knee,
            self.c_reb_high,
        ]
    }

    /// A linear damper: both directions and both speeds `c`.
    pub fn linear(c: f64) -> Self {
        Curve {
            c_comp_low: c,
            v_comp_knee: 1.0,
            c_comp_high: c,
            c_reb_low: c,
            v_reb_knee: 1.0,
            c_reb_high: c,
        }
    }

    /// The four pieces, from high-speed rebound to high-speed compression.
    pub fn pieces(&self) -> [Piece; 4] {
        let (ck, rk) = (self.v_comp_knee, self.v_reb_knee);
        [
            Piece {
                slope: self.c_reb_high,
                offset: -(self.c_reb_low - self.c_reb_high) * rk,
                low: f64::NEG_INFINITY,
                high: -rk,
            },
            Piece {
                slope: self.c_reb_low,
                offset: 0.0,
                low: -rk,
                high: 0.0,
            },
            Piece {
                slope: self.c_comp_low,
                offset: 0.0,
                low: 0.0,
                high: ck,
            },
            Piece {
                slope: self.c_comp_high,
                offset: (self.c_comp_low - self.c_comp_high) * ck,
                low: ck,
                high: f64::INFINITY,
            },
        ]
    }

    /// Index into [`Curve::pieces`] of the piece holding `v` (a knee belongs to the low-speed piece).
    pub fn piece_of(&self, v: f64) -> usize {
        if v < -self.v_reb_knee {
            0
        } else if v < 0.0 {
            1
        } else if v <= self.v_comp_knee {
            2
        } else {
            3
        }
    }

    /// The force at damper velocity `v`, N.
    pub fn force(&self, v: f64) -> f64 {
        let p = self.pieces()[self.piece_of(v)];
        p.slope * v + p.offset
    }

    /// The low-speed coefficient, mean of compression and rebound, N.s/m.
    pub fn low_speed_mean(&self) -> f64 {
        0.5 * (self.c_comp_low + self.c_reb_low)
    }
}

/// What is wrong with a map file, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct MapError {
    /// The file (as named by the user).
    pub file: String,
    /// 1-based line, 0 when the problem is the file as a whole.
    pub line: usize,
    /// The problem.
    pub problem: String,
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "damper map {}: {}", self.file, self.problem)
        } else {
            write!(
                f,
                "damper map {}, line {}: {}",
                self.file, self.line, self.problem
            )
        }
    }
}

impl std::error::Error for MapError {}

/// What is wrong with one value of a curve, if anything: every value must be finite and > 0.
fn value_problem(name: &str, x: f64) -> Option<String> {
    (!(x.is_finite() && x > 0.0)).then(|| format!("{name} = {x} must be finite and > 0"))
}

/// The curves of every setting.
#[derive(Clone, Debug, PartialEq)]
pub struct DamperMap {
    curves: [Curve; SETTINGS],
}

impl DamperMap {
    /// The same curve for every setting.
    pub fn uniform(c: Curve) -> Self {
        DamperMap {
            curves: [c; SETTINGS],
        }
    }

    /// The curve of `setting` (0..=22); `None` outside.
    pub fn curve(&self, setting: usize) -> Option<&Curve> {
        self.curves.get(setting)
    }

    /// Every curve, by setting.
    pub fn curves(&self) -> &[Curve; SETTINGS] {
        &self.curves
    }

    /// A map from curves already in memory (a serialized state), checked like a file.
    pub fn from_curves(curves: [Curve; SETTINGS], source: &str) -> Result<DamperMap, MapError> {
        for (s, c) in curves.iter().enumerate() {
            let bad = COLUMNS
                .iter()
                .zip(c.values())
                .find_map(|(name, x)| value_problem(name, x));
            if let Some(problem) = bad {
                return Err(MapError {
                    file: source.to_string(),
                    line: 0,
                    problem: format!("setting {s}: {problem}"),
                });
            }
        }
        Ok(DamperMap { curves })
    }

    /// Parses a map file: the [`HEADER`], then one row per setting 0..=22 in any order. Blank lines
    /// and lines starting with `#` are ignored. Coefficients must be finite and > 0 (a zero slope
    /// would leave the massless node without damping in that piece), knees finite and > 0.
    pub fn parse(text: &str, file: &str) -> Result<DamperMap, MapError> {
        let err = |line: usize, problem: String| MapError {
            file: file.to_string(),
            line,
            problem,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        match lines.next() {
            Some((_, h)) if h.replace(' ', "") == HEADER => {}
            Some((n, h)) => return Err(err(n, format!("header is '{h}', expected '{HEADER}'"))),
            None => return Err(err(0, "the file is empty".into())),
        }
        let n_fields = COLUMNS.len() + 1;
        let mut seen: [Option<(usize, Curve)>; SETTINGS] = [None; SETTINGS];
        for (n, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != n_fields {
                return Err(err(
                    n,
                    format!("{} fields, expected {n_fields}", fields.len()),
                ));
            }
            let setting: usize = fields[0]
                .parse()
                .ok()
                .filter(|s| *s < SETTINGS)
                .ok_or_else(|| {
                    err(
                        n,
                        format!("setting '{}' is not an integer from 0 to 22", fields[0]),
                    )
                })?;
            let mut v = [0.0; 6];
            for (i, slot) in v.iter_mut().enumerate() {
                let (name, text) = (COLUMNS[i], fields[i + 1]);
                let x: f64 = text
                    .parse()
                    .map_err(|_| err(n, format!("{name} '{text}' is not a number")))?;
                if let Some(problem) = value_problem(name, x) {
                    return Err(err(n, problem));
                }
                *slot = x;
            }
            let curve = Curve::from_values(v);
            if let Some((first, _)) = seen[setting] {
                return Err(err(
                    n,
                    format!("setting {setting} appears again (first on line {first})"),
                ));
            }
            seen[setting] = Some((n, curve));
        }
        let mut curves = [Curve::linear(1.0); SETTINGS];
        for (s, entry) in seen.iter().enumerate() {
            match entry {
                Some((_, c)) => curves[s] = *c,
                None => return Err(err(0, format!("setting {s} is missing"))),
            }
        }
        Ok(DamperMap { curves })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(s: usize) -> String {
        format!(
            "{s},{},0.1,{},{},0.12,{}",
            500.0 + 100.0 * s as f64,
            200.0,
            800.0,
            300.0
        )
    }

    fn good() -> String {
        let rows: Vec<String> = (0..SETTINGS).rev().map(row).collect();
        format!("# comment\n{HEADER}\n\n{}\n", rows.join("\n"))
    }

    #[test]
    fn curve_pieces_are_continuous_and_monotone() {
        let c = Curve {
            c_comp_low: 2000.0,
            v_comp_knee: 0.1,
            c_comp_high: 600.0,
            c_reb_low: 3000.0,
            v_reb_knee: 0.15,
            c_reb_high: 900.0,
        };
        assert_eq!(c.force(0.05), 100.0);
        assert!((c.force(0.3) - (200.0 + 600.0 * 0.2)).abs() < 1e-9);
        assert!((c.force(-0.3) + (450.0 + 900.0 * 0.15)).abs() < 1e-9);
        for knee in [-0.15, 0.0, 0.1] {
            let (a, b) = (c.force(knee - 1e-12), c.force(knee + 1e-12));
            assert!((a - b).abs() < 1e-8, "continuous at {knee}");
        }
        let mut last = f64::NEG_INFINITY;
        for i in -1000..=1000 {
            let f = c.force(i as f64 * 1e-3);
            assert!(f > last);
            last = f;
        }
        let at = [
            (-0.3, 0),
            (-0.15, 1),
            (-0.01, 1),
            (0.0, 2),
            (0.1, 2),
            (0.2, 3),
        ];
        for (v, piece) in at {
            assert_eq!(c.piece_of(v), piece, "v = {v}");
            let p = c.pieces()[piece];
            assert!(p.low <= v && v <= p.high);
        }
        assert_eq!(c.low_speed_mean(), 2500.0);
    }

    #[test]
    fn parses_a_good_map_in_any_order() {
        let m = DamperMap::parse(&good(), "m.csv").unwrap();
        assert_eq!(m.curve(3).unwrap().c_comp_low, 800.0);
        assert_eq!(m.curve(22).unwrap().c_comp_low, 2700.0);
        assert!(m.curve(23).is_none());
    }

    #[test]
    fn every_bad_map_names_the_file_the_line_and_the_problem() {
        let g = good();
        let lines: Vec<&str> = g.lines().collect();
        let with = |i: usize, replacement: &str| {
            let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            l[i] = replacement.to_string();
            l.join("\n")
        };
        // Line 4 of the file holds setting 22 (line 1 comment, 2 header, 3 blank).
        let cases = [
            (String::new(), 0, "empty"),
            (with(1, "setting,c_low"), 2, "header is 'setting,c_low'"),
            (with(3, "22,1,0.1,1,1,0.1"), 4, "6 fields, expected 7"),
            (with(3, "x,1,0.1,1,1,0.1,1"), 4, "setting 'x'"),
            (with(3, "23,1,0.1,1,1,0.1,1"), 4, "setting '23'"),
            (
                with(3, "22,-5,0.1,1,1,0.1,1"),
                4,
                "c_comp_low = -5 must be finite and > 0",
            ),
            (with(3, "22,1,0,1,1,0.1,1"), 4, "v_comp_knee = 0"),
            (with(3, "22,1,0.1,1,1,-0.1,1"), 4, "v_reb_knee = -0.1"),
            (with(3, "22,1,0.1,inf,1,0.1,1"), 4, "c_comp_high = inf"),
            (with(3, "22,1,0.1,NaN,1,0.1,1"), 4, "c_comp_high = NaN"),
            (
                with(3, "22,1,0.1,abc,1,0.1,1"),
                4,
                "c_comp_high 'abc' is not a number",
            ),
            (
                with(3, "21,1,0.1,1,1,0.1,1"),
                5,
                "setting 21 appears again (first on line 4)",
            ),
            (with(25, "# no setting 0"), 0, "setting 0 is missing"),
        ];
        for (text, line, fragment) in cases {
            let e = DamperMap::parse(&text, "bad.csv").unwrap_err();
            assert_eq!(e.line, line, "{e}");
            assert_eq!(e.file, "bad.csv");
            assert!(e.to_string().contains(fragment), "{e} lacks '{fragment}'");
            assert!(e.to_string().starts_with("damper map bad.csv"), "{e}");
        }
    }
}
