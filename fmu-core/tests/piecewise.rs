//! The nonlinear damper's stepping against an independent integration: RK4 on the same ODE, with the
//! node equation solved by inverting the force curve directly (not through the affine piece models).

use fmu_core::damper::{Curve, DamperMap};
use fmu_core::model::Output;
use fmu_core::{Configuration, Contacts, Input, Params, QuarterCar, State, Stop, StopSide};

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

/// The damper velocity solving the node balance `F(v) + c_tm v = rhs` (F monotone): inverted piece by
/// piece from the force values at the knees.
fn node_velocity(c: &Curve, c_tm: f64, rhs: f64) -> f64 {
    let g = |v: f64| c.force(v) + c_tm * v;
    let knees = [-c.v_reb_knee, 0.0, c.v_comp_knee];
    let (slope, v0) = if rhs < g(knees[0]) {
        (c.c_reb_high, knees[0])
    } else if rhs < g(knees[1]) {
        (c.c_reb_low, knees[0])
    } else if rhs <= g(knees[2]) {
        (c.c_comp_low, knees[1])
    } else {
        (c.c_comp_high, knees[2])
    };
    v0 + (rhs - g(v0)) / (slope + c_tm)
}

/// x' of the nonlinear quarter car, written from the equations.
fn derivative(p: &Params, fixed: bool, c: &Curve, x: &State, u: &Input) -> State {
    let (x1, v1, x2, xb, vb) = (x[0], x[1], x[2], x[3], x[4]);
    // k_s (x1 - x2) + F(v) = k_tm (x2 - xb) + c_tm (x2' - xb'), x2' = v1 - v.
    let rhs = p.k_tm * (x2 - xb) - p.k_s * (x1 - x2) + p.c_tm * (v1 - vb);
    let v = node_velocity(c, p.c_tm, rhs);
    let suspension = p.k_s * (x1 - x2) + c.force(v);
    let tyre = p.k_t * (u[0] - x1) + p.c_t * (u[1] - v1);
    let mut d = State::new(v1, (tyre - suspension) / p.m_u, v1 - v, 0.0, 0.0);
    if !fixed {
        d[3] = vb;
        d[4] = suspension / p.m_s;
    }
    d
}

fn rk4(p: &Params, fixed: bool, c: &Curve, x: &mut State, u: &Input, h: f64, n: usize) {
    rk4_ramp(p, fixed, c, x, (u, &Input::zeros()), h, n);
}

/// RK4 with the road `u0 + slope t` over the `n` sub-steps of `h`.
fn rk4_ramp(
    p: &Params,
    fixed: bool,
    c: &Curve,
    x: &mut State,
    (u0, slope): (&Input, &Input),
    h: f64,
    n: usize,
) {
    let f = |t: f64, x: &State| derivative(p, fixed, c, x, &(u0 + slope * t));
    for i in 0..n {
        let t = i as f64 * h;
        let k1 = f(t, x);
        let k2 = f(t + h / 2.0, &(*x + k1 * (h / 2.0)));
        let k3 = f(t + h / 2.0, &(*x + k2 * (h / 2.0)));
        let k4 = f(t + h, &(*x + k3 * h));
        *x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
}

/// A road that makes the damper cross both knees and zero many times.
fn road(t: f64) -> Input {
    let z = 0.02 * (2.0 * std::f64::consts::PI * 3.0 * t).sin()
        + 0.01 * (2.0 * std::f64::consts::PI * 17.0 * t).sin();
    Input::new(z, 0.0)
}

#[test]
fn piecewise_steps_match_rk4_across_many_switches() {
    for (fixed, c_tm) in [(true, 0.0), (false, 0.0), (false, 300.0)] {
        let p = Params {
            c_tm,
            ..Params::default()
        };
        let config = if fixed {
            Configuration::BodyFixed
        } else {
            Configuration::BodyFree
        };
        let c = curve();
        let mut car = QuarterCar::with_map(p, config, DamperMap::uniform(c)).unwrap();
        let mut reference = State::zeros();
        let h = 1e-3;
        let (mut worst, mut crossings, mut last_piece) = (0.0f64, 0, 2usize);
        for k in 0..400 {
            let u = road(k as f64 * h);
            car.step_zoh(h, &u).unwrap();
            rk4(&p, fixed, &c, &mut reference, &u, h / 2000.0, 2000);
            worst = worst.max((car.state()[0] - reference[0]).abs());
            let piece = c.piece_of(car.outputs(&u)[Output::DamperVelocity.index()]);
            crossings += usize::from(piece != last_piece);
            last_piece = piece;
        }
        assert!(
            crossings > 20,
            "the test exercises the switches: {crossings}"
        );
        assert!(
            worst < 1e-9,
            "fixed={fixed} c_tm={c_tm}: hub.z differs by {worst:e} m"
        );
    }
}

#[test]
fn outputs_follow_the_curve() {
    let p = Params {
        c_tm: 200.0,
        ..Params::default()
    };
    let c = curve();
    let mut car = QuarterCar::with_map(p, Configuration::BodyFree, DamperMap::uniform(c)).unwrap();
    for k in 0..300 {
        let u = road(k as f64 * 1e-3);
        car.step_zoh(1e-3, &u).unwrap();
        let y = car.outputs(&u);
        let v = y[Output::DamperVelocity.index()];
        let f = y[Output::DamperForce.index()];
        assert!(
            (f - c.force(v)).abs() <= 1e-9 * f.abs().max(1.0),
            "F({v}) = {f}, curve {}",
            c.force(v)
        );
        let d = derivative(&p, false, &c, car.state(), &u);
        assert!(
            (v - (car.state()[1] - d[2])).abs() < 1e-12,
            "damper velocity is x1' - x2'"
        );
        assert!((y[Output::HubA.index()] - d[1]).abs() < 1e-9 * d[1].abs().max(1.0));
        let mount = p.k_tm * (car.state()[2] - car.state()[3]) + p.c_tm * (d[2] - car.state()[4]);
        assert!((y[Output::MountForce.index()] - mount).abs() < 1e-9 * mount.abs().max(1.0));
    }
}

#[test]
fn a_linear_map_equals_the_linear_exact_path() {
    for config in [Configuration::BodyFixed, Configuration::BodyFree] {
        let p = Params::default();
        let mut mapped =
            QuarterCar::with_map(p, config, DamperMap::uniform(Curve::linear(p.c_s))).unwrap();
        let mut linear = QuarterCar::new(p, config).unwrap();
        for k in 0..2000 {
            let u = road(k as f64 * 1e-3);
            mapped.step_zoh(1e-3, &u).unwrap();
            linear.step_zoh(1e-3, &u).unwrap();
        }
        let (a, b) = (mapped.state(), linear.state());
        let scale = b.amax();
        assert!((a - b).amax() <= 1e-9 * scale, "{:e}", (a - b).amax());
    }
}

#[test]
fn a_setting_change_keeps_the_state_and_bad_settings_are_refused() {
    let p = Params::default();
    let mut map_text = format!("{}\n", fmu_core::damper::HEADER);
    for s in 0..23 {
        let c = 500.0 + 400.0 * s as f64;
        map_text += &format!("{s},{c},0.1,{},{},0.1,{}\n", c / 2.0, 1.5 * c, 0.75 * c);
    }
    let map = DamperMap::parse(&map_text, "test").unwrap();
    let mut car = QuarterCar::with_map(p, Configuration::BodyFixed, map.clone()).unwrap();
    assert_eq!(car.mapped().unwrap().setting(), 11);
    let u = Input::new(0.01, 0.0);
    for _ in 0..50 {
        car.step_zoh(1e-3, &u).unwrap();
    }
    let before = *car.state();
    car.set_setting(0).unwrap();
    assert_eq!(*car.state(), before, "no jump in the states");
    assert_eq!(
        car.mapped().unwrap().curve().unwrap(),
        map.curve(0).unwrap()
    );
    let e = car.set_setting(23).unwrap_err();
    assert_eq!(
        e.to_string(),
        "damper setting 23 is invalid: must be from 0 to 22"
    );
    assert_eq!(
        car.mapped().unwrap().setting(),
        0,
        "a refused setting changes nothing"
    );
    let mut plain = QuarterCar::new(p, Configuration::BodyFixed).unwrap();
    assert!(plain.set_setting(3).is_err());
    let e = car.step(1e-3, &u, &Input::new(f64::NAN, 0.0)).unwrap_err();
    assert_eq!(e.to_string(), "input 2 = NaN is invalid: must be finite");
}

#[test]
fn first_order_hold_with_the_map_matches_rk4_on_a_ramped_road() {
    let p = Params::default();
    let c = curve();
    for (config, fixed) in [
        (Configuration::BodyFixed, true),
        (Configuration::BodyFree, false),
    ] {
        let mut car = QuarterCar::with_map(p, config, DamperMap::uniform(c)).unwrap();
        let mut reference = State::zeros();
        let h = 1e-3;
        let (mut worst, mut crossings, mut last_piece) = (0.0f64, 0, 2usize);
        for k in 0..300 {
            // The road sampled every h and joined by straight lines: what a first-order hold is
            // exact for.
            let (u0, u1) = (road(k as f64 * h), road((k + 1) as f64 * h));
            let slope = (u1 - u0) / h;
            car.step(h, &u0, &slope).unwrap();
            rk4_ramp(
                &p,
                fixed,
                &c,
                &mut reference,
                (&u0, &slope),
                h / 2000.0,
                2000,
            );
            worst = worst.max((car.state()[0] - reference[0]).abs());
            let piece = c.piece_of(car.outputs(&u1)[Output::DamperVelocity.index()]);
            crossings += usize::from(piece != last_piece);
            last_piece = piece;
        }
        assert!(
            crossings > 10,
            "the test exercises the switches: {crossings}"
        );
        assert!(worst < 1e-9, "fixed={fixed}: hub.z differs by {worst:e} m");
    }
}

/// x' with lift-off and stops, written from the equations: the stop force in parallel with the
/// spring, the tyre's total load never below zero.
fn derivative_with_contacts(p: &Params, c: &Curve, k: &Contacts, x: &State, u: &Input) -> State {
    let (x1, v1, x2, xb, vb) = (x[0], x[1], x[2], x[3], x[4]);
    let s = x1 - x2;
    let stop = if s > k.bump.clearance {
        k.bump.stiffness * (s - k.bump.clearance)
    } else if s < -k.rebound.clearance {
        k.rebound.stiffness * (s + k.rebound.clearance)
    } else {
        0.0
    };
    let rhs = p.k_tm * (x2 - xb) - p.k_s * s - stop + p.c_tm * (v1 - vb);
    let v = node_velocity(c, p.c_tm, rhs);
    let suspension = p.k_s * s + stop + c.force(v);
    let load = (k.static_load + p.k_t * (u[0] - x1) + p.c_t * (u[1] - v1)).max(0.0);
    let tyre = load - k.static_load;
    State::new(
        v1,
        (tyre - suspension) / p.m_u,
        v1 - v,
        vb,
        suspension / p.m_s,
    )
}

#[test]
fn lift_off_and_stops_match_rk4() {
    let p = Params::default();
    let c = curve();
    let stop = Stop {
        clearance: 0.012,
        stiffness: 2e5,
    };
    let contacts = Contacts {
        can_lift: true,
        static_load: 1500.0,
        bump: stop,
        rebound: stop,
    };
    for map in [true, false] {
        let damper = if map { c } else { Curve::linear(p.c_s) };
        let mut car = QuarterCar::with_contacts(
            p,
            Configuration::BodyFree,
            map.then(|| DamperMap::uniform(c)),
            contacts,
        )
        .unwrap();
        let mut reference = State::zeros();
        let h = 1e-3;
        let (mut worst, mut lifts, mut stops) = (0.0f64, 0, 0);
        let (mut airborne, mut side) = (false, StopSide::Free);
        for k in 0..400 {
            let u = road(k as f64 * h) * 1.5;
            car.step_zoh(h, &u).unwrap();
            let f = |x: &State| derivative_with_contacts(&p, &damper, &contacts, x, &u);
            let n = 2000;
            let dt = h / n as f64;
            for _ in 0..n {
                let k1 = f(&reference);
                let k2 = f(&(reference + k1 * (dt / 2.0)));
                let k3 = f(&(reference + k2 * (dt / 2.0)));
                let k4 = f(&(reference + k3 * dt));
                reference += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            }
            worst = worst.max((car.state()[0] - reference[0]).abs());
            lifts += usize::from(car.in_contact(&u) == airborne);
            airborne = !car.in_contact(&u);
            stops += usize::from(car.stop_side(&u) != side);
            side = car.stop_side(&u);
            let load = car.tyre_load(&u);
            assert!(load >= 0.0, "the tyre never pulls: {load}");
        }
        assert!(
            lifts > 4 && stops > 4,
            "the wheel leaves the road and meets the stops: {lifts}, {stops}"
        );
        assert!(worst < 1e-9, "map={map}: hub.z differs by {worst:e} m");
    }
}
