//! The design summary of one configuration: what an engineer reads off at an early design stage.

use crate::frequency::{
    cross_over, optimal_damping_closed_form, optimal_damping_modal_closed_form,
    static_transmissibility,
};
use crate::modal::{exact_optimum, modes, Optimum, OptimumError};
use crate::params::{Configuration, Params};

/// The paper's design results for one parameter set and configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignAnalysis {
    /// Eq 13 (with eq 11 corrected), N.s/m.
    pub c_opt_closed_form: f64,
    /// The exact body-fixed modal optimum in closed form (not in the paper), N.s/m.
    pub c_opt_modal_closed_form: f64,
    /// The eigenvalue optimum of the hub damping ratio for this configuration, N.s/m.
    pub c_opt_exact: f64,
    /// The hub damping ratio at that optimum.
    pub zeta_hub_max: f64,
    /// Hub natural frequency at the present `c_s`, Hz (0 if the mode is overdamped).
    pub f_hub: f64,
    /// Hub damping ratio at the present `c_s`.
    pub zeta_hub: f64,
    /// Body natural frequency at the present `c_s`, Hz (0 with the body fixed).
    pub f_body: f64,
    /// Body damping ratio at the present `c_s` (0 with the body fixed).
    pub zeta_body: f64,
    /// Body-fixed cross-over frequency, Hz.
    pub f_crossover: f64,
    /// Body-fixed transmissibility at the cross-over.
    pub t_crossover: f64,
    /// Body-fixed low-frequency transmissibility.
    pub t_static: f64,
}

impl DesignAnalysis {
    /// Computes every result; fails only on invalid parameters or an optimum outside the search range.
    pub fn new(p: &Params, config: Configuration) -> Result<Self, OptimumError> {
        p.validate().map_err(OptimumError::Param)?;
        Ok(Self::with_optimum(p, config, exact_optimum(p, config)?))
    }

    /// The results with an optimum already found for these parameters (it does not depend on
    /// `c_s`, so a tuned `c_s` need not search again).
    pub fn with_optimum(p: &Params, config: Configuration, optimum: Optimum) -> Self {
        let m = modes(p, config);
        let hub = m
            .hub
            .map_or((0.0, 0.0), |h| (h.natural_frequency_hz, h.damping_ratio));
        let body = m
            .body
            .map_or((0.0, 0.0), |b| (b.natural_frequency_hz, b.damping_ratio));
        let x = cross_over(p);
        DesignAnalysis {
            c_opt_closed_form: optimal_damping_closed_form(p),
            c_opt_modal_closed_form: optimal_damping_modal_closed_form(p),
            c_opt_exact: optimum.c_s,
            zeta_hub_max: optimum.zeta_hub,
            f_hub: hub.0,
            zeta_hub: hub.1,
            f_body: body.0,
            zeta_body: body.1,
            f_crossover: x.frequency_hz,
            t_crossover: x.transmissibility,
            t_static: static_transmissibility(p),
        }
    }
}
