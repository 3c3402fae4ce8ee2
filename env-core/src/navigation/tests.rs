use super::*;
use crate::rng::sim_rng;
use rand::Rng;
use rand_distr::StandardNormal;

/// Level and unaccelerated at altitude `z_m`, climbing at `w_m_s`, the accelerometer reading
/// `accel_offset_m_s2` too much upward.
fn level(z_m: f64, w_m_s: f64, accel_offset_m_s2: f64) -> OnboardMeasurements {
    OnboardMeasurements {
        position_xyz_m: [0.0, 0.0, z_m],
        velocity_xyz_m_s: [10.0, 0.0, w_m_s],
        specific_force_body_m_s2: [0.0, 0.0, -G_M_S2 - accel_offset_m_s2],
        ..Default::default()
    }
}

fn filter(tau_s: f64) -> VerticalFilter {
    VerticalFilter::new(&VerticalFilterParams {
        time_constant_s: tau_s,
    })
}

#[test]
fn the_rotated_specific_force_is_the_acceleration_less_gravity() {
    // At rest in any attitude the accelerometer reads gravity's reaction, -R' (0, 0, g).
    for (roll, pitch, yaw) in [(0.0, 0.0, 0.0), (0.4, -0.2, 1.0), (-0.7, 0.3, -2.0)] {
        let (sp, cp) = f64::sin_cos(roll);
        let (st, ct) = f64::sin_cos(pitch);
        let m = OnboardMeasurements {
            roll_rad: roll,
            pitch_rad: pitch,
            yaw_rad: yaw,
            specific_force_body_m_s2: [G_M_S2 * st, -G_M_S2 * sp * ct, -G_M_S2 * cp * ct],
            ..Default::default()
        };
        assert!(accel_up_m_s2(&m).abs() < 1e-12, "{roll} {pitch}");
    }
    // Level, 1 m/s^2 of lift more than the weight: 1 m/s^2 up.
    assert!((accel_up_m_s2(&level(0.0, 0.0, 1.0)) - 1.0).abs() < 1e-12);
}

#[test]
fn a_steady_climb_and_an_accelerometer_offset_leave_no_steady_error() {
    // The third state takes up the offset: the altitude, the climb rate and the correction
    // settle on the truth (a type-3 loop: no steady error for a constant offset).
    let (tau, w, offset) = (2.0, -0.8, 0.2);
    let mut f = filter(tau);
    // The first sample 1 m off: the filter starts from it.
    f.update(&level(21.0, w, offset));
    let mut t = 0.0;
    let mut e = f.state().unwrap();
    while t < 30.0 * tau {
        t += SAMPLE_PERIOD_S;
        e = f.update(&level(20.0 + w * t, w, offset));
    }
    let z = 20.0 + w * t;
    assert!((e.altitude_m - z).abs() < 1e-4, "{} vs {z}", e.altitude_m);
    assert!((e.climb_rate_m_s - w).abs() < 1e-4, "{}", e.climb_rate_m_s);
    assert!((e.accel_correction_m_s2 + offset).abs() < 1e-4, "{e:?}");
}

#[test]
fn a_gnss_step_decays_as_the_triple_pole_predicts() {
    // For a unit step of the GNSS altitude, the estimate's remaining error is
    // L^-1[s^2 / (s + p)^3] = exp(-p t) (1 - 2 p t + (p t)^2 / 2), p = 1 / tau.
    let tau = 2.0;
    let mut f = filter(tau);
    f.update(&level(0.0, 0.0, 0.0));
    let mut t = 0.0;
    for check in [0.5 * tau, tau, 2.0 * tau, 4.0 * tau] {
        let mut e = f.state().unwrap();
        while t < check - 1e-9 {
            t += SAMPLE_PERIOD_S;
            e = f.update(&level(1.0, 0.0, 0.0));
        }
        let pt = t / tau;
        let expected = (-pt).exp() * (1.0 - 2.0 * pt + 0.5 * pt * pt);
        let remaining = 1.0 - e.altitude_m;
        // The discrete filter at dt / tau = 0.01 against the continuous design.
        assert!(
            (remaining - expected).abs() < 0.02,
            "t {t}: {remaining} vs {expected}"
        );
    }
}

#[test]
fn the_noise_attenuation_is_the_designs() {
    // The prototype's white GNSS altitude noise and accelerometer noise through the filter
    // the sensors' design picks: the measured scatter of the altitude and the climb rate is
    // the predicted one, and a fraction of the raw GNSS's.
    let s = SensorParams::prototype();
    let p = VerticalFilterParams::for_sensors(&s).unwrap();
    let [sd_z, sd_w] =
        predicted_error_sd(p.time_constant_s, s.position_noise_m, s.accel_noise_m_s2);
    let mut rng = sim_rng(11);
    let mut n = |sigma: f64| sigma * rng.sample::<f64, _>(StandardNormal);
    let mut f = VerticalFilter::new(&p);
    let (w, n_samples, settle) = (-0.7, 200_000, 5_000);
    let (mut sum_z, mut sum_w) = (0.0, 0.0);
    for k in 0..n_samples {
        let t = f64::from(k) * SAMPLE_PERIOD_S;
        let truth = 30.0 + w * t;
        let mut m = level(truth + n(s.position_noise_m), w, n(s.accel_noise_m_s2));
        m.velocity_xyz_m_s[2] += n(s.velocity_noise_m_s);
        let e = f.update(&m);
        if k >= settle {
            sum_z += (e.altitude_m - truth).powi(2);
            sum_w += (e.climb_rate_m_s - w).powi(2);
        }
    }
    let count = f64::from(n_samples - settle);
    let (meas_z, meas_w) = ((sum_z / count).sqrt(), (sum_w / count).sqrt());
    assert!(
        (meas_z / sd_z - 1.0).abs() < 0.1,
        "altitude {meas_z} vs {sd_z}"
    );
    assert!(
        (meas_w / sd_w - 1.0).abs() < 0.1,
        "climb {meas_w} vs {sd_w}"
    );
    assert!(sd_z < 0.2 * s.position_noise_m, "{sd_z}");
    assert!(
        sd_w < s.velocity_noise_m_s,
        "{sd_w}: the GNSS's vertical speed is not worth fusing"
    );
}

#[test]
fn the_design_follows_the_sensors() {
    assert_eq!(
        VerticalFilterParams::for_sensors(&SensorParams::default()),
        None
    );
    let proto = VerticalFilterParams::for_sensors(&SensorParams::prototype()).unwrap();
    let rtk = VerticalFilterParams::for_sensors(&SensorParams::prototype_rtk()).unwrap();
    // A GNSS 33 times finer wants a faster crossover.
    assert!(
        rtk.time_constant_s < 0.5 * proto.time_constant_s,
        "{rtk:?} {proto:?}"
    );
    for p in [proto, rtk] {
        p.validate("landing.vertical_filter").unwrap();
    }
    // The chosen tau is the grid's minimum: its neighbours predict no less.
    let tau = proto.time_constant_s;
    let sd = |t: f64| predicted_error_sd(t, 0.5, 0.1)[0];
    assert!(
        sd(tau) <= sd(1.2 * tau) && sd(tau) <= sd(tau / 1.2),
        "{tau}"
    );
    let e = VerticalFilterParams {
        time_constant_s: 0.05,
    }
    .validate("landing.vertical_filter")
    .unwrap_err();
    assert_eq!(e.field, "landing.vertical_filter.time_constant_s");
}
