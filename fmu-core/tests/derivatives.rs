//! Output rates, Jacobians and switch functions against finite differences of the simulation itself
//! (a different computation: stepping, not the matrices).

use fmu_core::damper::{Curve, DamperMap};
use fmu_core::model::{Output, N_OUTPUTS};
use fmu_core::{Configuration, Input, Params, QuarterCar};

fn curve() -> Curve {
    Curve {
        c_comp_low: 1800.0,
        v_comp_knee: 0.05,
        c_comp_high: 600.0,
        c_reb_low: 2700.0,
        v_reb_knee: 0.06,
        c_reb_high: 900.0,
    }
}

/// A car part-way through a road bump, with the given damper.
fn cars() -> Vec<QuarterCar> {
    let p = Params {
        c_t: 540.0,
        c_tm: 300.0,
        ..Params::default()
    };
    let mut out = vec![
        QuarterCar::new(p, Configuration::BodyFree).unwrap(),
        QuarterCar::with_map(p, Configuration::BodyFree, DamperMap::uniform(curve())).unwrap(),
    ];
    for car in &mut out {
        for k in 0..37 {
            let t = k as f64 * 1e-3;
            car.step_zoh(
                1e-3,
                &Input::new(0.02 * (20.0 * t).sin(), 0.4 * (20.0 * t).cos()),
            )
            .unwrap();
        }
    }
    out
}

#[test]
fn output_rates_match_finite_differences_of_the_motion() {
    for car in cars() {
        let (u, u_rate) = (Input::new(0.01, 0.2), Input::new(0.2, -3.0));
        let rates = car.output_rates(&u, &u_rate);
        let h = 1e-6;
        let at = |dt: f64| {
            let mut c = car.clone();
            // The road moves along its rate; step forward (or start from the state stepped back).
            let mut out = [0.0; N_OUTPUTS];
            if dt > 0.0 {
                c.step(dt, &u, &u_rate)
                    .or_else(|_| c.step_zoh(dt, &u))
                    .unwrap();
            }
            let y = c.outputs(&(u + u_rate * dt.max(0.0)));
            out.copy_from_slice(y.as_slice());
            out
        };
        let (y0, y1, y2) = (at(0.0), at(h), at(2.0 * h));
        for o in [
            Output::HubZ,
            Output::HubV,
            Output::MountZ,
            Output::SpringCompression,
            Output::BodyV,
        ] {
            let i = o.index();
            // Second-order one-sided difference: the motion cannot be stepped backwards.
            let fd = (-3.0 * y0[i] + 4.0 * y1[i] - y2[i]) / (2.0 * h);
            assert!(
                (fd - rates[i]).abs() <= 1e-6 * rates[i].abs().max(1e-3),
                "{o:?}: {fd} vs {}",
                rates[i]
            );
        }
    }
}

#[test]
fn jacobian_matches_finite_differences_of_the_derivative() {
    for car in cars() {
        let u = Input::new(0.01, 0.2);
        let j = *car.jacobian(&u);
        let f0 = car.derivative(&u);
        for col in 0..5 {
            let mut c = car.clone();
            let mut x = *c.state();
            let dx = 1e-9;
            x[col] += dx;
            c.set_state(x);
            let fd = (c.derivative(&u) - f0) / dx;
            for row in 0..5 {
                let want = j.a[(row, col)];
                assert!(
                    (fd[row] - want).abs() <= 1e-5 * want.abs().max(1.0),
                    "A[{row},{col}]: {} vs {want}",
                    fd[row]
                );
            }
        }
    }
}

#[test]
fn switch_functions_change_sign_at_the_kinks() {
    let car = &cars()[1];
    let m = car.mapped().unwrap();
    let v = car.outputs(&Input::zeros())[Output::DamperVelocity.index()];
    let s = m.switch_functions(car.state(), &Input::zeros());
    assert!(
        (s[1] - v).abs() < 1e-12
            && (s[0] - (v + 0.06)).abs() < 1e-12
            && (s[2] - (v - 0.05)).abs() < 1e-12
    );
}
