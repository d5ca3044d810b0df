//! The units an exporter of this project declares: each unit's name and its exponents of the SI
//! base units kg, m, s and rad (FMI's BaseUnit, whose other exponents are zero here). Kept with
//! the FMI vocabulary so that `#[derive(FmuModel)]` checks a field's unit against the same table
//! the exporter declares from, when it expands.

/// Whether `unit` is one of [`SI_UNITS`], spelled exactly as there.
pub fn is_known_unit(unit: &str) -> bool {
    SI_UNITS.iter().any(|u| u.0 == unit)
}

/// The units this exporter declares, with their SI base-unit exponents (kg, m, s, rad).
pub const SI_UNITS: &[(&str, [i32; 4])] = &[
    ("1", [0, 0, 0, 0]),
    ("kg", [1, 0, 0, 0]),
    ("m", [0, 1, 0, 0]),
    ("s", [0, 0, 1, 0]),
    ("rad", [0, 0, 0, 1]),
    ("Hz", [0, 0, -1, 0]),
    ("1/s", [0, 0, -1, 0]),
    ("rad/s", [0, 0, -1, 1]),
    ("rad/s2", [0, 0, -2, 1]),
    ("m/s", [0, 1, -1, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("N", [1, 1, -2, 0]),
    ("N/m", [1, 0, -2, 0]),
    ("N.s/m", [1, 0, -1, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("kg.m2", [1, 2, 0, 0]),
    // A road's roughness, the displacement PSD Gd(n0) of ISO 8608 (m2 per cycle/m).
    ("m3", [0, 3, 0, 0]),
    ("J", [1, 2, -2, 0]),
    ("W", [1, 2, -3, 0]),
];

/// The names of [`SI_UNITS`], in the table's order, joined by ", " (for messages that say what is
/// accepted).
pub fn known_units() -> String {
    SI_UNITS.iter().map(|u| u.0).collect::<Vec<_>>().join(", ")
}
