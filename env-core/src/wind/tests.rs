//! Unit tests of the wind model: shear, Dryden scales and statistics, update schedule, presets,
//! gusts and determinism.
#![allow(clippy::unwrap_used)] // a failed unwrap is a failed test

use super::dryden::{FT_M, TwoStateStep};
use super::*;
use crate::frames::Vec3;
use crate::rng::{SimRng, sim_rng};
use rand::Rng;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

fn wind(p: &WindParams, seed: u64) -> (Wind, SimRng) {
    let mut rng = sim_rng(seed);
    let w = Wind::new(p, &mut rng).unwrap();
    (w, rng)
}

fn assert_vec_close(a: &Vec3, b: &Vec3, tol: f64) {
    assert!((a - b).norm() <= tol, "{a} vs {b}");
}

// ---- Mean wind -------------------------------------------------------------------------

#[test]
fn mean_shear_follows_log_law_and_reproduces_the_reference() {
    let p = WindParams {
        mean_speed_m_s: 5.0,
        reference_height_m: 10.0,
        direction_from_rad: 0.3,
        roughness_length_m: 0.1,
        ..WindParams::calm()
    };
    let (w, _) = wind(&p, 1);
    // Wind from 0.3 rad blows toward 0.3 + pi.
    let toward = Vec3::new(-(0.3f64.cos()), -(0.3f64.sin()), 0.0);
    for &h in &[0.2, 1.0, 2.0, 6.0, 10.0, 50.0, 150.0] {
        let expected = 5.0 * (h / 0.1f64).ln() / (10.0f64 / 0.1).ln();
        assert_vec_close(&w.mean_velocity_ned_m_s(h), &(expected * toward), 1e-12);
    }
    assert!((w.mean_velocity_ned_m_s(10.0).norm() - 5.0).abs() < 1e-12);
    for &h in &[0.1, 0.05, 0.0, -3.0, f64::NAN] {
        assert_eq!(w.mean_velocity_ned_m_s(h), Vec3::zeros(), "h = {h}");
    }
    // The total equals the mean with turbulence and gusts off.
    assert_eq!(w.velocity_ned_m_s(3.0, 40.0), w.mean_velocity_ned_m_s(40.0));
}

#[test]
fn shear_ratios_match_the_hand_table() {
    // docs/model.md, "Wind" 1: U(z)/U(6 m) with z0 = 0.03 m, to two decimals.
    let p = WindParams {
        mean_speed_m_s: 1.0,
        ..WindParams::calm()
    };
    for &(h, ratio) in &[(2.0, 0.79), (10.0, 1.10), (50.0, 1.40), (150.0, 1.61)] {
        let r = p.mean_speed_at_m_s(h);
        assert!((r - ratio).abs() < 0.006, "h = {h}: {r} vs {ratio}");
    }
}

// ---- Dryden scales ---------------------------------------------------------------------

#[test]
fn dryden_scales_match_hand_values() {
    // MIL-F-8785C's formulas at 50 m (Beard & McLain Table 4.1: 200 m): L_u = 202 m and sigma_u/sigma_w = 1.59; at the 10 ft floor 23 m and
    // 1.96; L_w = h.
    let s = dryden_scales(1.0, 50.0);
    assert!((s.length_u_m - 202.0).abs() < 1.0, "{s:?}");
    assert_eq!(s.length_v_m, s.length_u_m);
    assert_eq!(s.length_w_m, 50.0);
    assert!((s.sigma_u_m_s - 1.593).abs() < 0.002, "{s:?}");
    assert_eq!(s.sigma_v_m_s, s.sigma_u_m_s);
    assert_eq!(s.sigma_w_m_s, 1.0);
    for &h in &[3.048, 1.0, 0.0, -5.0, f64::NAN] {
        let s = dryden_scales(1.0, h);
        assert!((s.length_u_m - 23.05).abs() < 0.05, "h = {h}: {s:?}");
        assert!((s.sigma_u_m_s - 1.963).abs() < 0.002, "h = {h}: {s:?}");
        assert_eq!(s.length_w_m, DRYDEN_MIN_HEIGHT_M);
    }
    // Held above 1000 ft.
    assert_eq!(dryden_scales(1.0, 500.0), dryden_scales(1.0, 304.8));
    // Feet vs metres: computing in feet and converting back must agree.
    let h_ft = 100.0 / FT_M;
    let lu_ft = h_ft / (0.177 + 0.000823 * h_ft).powf(1.2);
    assert!((dryden_scales(1.0, 100.0).length_u_m - lu_ft * FT_M).abs() < 1e-9);
}

#[test]
fn intensity_rule_uses_w20_from_the_shear_law_and_the_override() {
    let p = WindParams {
        mean_speed_m_s: 8.0,
        ..WindParams::default()
    };
    assert!((p.sigma_w_m_s() - 0.8).abs() < 1e-12);
    // Reference at 50 m: W20 is the log-law speed at 6 m.
    let p = WindParams {
        mean_speed_m_s: 8.0,
        reference_height_m: 50.0,
        ..WindParams::default()
    };
    let w20 = 8.0 * (6.0f64 / 0.03).ln() / (50.0f64 / 0.03).ln();
    assert!((p.w20_m_s() - w20).abs() < 1e-12);
    assert!((p.sigma_w_m_s() - 0.1 * w20).abs() < 1e-12);
    // Override without mean wind.
    let mut p = WindParams::default();
    p.turbulence.sigma_w_override_m_s = Some(0.7);
    let (w, _) = wind(&p, 3);
    assert_eq!(w.turbulence_scales(50.0).sigma_w_m_s, 0.7);
    p.turbulence.enabled = false;
    assert_eq!(p.sigma_w_m_s(), 0.0);
}

#[test]
fn two_state_step_preserves_the_stationary_covariance() {
    // Phi P Phi^T + C C^T = P for every r: the step is exact and Q's factor is right.
    let p = [[1.0, 0.5], [0.5, 0.5]];
    for &r in &[1e-7, 1e-4, 2.6e-3, 0.043, 0.5, 3.0, 40.0] {
        let s = TwoStateStep::new(r);
        let phi = [[s.a, 0.0], [s.ar, s.a]];
        let c = [[s.c11, 0.0], [s.c21, s.c22]];
        for i in 0..2 {
            for j in 0..2 {
                let mut v = 0.0;
                for k in 0..2 {
                    for l in 0..2 {
                        v += phi[i][k] * p[k][l] * phi[j][l];
                    }
                    v += c[i][k] * c[j][k];
                }
                assert!((v - p[i][j]).abs() < 1e-12, "r = {r}, ({i},{j}): {v}");
            }
        }
    }
    // Output has unit variance under P.
    let (a, b) = (3f64.sqrt() / 2f64.sqrt(), (1.0 - 3f64.sqrt()) / 2f64.sqrt());
    assert!((a * a + b * b * 0.5 + 2.0 * a * b * 0.5 - 1.0).abs() < 1e-12);
}

// ---- Dryden statistics -----------------------------------------------------------------

const H_M: f64 = 50.0;
const V_M_S: f64 = 13.0;
/// Sample spacing of the recorded series (s): 1.3 m of flight, L/155 for u and v.
const SAMPLE_S: f64 = 0.1;

struct Series {
    u: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
}

fn record(period_s: f64, seed: u64, hours: f64) -> Series {
    let mut p = WindParams {
        mean_speed_m_s: 8.0,
        ..WindParams::default()
    };
    p.turbulence.update_period_s = period_s;
    let (mut w, mut rng) = wind(&p, seed);
    let every = (SAMPLE_S / period_s).round() as usize;
    let n = (hours * 3600.0 / SAMPLE_S) as usize;
    let mut s = Series {
        u: Vec::with_capacity(n),
        v: Vec::with_capacity(n),
        w: Vec::with_capacity(n),
    };
    let mut t = 0.0;
    for k in 0..n * every {
        // One update per call: the scheduling is tested separately.
        w.advance(t, period_s, H_M, V_M_S, &mut rng);
        t += period_s;
        if k % every == 0 {
            let x = w.turbulence_uvw_m_s();
            s.u.push(x.x);
            s.v.push(x.y);
            s.w.push(x.z);
        }
    }
    s
}

/// Pooled variance (known zero mean) and normalised autocorrelation at `lag` samples.
fn variance(series: &[&Vec<f64>]) -> f64 {
    let (sum, n) = series.iter().fold((0.0, 0usize), |(s, n), x| {
        (s + x.iter().map(|v| v * v).sum::<f64>(), n + x.len())
    });
    sum / n as f64
}

fn acf(series: &[&Vec<f64>], lag: usize, var: f64) -> f64 {
    let (sum, n) = series.iter().fold((0.0, 0usize), |(s, n), x| {
        let c: f64 = x.iter().zip(&x[lag..]).map(|(a, b)| a * b).sum();
        (s + c, n + x.len() - lag)
    });
    sum / n as f64 / var
}

/// Length L solving (1 - xi/2L) e^(-xi/L) = rho (Dryden transverse autocorrelation), by
/// bisection on [xi/2.9, 100 xi] where it increases with L.
fn dryden_transverse_length(xi: f64, rho: f64) -> f64 {
    let f = |l: f64| (1.0 - xi / (2.0 * l)) * (-xi / l).exp() - rho;
    let (mut lo, mut hi) = (xi / 2.9, 100.0 * xi);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn check_dryden_statistics(period_s: f64) {
    // Six seeds x 4 h = 24 h, 1120 km of flight: about 5500 L_u. Expected scatter of the
    // estimates (Bartlett): ~1 % on sigma, ~2.5 % on L_u and L_v, less for w; a factor 2
    // error is far outside.
    let runs: Vec<Series> = [11, 12, 13, 14, 15, 16]
        .iter()
        .map(|&seed| record(period_s, seed, 4.0))
        .collect();
    let spec = dryden_scales(0.8, H_M);
    let ds = V_M_S * SAMPLE_S;
    let comps: [(&str, Vec<&Vec<f64>>, f64, f64); 3] = [
        (
            "u",
            runs.iter().map(|r| &r.u).collect(),
            spec.sigma_u_m_s,
            spec.length_u_m,
        ),
        (
            "v",
            runs.iter().map(|r| &r.v).collect(),
            spec.sigma_v_m_s,
            spec.length_v_m,
        ),
        (
            "w",
            runs.iter().map(|r| &r.w).collect(),
            spec.sigma_w_m_s,
            spec.length_w_m,
        ),
    ];
    for (name, series, sigma, length) in &comps {
        let var = variance(series);
        let sigma_hat = var.sqrt();
        let length_hat = if *name == "u" {
            // Exponential autocorrelation: it falls to 1/e at lag L.
            let target = (-1.0f64).exp();
            let mut prev = 1.0;
            let mut crossing = f64::NAN;
            for lag in 1..2000 {
                let r = acf(series, lag, var);
                if r < target {
                    crossing = (lag - 1) as f64 + (prev - target) / (prev - r);
                    break;
                }
                prev = r;
            }
            crossing * ds
        } else {
            // Dryden transverse autocorrelation (1 - xi/2L) e^(-xi/L): at xi = L it is
            // 0.5/e; invert the measured value at lag L for an equivalent length.
            let lag = (length / ds).round() as usize;
            let rho = acf(series, lag, var);
            dryden_transverse_length(lag as f64 * ds, rho)
        };
        eprintln!(
            "period {period_s} s, {name}: sigma {sigma_hat:.4} (spec {sigma:.4}), \
             L {length_hat:.1} m (spec {length:.1} m)"
        );
        assert!(
            (sigma_hat / sigma - 1.0).abs() < 0.1,
            "{name}: sigma {sigma_hat} vs {sigma}"
        );
        assert!(
            (length_hat / length - 1.0).abs() < 0.1,
            "{name}: L {length_hat} vs {length}"
        );
    }
    // Shape check for the transverse components: at lag L/4 the Dryden value is
    // (7/8) e^(-1/4) = 0.681, a first-order filter's would be e^(-1/4) = 0.779.
    for (name, series, _, length) in &comps[1..] {
        let var = variance(series);
        let lag = (length / 4.0 / ds).round() as usize;
        let xi = lag as f64 * ds;
        let dryden = (1.0 - xi / (2.0 * length)) * (-xi / length).exp();
        let rho = acf(series, lag, var);
        assert!(
            (rho - dryden).abs() < 0.03,
            "{name}: rho(L/4) {rho} vs {dryden}"
        );
    }
}

#[test]
fn dryden_statistics_match_the_spec_at_10_ms_updates() {
    check_dryden_statistics(0.01);
}

#[test]
fn dryden_statistics_match_the_spec_at_50_ms_updates() {
    check_dryden_statistics(0.05);
}

#[test]
fn turbulence_is_stationary_from_t0() {
    // The first held value over many seeds already has the stationary variance.
    let p = WindParams {
        mean_speed_m_s: 10.0,
        ..WindParams::default()
    };
    let n = 4000;
    let mut sum2 = Vec3::zeros();
    for seed in 0..n {
        let (mut w, mut rng) = wind(&p, seed);
        w.advance(0.0, 0.001, 20.0, 13.0, &mut rng);
        sum2 += w
            .turbulence_uvw_m_s()
            .component_mul(&w.turbulence_uvw_m_s());
    }
    let s = w_scales(&p, 20.0);
    let expected = Vec3::new(s.sigma_u_m_s, s.sigma_v_m_s, s.sigma_w_m_s);
    for i in 0..3 {
        let sd = (sum2[i] / n as f64).sqrt();
        assert!(
            (sd / expected[i] - 1.0).abs() < 0.08,
            "axis {i}: {sd} vs {}",
            expected[i]
        );
    }
}

fn w_scales(p: &WindParams, h: f64) -> DrydenScales {
    dryden_scales(p.sigma_w_m_s(), h)
}

/// Steps `a` with physics steps of `dt_s` and `b` with one call per 10 ms update period
/// (same draws, same distances): the held turbulence must agree and change exactly once per
/// period. a's updates end at dt, dt + 10 ms, ... (the first call updates at once).
fn check_update_schedule(dt_s: f64, steps_per_update: usize) {
    let p = WindParams {
        mean_speed_m_s: 6.0,
        ..WindParams::default()
    };
    let (mut a, mut rng_a) = wind(&p, 5);
    let (mut b, mut rng_b) = wind(&p, 5);
    let mut t = 0.0;
    let mut held = Vec3::zeros();
    let n = steps_per_update;
    for k in 0..1000 * n {
        a.advance(t, dt_s, 30.0, 12.0, &mut rng_a);
        t += dt_s;
        if k % n == 0 {
            if k == 0 {
                b.advance(0.0, dt_s, 30.0, 12.0, &mut rng_b);
            } else {
                b.advance((k + 1 - n) as f64 * dt_s, 0.01, 30.0, 12.0, &mut rng_b);
            }
            assert_vec_close(&a.turbulence_ned_m_s(), &b.turbulence_ned_m_s(), 1e-9);
            assert_ne!(a.turbulence_ned_m_s(), held, "k = {k}: no update");
            held = a.turbulence_ned_m_s();
        } else {
            assert_eq!(a.turbulence_ned_m_s(), held, "k = {k}: early update");
        }
    }
    assert_eq!(a.turbulence_updates(), 1000);
    assert_eq!(b.turbulence_updates(), 1000);
}

#[test]
fn updates_happen_once_per_period_with_1ms_steps() {
    check_update_schedule(0.001, 10);
}

#[test]
fn updates_happen_once_per_period_when_steps_sum_short_of_it() {
    // 100 x 0.1 ms sums to 0.009999999999999995 in f64: without the tolerance in the
    // threshold the update would slip to the 101st step, 1 % slow turbulence.
    check_update_schedule(0.0001, 100);
}

#[test]
fn turbulence_axes_follow_the_mean_wind() {
    let p = WindParams {
        mean_speed_m_s: 6.0,
        direction_from_rad: FRAC_PI_2, // from +Y (east): u points west.
        ..WindParams::default()
    };
    let (mut w, mut rng) = wind(&p, 9);
    for k in 0..100 {
        w.advance(k as f64 * 0.01, 0.01, 30.0, 12.0, &mut rng);
        let uvw = w.turbulence_uvw_m_s();
        // u = (0, -1, 0), v = u turned clockwise = (1, 0, 0) (north), w = down.
        assert_vec_close(
            &w.turbulence_ned_m_s(),
            &Vec3::new(uvw.y, -uvw.x, uvw.z),
            1e-12,
        );
    }
}

// ---- Presets and validation ------------------------------------------------------------

#[test]
fn front_wind_blows_against_the_takeoff_course() {
    let (w, _) = wind(&WindParams::front(0.0), 1);
    assert_vec_close(
        &w.mean_velocity_ned_m_s(50.0),
        &Vec3::new(-3.5, 0.0, 0.0),
        1e-12,
    );
    for &g in &[0.7, -2.0, 3.0] {
        let (w, _) = wind(&WindParams::front(g), 1);
        let course = Vec3::new(g.cos(), g.sin(), 0.0);
        assert!((w.mean_velocity_ned_m_s(50.0).dot(&course) + 3.5).abs() < 1e-12);
    }
}

#[test]
fn side_wind_comes_from_the_right() {
    let (w, _) = wind(&WindParams::side(0.0), 1);
    // Flying north, the right is east: the wind comes from the east and blows west.
    assert_vec_close(
        &w.mean_velocity_ned_m_s(50.0),
        &Vec3::new(0.0, -3.5, 0.0),
        1e-12,
    );
    for &g in &[0.7, -2.0, 3.0] {
        let (w, _) = wind(&WindParams::side(g), 1);
        let right = Vec3::new(-g.sin(), g.cos(), 0.0);
        let v = w.mean_velocity_ned_m_s(50.0);
        assert!((v.dot(&right) + 3.5).abs() < 1e-12, "{v}");
    }
}

#[test]
fn every_windy_preset_has_the_papers_50m_conditions_and_the_ground_reads_less() {
    for (p, from) in [
        (WindParams::front(0.0), 0.0),
        (WindParams::side(0.0), FRAC_PI_2),
        (WindParams::gusty(0.0), FRAC_PI_4),
    ] {
        // 3.5 m/s mean at the 50 m target altitude, from the preset's direction ...
        assert!((p.mean_speed_at_m_s(50.0) - 3.5).abs() < 1e-12);
        assert!((p.direction_from_rad - from).abs() < 1e-12);
        // ... 2.5 m/s at 6 m on the log law (z0 = 0.03 m), so sigma_w = 0.1 W20 = 0.25 m/s ...
        assert!((p.w20_m_s() - 2.50).abs() < 0.01, "{}", p.w20_m_s());
        assert!((p.sigma_w_m_s() - 0.1 * p.w20_m_s()).abs() < 1e-12);
        // ... and the paper's gusts, 3-4 m/s at 50 m, in every windy test.
        assert_eq!(p.gusts, GustParams::paper());
        assert_eq!(p.gusts.rate_per_min, 2.0);
        assert_eq!(
            (p.gusts.amplitude_min_m_s, p.gusts.amplitude_max_m_s),
            (3.0, 4.0)
        );
        assert_eq!(p.gusts.reference_height_m, 50.0);
    }
}

#[test]
fn the_strong_presets_are_the_first_presets_ground_winds_read_as_means() {
    // 4.5 and 3.5 m/s at 6 m on the log law with z0 = 0.03 m: 6.3 and 4.9 m/s at 50 m.
    for (p, at_6m) in [
        (WindParams::front_strong(0.0), 4.5),
        (WindParams::side_strong(0.0), 3.5),
        (WindParams::gusty_strong(0.0), 3.5),
    ] {
        assert!((p.w20_m_s() - at_6m).abs() < 0.01, "{}", p.w20_m_s());
        assert!(p.mean_speed_at_m_s(50.0) > PAPER_WIND_AT_50M_M_S);
        assert_eq!(p.gusts, GustParams::paper());
    }
    assert!((WindParams::front_strong(0.3).direction_from_rad - 0.3).abs() < 1e-12);
    assert_eq!(
        WindParams::side_strong(0.3).direction_from_rad,
        WindParams::side(0.3).direction_from_rad
    );
}

#[test]
fn calm_is_exactly_zero_everywhere() {
    let (mut w, mut rng) = wind(&WindParams::calm(), 4);
    let mut t = 0.0;
    for k in 0..5000 {
        let h = k as f64 * 0.03 - 5.0;
        w.advance(t, 0.001, h, 13.0, &mut rng);
        t += 0.001;
        assert_eq!(w.velocity_ned_m_s(t, h), Vec3::zeros());
    }
    assert_eq!(w.turbulence_updates(), 0);
}

#[test]
fn preset_names_round_trip() {
    for name in PRESET_NAMES.iter().chain(&STRONG_PRESET_NAMES) {
        let g = 0.4;
        let p = WindParams::preset(name, g).unwrap();
        let direct = match *name {
            "calm" => WindParams::calm(),
            "front" => WindParams::front(g),
            "side" => WindParams::side(g),
            "gusty" => WindParams::gusty(g),
            "front_strong" => WindParams::front_strong(g),
            "side_strong" => WindParams::side_strong(g),
            "gusty_strong" => WindParams::gusty_strong(g),
            _ => unreachable!(),
        };
        assert_eq!(p, direct, "{name}");
        p.validate().unwrap();
        // serde round trip too. serde_json's default float parser may be 1 ulp off (exact
        // round trips need its `float_roundtrip` feature), so the angle is compared apart.
        let json = serde_json::to_string(&p).unwrap();
        let mut back = serde_json::from_str::<WindParams>(&json).unwrap();
        assert!((back.direction_from_rad - p.direction_from_rad).abs() < 1e-15);
        back.direction_from_rad = p.direction_from_rad;
        assert_eq!(back, p);
    }
    let e = WindParams::preset("stormy", 0.0).unwrap_err();
    assert_eq!(e.field, "wind.preset");
    let msg = e.to_string();
    assert!(
        msg.contains("stormy") && msg.contains("calm, front, side, gusty, front_strong"),
        "{msg}"
    );
}

#[test]
fn bad_parameters_are_rejected_with_the_field_named() {
    type Break = fn(&mut WindParams);
    let cases: Vec<(&str, Break)> = vec![
        ("wind.mean_speed_m_s", |p| p.mean_speed_m_s = -1.0),
        ("wind.mean_speed_m_s", |p| p.mean_speed_m_s = 30.0),
        ("wind.roughness_length_m", |p| p.roughness_length_m = 0.0),
        ("wind.reference_height_m", |p| p.reference_height_m = 0.5),
        ("wind.reference_height_m", |p| {
            p.roughness_length_m = 1.5;
            p.reference_height_m = 2.0;
        }),
        ("wind.direction_from_rad", |p| {
            p.direction_from_rad = f64::NAN
        }),
        ("wind.turbulence.intensity_factor", |p| {
            p.turbulence.intensity_factor = -0.1
        }),
        ("wind.turbulence.sigma_w_override_m_s", |p| {
            p.turbulence.sigma_w_override_m_s = Some(-1.0)
        }),
        ("wind.turbulence.update_period_s", |p| {
            p.turbulence.update_period_s = 0.0
        }),
        ("wind.gusts.rate_per_min", |p| p.gusts.rate_per_min = -2.0),
        ("wind.gusts.amplitude_max_m_s", |p| {
            p.gusts.amplitude_max_m_s = 2.0
        }),
        ("wind.gusts.duration_min_s", |p| {
            p.gusts.duration_min_s = 0.0
        }),
        ("wind.gusts.duration_max_s", |p| {
            p.gusts.duration_max_s = 1.0
        }),
        ("wind.gusts.reference_height_m", |p| {
            p.gusts.reference_height_m = 0.0
        }),
        ("wind.gusts.min_altitude_m", |p| {
            p.gusts.min_altitude_m = f64::INFINITY
        }),
    ];
    for (field, modify) in cases {
        let mut p = WindParams::default();
        modify(&mut p);
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, field);
        let mut rng = sim_rng(0);
        assert_eq!(Wind::new(&p, &mut rng).unwrap_err(), e);
        assert!(e.to_string().contains(field), "{e}");
    }
    WindParams::default().validate().unwrap();
    // Unknown fields in a config are a typo, not something to ignore.
    assert!(serde_json::from_str::<WindParams>(r#"{"mean_speed": 3.0}"#).is_err());
    // Partial configs take the defaults.
    let p: WindParams = serde_json::from_str(r#"{"mean_speed_m_s": 3.0}"#).unwrap();
    assert_eq!(p.roughness_length_m, 0.03);
}

// ---- Gusts -----------------------------------------------------------------------------

fn gust_only(rate_per_min: f64) -> WindParams {
    WindParams {
        gusts: GustParams {
            rate_per_min,
            ..GustParams::default()
        },
        ..WindParams::calm()
    }
}

/// Runs until the first gust has started and returns it.
fn first_gust(w: &mut Wind, rng: &mut SimRng) -> Gust {
    let mut t = 0.0;
    while w.active_gusts().is_empty() {
        w.advance(t, 0.01, 50.0, 13.0, rng);
        t += 0.01;
    }
    w.active_gusts()[0]
}

#[test]
fn gust_peak_equals_its_amplitude_at_the_reference_height() {
    let (mut w, mut rng) = wind(&gust_only(2.0), 21);
    let g = first_gust(&mut w, &mut rng);
    assert!((3.0..=4.0).contains(&g.amplitude_m_s) && (2.0..=4.0).contains(&g.duration_s));
    let dir = Vec3::new(g.direction_ne[0], g.direction_ne[1], 0.0);
    assert!((dir.norm() - 1.0).abs() < 1e-12);
    let at = |frac: f64, h: f64| w.velocity_ned_m_s(g.start_t_s + frac * g.duration_s, h);
    // 1-cosine: 0, A/2, A, A/2, 0 at 0, 1/4, 1/2, 3/4, 1 of the duration; along its direction.
    let a = g.amplitude_m_s;
    for &(frac, value) in &[
        (0.0, 0.0),
        (0.25, 0.5 * a),
        (0.5, a),
        (0.75, 0.5 * a),
        (1.0, 0.0),
    ] {
        assert_vec_close(&at(frac, 50.0), &(value * dir), 1e-9);
    }
    assert_eq!(at(-0.01, 50.0), Vec3::zeros());
    assert_eq!(at(1.01, 50.0), Vec3::zeros());
    // Log-law scaling: at 10 m the peak is A ln(10/z0)/ln(50/z0).
    let scale = (10.0f64 / 0.03).ln() / (50.0f64 / 0.03).ln();
    assert!((at(0.5, 10.0).norm() - a * scale).abs() < 1e-9);
    assert_eq!(at(0.5, 0.02), Vec3::zeros());
}

#[test]
fn gusts_arrive_at_the_configured_rate_with_drawn_values_in_range() {
    // 2 per minute for 30 h: 3600 expected, Poisson scatter 1.7 %.
    let (mut w, mut rng) = wind(&gust_only(2.0), 33);
    let dt = 0.05;
    let mut seen = 0u64;
    let mut dir_sum = Vec3::zeros();
    let steps = (30.0 * 3600.0 / dt) as usize;
    for k in 0..steps {
        w.advance(k as f64 * dt, dt, 50.0, 13.0, &mut rng);
        let started = w.gusts_started();
        let new = (started - seen) as usize;
        let active = w.active_gusts();
        for g in &active[active.len() - new..] {
            assert!((3.0..=4.0).contains(&g.amplitude_m_s), "{g:?}");
            assert!((2.0..=4.0).contains(&g.duration_s), "{g:?}");
            dir_sum += Vec3::new(g.direction_ne[0], g.direction_ne[1], 0.0);
        }
        seen = started;
    }
    let expected = 2.0 * 30.0 * 60.0;
    let n = w.gusts_started() as f64;
    eprintln!("gusts: {n} in 30 h, expected {expected}");
    assert!((n / expected - 1.0).abs() < 0.06, "{n} vs {expected}");
    assert_eq!(w.gusts_dropped(), 0);
    // Uniform directions: the mean direction vector is ~ 1/sqrt(n) = 0.017 long.
    assert!(dir_sum.norm() / n < 0.06, "{}", dir_sum.norm() / n);
}

#[test]
fn no_gusts_below_the_minimum_altitude() {
    let mut p = gust_only(20.0);
    p.gusts.min_altitude_m = 20.0;
    p.gusts.direction = GustDirection::AlongMeanWind;
    let (mut w, mut rng) = wind(&p, 8);
    let mut t = 0.0;
    let mut felt_above = 0.0f64;
    for _ in 0..60_000 {
        w.advance(t, 0.01, 50.0, 13.0, &mut rng);
        t += 0.01;
        assert_eq!(w.velocity_ned_m_s(t, 19.99), Vec3::zeros());
        assert_eq!(w.velocity_ned_m_s(t, 5.0), Vec3::zeros());
        let above = w.velocity_ned_m_s(t, 20.0);
        // Along the mean wind with no mean wind: +X.
        assert_eq!(above.y, 0.0);
        felt_above = felt_above.max(above.x);
    }
    assert!(felt_above > 1.0, "{felt_above}");
}

#[test]
fn disabled_gusts_draw_nothing_and_never_arrive() {
    let (mut w, mut rng) = wind(&WindParams::calm(), 2);
    let mut fresh = sim_rng(2);
    for k in 0..1000 {
        w.advance(k as f64, 1.0, 50.0, 13.0, &mut rng);
    }
    assert_eq!(w.gusts_started(), 0);
    assert_eq!(rng.random::<u64>(), fresh.random::<u64>());
}

// ---- Determinism -----------------------------------------------------------------------

fn trace(seed: u64) -> Vec<u64> {
    let (mut w, mut rng) = wind(&WindParams::gusty(0.3), seed);
    let mut out = Vec::new();
    let mut t = 0.0;
    for k in 0..60_000 {
        // A climb with varying airspeed, so every code path is hit.
        let h = 0.5 + k as f64 * 0.001;
        let v = 3.0 + (k as f64 * 1e-3).sin().abs() * 12.0;
        w.advance(t, 0.001, h, v, &mut rng);
        t += 0.001;
        if k % 7 == 0 {
            let x = w.velocity_ned_m_s(t, h);
            out.extend([x.x.to_bits(), x.y.to_bits(), x.z.to_bits()]);
        }
    }
    assert!(w.gusts_started() > 0);
    out
}

#[test]
fn same_seed_gives_bitwise_equal_wind_and_different_seeds_differ() {
    let a = trace(42);
    assert_eq!(a, trace(42));
    let b = trace(43);
    assert_ne!(a, b);
    let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
    assert!(same < a.len() / 100, "{same} of {} equal", a.len());
}
