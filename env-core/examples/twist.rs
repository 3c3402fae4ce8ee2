//! The comparison behind the tether twist's definition (docs/model.md, "Tether twist"): on the
//! reference's paper flights and on circling flights, the net twist at the end and the largest
//! |twist| (turns) by three candidate definitions, each an unwrapped angle over 2 pi:
//!
//! - `yaw`: the heading psi ([`TwistCounter`], the core's definition);
//! - `course`: the course over ground atan2(Y', X') (eq. 20);
//! - `line`: the aircraft's rotation about the line: the angle of its nose, projected on the
//!   plane normal to the line (slide pulley to aircraft), from the projection of the vertical.
//!
//! `cargo run --release -p tetherfly-core --example twist -- [seeds]`

use rayon::prelude::*;
use tetherfly_core::metrics::TwistCounter;
use tetherfly_core::mission::{MissionParams, run_mission};
use tetherfly_core::sensors::SensorParams;
use tetherfly_core::task::{TaskEnv, task_config};
use tetherfly_core::telemetry::Record;

/// The nose's angle about the line, from the vertical's projection (rad); NaN where the nose
/// or the vertical is (nearly) along the line.
fn line_angle_rad(r: &Record) -> f64 {
    let d: Vec<f64> = (0..3)
        .map(|i| r.position_xyz_m[i] - r.pulley_xyz_m[i])
        .collect();
    let n_d = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    let e = [d[0] / n_d, d[1] / n_d, d[2] / n_d];
    let (st, ct) = r.pitch_rad.sin_cos();
    let (sp, cp) = r.yaw_rad.sin_cos();
    let nose = [ct * cp, ct * sp, st];
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    // The vertical's projection (up) and the line x up (side) span the plane normal to e.
    let up = [-e[2] * e[0], -e[2] * e[1], 1.0 - e[2] * e[2]];
    let side = [
        e[1] * up[2] - e[2] * up[1],
        e[2] * up[0] - e[0] * up[2],
        e[0] * up[1] - e[1] * up[0],
    ];
    let (x, y) = (dot(&nose, &up), dot(&nose, &side));
    if n_d < 1.0 || x.hypot(y) < 1e-3 * dot(&up, &up).sqrt() {
        f64::NAN
    } else {
        y.atan2(x)
    }
}

/// (net, largest |.|) of the three definitions over the records in flight.
fn twists(records: &[Record], launch_course_rad: f64) -> [(f64, f64); 3] {
    let mut yaw = TwistCounter::new(launch_course_rad);
    let mut course = TwistCounter::new(launch_course_rad);
    let mut line: Option<TwistCounter> = None;
    for r in records.iter().filter(|r| !r.on_slide) {
        yaw.push(r.yaw_rad);
        course.push(r.course_rad);
        let a = line_angle_rad(r);
        if a.is_finite() {
            line.get_or_insert_with(|| TwistCounter::new(a)).push(a);
        }
    }
    let line = line.unwrap_or(TwistCounter::new(0.0));
    [yaw, course, line].map(|c| (c.turns(), c.max_abs_turns()))
}

fn print_summary(label: &str, rows: &[[(f64, f64); 3]]) {
    let mut line = format!("{label:24}");
    for (k, name) in ["yaw", "course", "line"].iter().enumerate() {
        let net_max = rows.iter().map(|r| r[k].0.abs()).fold(0.0, f64::max);
        let abs_max = rows.iter().map(|r| r[k].1).fold(0.0, f64::max);
        let net_mean = rows.iter().map(|r| r[k].0).sum::<f64>() / rows.len() as f64;
        line += &format!(
            " | {name:6} net mean {net_mean:+6.2} |net| max {net_max:5.2} |twist| max {abs_max:5.2}"
        );
    }
    println!("{line}");
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds: u64 = std::env::args().nth(1).map_or(Ok(14), |s| s.parse())?;
    println!("the reference's paper flights (120 s, seeds 0..{seeds}):");
    for preset in ["calm", "front", "side", "gusty"] {
        for (sname, sensors) in [
            ("ideal", SensorParams::default()),
            ("prototype", SensorParams::prototype()),
        ] {
            let mut params = MissionParams::preset(preset)?;
            params.sim.sensors = sensors;
            params.duration_s = 120.0;
            let course = params.sim.takeoff_course_rad;
            let rows: Vec<[(f64, f64); 3]> = (0..seeds)
                .into_par_iter()
                .map(|s| run_mission(&params, s).map(|log| twists(&log.records, course)))
                .collect::<Result<_, _>>()?;
            print_summary(&format!("{preset} {sname}"), &rows);
        }
    }
    println!("circling: FigureEight-v1, a constant guidance action from the safe altitude:");
    for (label, roll) in [("left circle", -0.4f32), ("right circle", 0.4)] {
        for wind in ["calm", "front", "gusty"] {
            let p = task_config(
                "tetherfly/FigureEight-v1",
                &format!(r#"{{"wind": "{wind}", "envelope": {{"max_twist_turns": 1000}}}}"#),
            )?;
            let course = p.mission.sim.takeoff_course_rad;
            let mut env = TaskEnv::new(&p, 0)?;
            env.reset(Some(7))?;
            let mut records = vec![env.telemetry().ok_or("no episode")?];
            let mut end = "truncated";
            loop {
                let out = env.step(&[roll, -0.25, 0.0])?;
                records.push(env.telemetry().ok_or("no episode")?);
                if out.terminated || out.truncated {
                    end = out.termination.map_or(end, |c| c.name());
                    break;
                }
            }
            let t = records.last().map_or(0.0, |r| r.t_s) - records[0].t_s;
            print_summary(
                &format!("{label} {wind} ({t:.0} s, {end})"),
                &[twists(&records, course)],
            );
        }
    }
    Ok(())
}
