//! Prints a mission's main signals every `stride` samples (debugging aid).
//!
//! `cargo run --release -p tetherfly-core --example trace -- [wind] [seconds] [seed] [stride]
//! ['<json patch>' [prototype]]` (the patch as in `common/patch.rs`; `prototype` for the
//! prototype's sensor noise).

#[path = "common/patch.rs"]
mod patch;

use tetherfly_core::mission::run_mission;
use tetherfly_core::sensors::SensorParams;

fn main() -> Result<(), patch::BoxError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let wind = args.first().map_or("calm", String::as_str);
    let patch = serde_json::from_str(args.get(4).map_or("{}", String::as_str))?;
    let mut params = patch::preset_with_patch(wind, &patch)?;
    if args.get(5).is_some_and(|s| s == "prototype") {
        params.sim.sensors = SensorParams::prototype();
    }
    params.duration_s = args.get(1).map_or(Ok(30.0), |s| s.parse())?;
    let seed: u64 = args.get(2).map_or(Ok(0), |s| s.parse())?;
    let stride: usize = args.get(3).map_or(Ok(5), |s| s.parse())?;
    let log = run_mission(&params, seed)?;
    println!(
        "{:>6} {:>2} {:>7} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}",
        "t",
        "ph",
        "X",
        "Y",
        "Z",
        "Va",
        "Va_r",
        "roll",
        "rl_r",
        "ptch",
        "pt_r",
        "alpha",
        "ail",
        "elev",
        "thr",
        "T_n",
        "L_fr",
        "dist",
        "x_s",
        "v_w",
        "v_wr"
    );
    for r in log.records.iter().step_by(stride) {
        println!(
            "{:6.2} {:2} {:7.2} {:7.2} {:6.2} {:6.2} {:6.2} {:6.1} {:6.1} {:6.1} {:6.1} {:6.1} {:6.1} {:6.1} {:6.2} {:6.2} {:6.2} {:6.2} {:6.3} {:6.2} {:6.2}",
            r.t_s,
            r.phase,
            r.position_xyz_m[0],
            r.position_xyz_m[1],
            r.position_xyz_m[2],
            r.airspeed_m_s,
            r.airspeed_ref_m_s,
            r.roll_rad.to_degrees(),
            r.roll_ref_rad.to_degrees(),
            r.pitch_rad.to_degrees(),
            r.pitch_ref_rad.to_degrees(),
            r.alpha_rad.to_degrees(),
            r.aileron_rad.to_degrees(),
            r.elevator_rad.to_degrees(),
            r.thrust_n,
            r.tether_tension_n,
            r.tether_length_m,
            r.distance_m,
            r.spring_compression_m,
            r.winch_speed_m_s,
            r.winch_speed_ref_m_s
        );
    }
    println!("{:?}", log.events);
    Ok(())
}
