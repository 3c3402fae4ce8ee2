//! What the landing guidance reads against the truth: the height above the deck and the sink
//! rate, true and as the guidance sees them (the GNSS's, or its vertical navigation filter's),
//! where the flare triggers and where the rollout begins, over the cycle's seeds.
//!
//! cargo run --release -p tetherfly-core --example landing_sensing -- <sensors> [seeds] [wind...]
//!
//! `sensors` is a preset name (ideal, prototype, prototype_rtk), or `TETHERFLY_SENSORS` a JSON
//! `SensorParams` (one error source at a time); `TETHERFLY_RAW=1` takes the filter out (the guidance reads the GNSS as it comes). Prints per wind the median and p90 of
//! |seen - true| for the height and the sink at the flare's trigger, the true height where the
//! guidance enters the rollout, and the outcomes.

use tetherfly_core::controller::Phase;
use tetherfly_core::landing::{Cycle, CycleParams};
use tetherfly_core::sensors::SensorParams;
use tetherfly_core::sim::Contact;

fn quantiles(mut v: Vec<f64>) -> String {
    if v.is_empty() {
        return "-".into();
    }
    v.sort_by(f64::total_cmp);
    let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
    format!("p10 {:+.3} p50 {:+.3} p90 {:+.3}", q(0.1), q(0.5), q(0.9))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let sensors = args.get(1).map_or("prototype", String::as_str);
    let seeds: u64 = args.get(2).map_or(Ok(10), |s| s.parse())?;
    let winds: Vec<&str> = if args.len() > 3 {
        args[3..].iter().map(String::as_str).collect()
    } else {
        vec!["calm", "front", "side", "gusty"]
    };
    let raw = std::env::var("TETHERFLY_RAW").is_ok();
    let first: u64 = std::env::var("TETHERFLY_CYCLE_FIRST_SEED").map_or(Ok(1), |s| s.parse())?;
    for wind in winds {
        let mut p = CycleParams::preset(wind)?;
        p.mission.sim.sensors = match std::env::var("TETHERFLY_SENSORS") {
            // A JSON SensorParams in place of the preset (for one error source at a time).
            Ok(json) => serde_json::from_str(&json)?,
            Err(_) => SensorParams::preset(sensors)?,
        };
        let mut lp = p.landing_params();
        if raw {
            lp.vertical_filter = None;
        }
        p.landing = Some(lp);
        let z_td = lp.touchdown_xyz_m[2];
        if let Some(f) = lp.vertical_filter {
            let s = &p.mission.sim.sensors;
            let [z, w] = tetherfly_core::navigation::predicted_error_sd(
                f.time_constant_s,
                s.position_noise_m,
                s.accel_noise_m_s2,
            );
            println!(
                "filter: tau {:.2} s, predicted scatter {z:.3} m, {w:.3} m/s",
                f.time_constant_s
            );
        }
        let (mut dh, mut dw, mut h_flare, mut h_rollout) = (vec![], vec![], vec![], vec![]);
        // Every sample of the final: the scatter of what the guidance reads, unconditioned.
        let (mut final_dh, mut final_dw) = (vec![], vec![]);
        let mut outcomes = std::collections::BTreeMap::<String, u32>::new();
        for seed in first..first + seeds {
            let mut c = Cycle::new(&p, seed)?;
            let samples = (p.mission.duration_s / 0.02).round() as usize;
            let mut before = Phase::WaitingOnSlide;
            for _ in 0..samples {
                // The truth at the sample's measurement, which opens it.
                let truth = c.sim().true_measurements();
                c.sample()?;
                let phase = c.landing_guidance().phase();
                let seen = c.landing_guidance().vertical_estimate().map_or(
                    (
                        c.measured().position_xyz_m[2],
                        c.measured().velocity_xyz_m_s[2],
                    ),
                    |e| (e.altitude_m, e.climb_rate_m_s),
                );
                if c.landing() && phase == Phase::LandingFinal {
                    final_dh.push(seen.0 - truth.position_xyz_m[2]);
                    final_dw.push(seen.1 - truth.velocity_xyz_m_s[2]);
                }
                if c.landing() && phase != before {
                    let h_true = truth.position_xyz_m[2] - z_td;
                    match phase {
                        Phase::LandingFlare => {
                            dh.push(seen.0 - truth.position_xyz_m[2]);
                            dw.push(seen.1 - truth.velocity_xyz_m_s[2]);
                            h_flare.push(h_true);
                        }
                        Phase::LandingRollout => h_rollout.push(h_true),
                        _ => {}
                    }
                    before = phase;
                }
                if c.outcome().is_some() || c.sim().contact() == Contact::Crashed {
                    break;
                }
            }
            let r = c.report();
            let key = match (r.outcome, r.cause) {
                (Some(o), Some(cause)) => format!("{}:{cause}", o.name()),
                (Some(o), None) => o.name().to_string(),
                (None, _) => "undecided".into(),
            };
            *outcomes.entry(key).or_default() += 1;
        }
        println!(
            "{sensors}{} {wind}: {outcomes:?}",
            if raw { " (raw GNSS)" } else { "" }
        );
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
        println!(
            "  in the final: rms seen - true {:.3} m, {:.3} m/s",
            rms(&final_dh),
            rms(&final_dw)
        );
        println!("  at the flare: seen - true height (m) {}", quantiles(dh));
        println!("                seen - true climb (m/s) {}", quantiles(dw));
        println!("                true height (m) {}", quantiles(h_flare));
        println!("  at the rollout: true height (m) {}", quantiles(h_rollout));
    }
    Ok(())
}
