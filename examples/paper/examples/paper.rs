//! Reproduces the paper's design results for Table 1: prints every quantity and writes the plots of
//! Figs 2(a), 4(a), 5(a) and 6 as PNG files.
//!
//! `cargo run --release -p paper --example paper [output folder]` (default `target/paper`).

use fmu_core::frequency::*;
use fmu_core::modal::{exact_optimum, hub_damping_ratio, modes};
use fmu_core::{Configuration, DesignAnalysis, Params};
use std::error::Error;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use paper::{line_chart, log_space, Series};

/// Stiffness ratios k_tm / k_t of Figs 4(a) and 5(a).
const FIG_RATIOS: [f64; 4] = [0.5, 1.0, 1.25, 2.0];

fn print_params(p: &Params) {
    println!("Table 1 (tyre and top-mount damping neglected, as in the paper's model):");
    for (name, value, _) in p.rules() {
        println!("  {name:<5} = {value}");
    }
}

fn print_closed_forms(p: &Params) {
    let w_n = natural_frequency_at_optimum(p);
    println!("\nClosed forms of the constrained (body-fixed) model:");
    println!(
        "  eq 10  k_sub                      = {:.1} N/m",
        k_sub_4(p).powf(0.25)
    );
    println!(
        "  eq 11  k_eff at the optimum       = {:.1} N/m (corrected; see docs/physics.md)",
        effective_stiffness_at_optimum(p)
    );
    println!(
        "  eq 12  w_n                        = {w_n:.3} rad/s = {:.3} Hz",
        w_n / (2.0 * PI)
    );
    println!(
        "  eq 13  c_s,opt                    = {:.1} N.s/m",
        optimal_damping_closed_form(p)
    );
    // Eq 11 literally as printed, with k_sub^(1/2)/(k_t + k_tm)^(1/4) for c_s^2 w^2: shown to size
    // the misprint, not used anywhere.
    let printed = k_sub_4(p).powf(0.125) / (p.k_t + p.k_tm).powf(0.25);
    let k = p.k_tm + p.k_s;
    let k_printed = p.k_t + (p.k_tm * p.k_s * k + p.k_tm * printed) / (k * k + printed);
    println!(
        "  eq 11 as printed would give k_eff = {k_printed:.1} N/m and eq 13 c_s,opt = {:.1} N.s/m",
        optimal_damping_at(p, (k_printed / p.m_u).sqrt())
    );
    println!(
        "  modal closed form (not in paper)  = {:.1} N.s/m (exact body-fixed optimum)",
        optimal_damping_modal_closed_form(p)
    );
    println!(
        "  eqs 6-8 at w_n, c_s = {:.0}: c_eff = {:.1} N.s/m, k_eff = {:.1} N/m, zeta = {:.4}",
        p.c_s,
        effective_damping(p, w_n),
        effective_stiffness(p, w_n),
        effective_damping_ratio(p, w_n)
    );
    let x = cross_over(p);
    println!(
        "  cross-over                        = {:.3} Hz, |X1/Y| = {:.4}",
        x.frequency_hz, x.transmissibility
    );
    println!(
        "  low-frequency transmissibility    = {:.5}",
        static_transmissibility(p)
    );
}

fn print_modes(p: &Params) -> Result<(), Box<dyn Error>> {
    for config in [Configuration::BodyFixed, Configuration::BodyFree] {
        let m = modes(p, config);
        let a = DesignAnalysis::new(p, config)?;
        let (soft, locked) = hub_frequency_limits(p, config);
        println!("\n{config:?}, c_s = {} N.s/m:", p.c_s);
        for (name, mode) in [("hub", m.hub), ("body", m.body)] {
            if let Some(mode) = mode {
                println!(
                    "  {name:<4} mode: f_n = {:.3} Hz, f_d = {:.3} Hz, zeta = {:.4}",
                    mode.natural_frequency_hz, mode.damped_frequency_hz, mode.damping_ratio
                );
            }
        }
        println!("  hub frequency limits: {soft:.3} Hz (c_s -> 0), {locked:.3} Hz (c_s -> inf)");
        println!(
            "  exact optimum: c_s = {:.1} N.s/m, zeta_hub = {:.4}",
            a.c_opt_exact, a.zeta_hub_max
        );
    }
    Ok(())
}

fn print_comparison(p: &Params) -> Result<(), Box<dyn Error>> {
    println!("\nOptimal c_s: eq 13 against the exact eigenvalue optimum (N.s/m)");
    println!("(f_eq9: the frequency at which eq 9 gives the exact body-fixed optimum; eq 12's w_n is f_n)");
    println!(
        "  {:>6} {:>9} {:>11} {:>8} {:>10} {:>8} {:>8} {:>8}",
        "ratio", "eq 13", "exact,fixed", "dev %", "exact,free", "dev %", "f_n Hz", "f_eq9 Hz"
    );
    for ratio in [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0] {
        let q = p.with_stiffness_ratio(ratio);
        let cf = optimal_damping_closed_form(&q);
        let fixed = exact_optimum(&q, Configuration::BodyFixed)?.c_s;
        let free = exact_optimum(&q, Configuration::BodyFree)?.c_s;
        // Eq 9 is c = k_sub^2 / ((k_tm + k_t) w): solve it for w at the exact optimum.
        let f_eq9 = k_sub_4(&q).sqrt() / ((q.k_tm + q.k_t) * fixed) / (2.0 * PI);
        println!(
            "  {ratio:>6.2} {cf:>9.1} {fixed:>11.1} {:>+8.2} {free:>10.1} {:>+8.2} {:>8.2} {f_eq9:>8.2}",
            100.0 * (cf / fixed - 1.0),
            100.0 * (cf / free - 1.0),
            natural_frequency_at_optimum(&q) / (2.0 * PI)
        );
    }
    Ok(())
}

fn plots(p: &Params, dir: &Path) -> Result<(), Box<dyn Error>> {
    std::fs::create_dir_all(dir)?;
    println!("\nPlots in {}:", dir.display());
    let freqs: Vec<f64> = (0..=980).map(|i| 1.0 + 0.05 * i as f64).collect();
    let fig2: Vec<Series> = [500.0, 1000.0, 2000.0, 3000.0, 5000.0, 10e3, 20e3]
        .iter()
        .map(|&c| {
            let q = p.with_c_s(c);
            let pts = freqs
                .iter()
                .map(|&f| (f, transmissibility_eq5(&q, 2.0 * PI * f).norm()))
                .collect();
            (format!("c_s = {c} N.s/m"), pts)
        })
        .collect();
    line_chart(
        &dir.join("fig2a_transmissibility.png"),
        "Fig 2(a): body-fixed transmissibility |X1/Y|",
        ("frequency (Hz)", "|X1/Y|"),
        false,
        &fig2,
    )?;

    let c_values = log_space(100.0, 1e5, 400);
    let per_ratio = |value: &dyn Fn(&Params, f64) -> f64| -> Vec<Series> {
        FIG_RATIOS
            .iter()
            .map(|&r| {
                let q = p.with_stiffness_ratio(r);
                let pts = c_values.iter().map(|&c| (c, value(&q, c))).collect();
                (format!("k_tm/k_t = {r}"), pts)
            })
            .collect()
    };
    let hub_frequency = |q: &Params, c: f64| {
        modes(&q.with_c_s(c), Configuration::BodyFixed)
            .hub
            .map_or(0.0, |m| m.natural_frequency_hz)
    };
    line_chart(
        &dir.join("fig4a_hub_frequency.png"),
        "Fig 4(a): hub natural frequency, body fixed",
        ("c_s (N.s/m)", "f_hub (Hz)"),
        true,
        &per_ratio(&hub_frequency),
    )?;
    let hub_zeta = |q: &Params, c: f64| hub_damping_ratio(q, Configuration::BodyFixed, c);
    line_chart(
        &dir.join("fig5a_hub_damping.png"),
        "Fig 5(a): hub damping ratio, body fixed",
        ("c_s (N.s/m)", "zeta_hub"),
        true,
        &per_ratio(&hub_zeta),
    )?;

    let ratios: Vec<f64> = (0..=75).map(|i| 0.25 + 0.05 * i as f64).collect();
    let optimum = |config: Configuration| -> Result<Vec<(f64, f64)>, Box<dyn Error>> {
        ratios
            .iter()
            .map(|&r| Ok((r, exact_optimum(&p.with_stiffness_ratio(r), config)?.c_s)))
            .collect()
    };
    let fig6 = vec![
        (
            "eq 13".to_string(),
            ratios
                .iter()
                .map(|&r| (r, optimal_damping_closed_form(&p.with_stiffness_ratio(r))))
                .collect(),
        ),
        (
            "exact, body fixed".to_string(),
            optimum(Configuration::BodyFixed)?,
        ),
        (
            "exact, body free".to_string(),
            optimum(Configuration::BodyFree)?,
        ),
    ];
    line_chart(
        &dir.join("fig6_optimal_damping.png"),
        "Fig 6: optimal c_s against stiffness ratio",
        ("k_tm / k_t", "c_s,opt (N.s/m)"),
        false,
        &fig6,
    )
}

fn main() -> Result<(), Box<dyn Error>> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/paper"));
    let p = Params::default();
    print_params(&p);
    print_closed_forms(&p);
    print_modes(&p)?;
    print_comparison(&p)?;
    plots(&p, &dir)
}
