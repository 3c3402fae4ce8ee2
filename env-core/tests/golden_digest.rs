//! The golden digest: a fingerprint of the numbers the model produces, tied to
//! [`MODEL_VERSION`]. It fails when a change moves any number (physics, controller, task,
//! observation, reward, termination) without a version bump, so that results users compare
//! (benchmark tables, shipped models) are never silently invalidated.
//!
//! What it covers: 30 s missions in every wind preset with the prototype's sensor noise (6-DOF)
//! and one on the simplified plant, and task episodes of both ids in both action modes on both
//! plants with random wind, noisy sensors and the ground-station observation. Each scenario's
//! numbers are read by name (not by struct layout), so a refactor that renames or reorders
//! fields keeps the digest; only a change of the values moves it.
//!
//! When the numbers move for a documented reason: bump `MODEL_VERSION` in `env-core/src/lib.rs`
//! and append `(new version, new digest)` to [`HISTORY`] (the failure message prints it).
//! Floating point here is IEEE-754 on x86_64 with the platform's libm (glibc): a different libm
//! may move the last bits, which this test would report as well.
#![allow(clippy::unwrap_used)]

use rand::Rng;
use tetherfly_core::MODEL_VERSION;
use tetherfly_core::mission::{MissionParams, run_mission};
use tetherfly_core::rng::sim_rng;
use tetherfly_core::sensors::SensorParams;
use tetherfly_core::sim::PlantKind;
use tetherfly_core::task::PolicyState;
use tetherfly_core::task::{
    COORDINATED_FIGURE_EIGHT_ID, FIGURE_EIGHT_ID, LANDING_ID, ReferencePolicy,
    TAKEOFF_FIGURE_EIGHT_ID, TAKEOFF_FLY_LAND_ID, TaskEnv, task_config,
};

/// (model version, combined digest), oldest first. Append only.
const HISTORY: &[(u32, u64)] = &[
    (1, 0x1e02_606c_029b_de1e),
    // 2: issue 13, the paper's conditions: the wind presets at 3.5 m/s at 50 m with gusts
    // (and the tasks' random wind), the motor's thrust curve (14 N static, the command
    // saturating on the motor), the ground-station law's thresholds, rates and reel-in speed,
    // the 0.1 kg carriage; the log law evaluated with one logarithm.
    (2, 0xe905_4d98_be3a_6850),
    // 3: issue 15, tether twist in the tasks: the observation's `twist` component (index 24;
    // the ground station's signals move to 25-27), the reward's `twist` term and the
    // `twist_limit` termination; issue 16, the simulation's clock from the integer step count
    // (steps / 1000 Hz) in place of a running sum of dt: the times the wind's gusts and
    // turbulence, the launch and the events read move by ulps (a sum of 0.001 s had drifted to
    // 3.6799999999997057 at 3.68 s), and the chaotic flight carries the ulps on.
    (3, 0xbe39_cd8a_0e13_9466),
    // 4: issue 17, the landing: the plant's spoiler (a fourth input, zero outside the landing:
    // the figure-of-eight and mission scenarios' digests are version 3's), the landing
    // guidance's speed brake, outbound orbit and aim point beyond the waiting cradle, the
    // `prototype_rtk` sensors; and the digest covers the coordinated and landing tasks from
    // here on (before, the landing tasks' numbers moved without a version: the take-off-course
    // final of 2026-12-17 changed them under version 3).
    (4, 0xc902_96e5_9ad4_2781),
    // 5: issue 17, the landing guidance's flare starts its flight-path integral at the final's
    // pitch reference (bumpless; before, the stale integral of the approach made the flare's
    // first reference jump by -10..+9 degrees): the landing tasks' guidance scenarios move,
    // the figure-of-eight, mission and surfaces scenarios keep version 4's digests.
    (5, 0xf021_0abc_e7fe_9262),
    // 6: issue 17, the prototype's own sensors: the landing guidance reads the altitude and the
    // climb rate through a vertical navigation filter designed for the sensors
    // (`navigation.rs`; none with ideal sensors), and the landing link carries the aircraft's
    // estimate 0.1 s late instead of the true state; the reference policy's state grows to 17.
    // Only the landing tasks' scenarios move: the figure-of-eight, mission and coordinated
    // scenarios keep version 5's digests (checked against main's table).
    (6, 0xa16f_3780_6125_80e2),
];

/// FNV-1a, 64 bit: tiny, stable and good enough to detect any change of the inputs.
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for x in b {
            self.0 ^= u64::from(*x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64(&mut self, x: f64) {
        self.bytes(&x.to_bits().to_le_bytes());
    }
    fn f32(&mut self, x: f32) {
        self.bytes(&x.to_bits().to_le_bytes());
    }
    fn all(&mut self, xs: &[f64]) {
        xs.iter().for_each(|x| self.f64(*x));
    }
}

fn mission_digest(preset: &str, plant: PlantKind, seed: u64) -> u64 {
    let mut p = MissionParams::preset(preset).unwrap();
    p.sim.plant = plant;
    p.sim.sensors = SensorParams::prototype();
    p.duration_s = 30.0;
    let log = run_mission(&p, seed).unwrap();
    let mut h = Fnv::new();
    for r in &log.records {
        h.all(&[r.t_s]);
        h.all(&r.position_xyz_m);
        h.all(&r.velocity_xyz_m_s);
        h.all(&[
            r.roll_rad,
            r.roll_ref_rad,
            r.pitch_rad,
            r.pitch_ref_rad,
            r.yaw_rad,
            r.course_ref_rad,
            r.altitude_ref_m,
            r.airspeed_m_s,
            r.airspeed_ref_m_s,
            r.alpha_rad,
            r.aileron_rad,
            r.elevator_rad,
            r.thrust_n,
            r.thrust_cmd_n,
            r.tether_tension_n,
            r.tether_length_m,
            r.tether_out_m,
            r.spring_compression_m,
            r.winch_speed_m_s,
            r.winch_speed_ref_m_s,
            r.slide_position_m,
            r.slide_speed_m_s,
        ]);
        h.all(&r.wind_xyz_m_s);
        h.bytes(&[r.phase, r.active_target as u8, u8::from(r.on_slide)]);
    }
    let e = &log.events;
    for t in [
        e.plant.launch_s,
        e.plant.liftoff_s,
        e.plant.crash_s,
        e.plant.stall_s,
        e.takeoff_detected_s,
        e.safe_altitude_s,
        e.figure_eight_s,
    ] {
        h.f64(t.unwrap_or(-1.0));
    }
    h.0
}

/// An episode of `steps` decisions: the reference policy's actions (guidance) or seeded random
/// ones (surfaces), with everything the step returns. `landing`: the task's every reward term
/// (the figure-of-eight tasks' last two, `cross_track` and `landing`, are zero, asserted, and
/// not hashed: hashing them would have moved the digest without a number moving).
fn task_digest(id: &str, options: &str, env_seed: u64, steps: usize) -> u64 {
    let p = task_config(id, options).unwrap();
    let mut env = TaskEnv::new(&p, env_seed).unwrap();
    let policy = ReferencePolicy::new(&p).unwrap();
    let guidance = options.contains("guidance");
    let landing = [LANDING_ID, TAKEOFF_FLY_LAND_ID].contains(&id);
    let mut h = Fnv::new();
    let mut rng = sim_rng(env_seed ^ 0x5eed);
    let mut state = [PolicyState::default()];
    let mut start = true;
    let mut action = vec![0.0f32; env.action_dim()];
    env.reset(None).unwrap();
    for _ in 0..steps {
        env.observation().iter().for_each(|x| h.f32(*x));
        if guidance {
            policy
                .predict(env.observation(), &mut state, Some(&[start]), &mut action)
                .unwrap();
        } else {
            action
                .iter_mut()
                .for_each(|a| *a = rng.random_range(-0.5f32..=0.5));
        }
        start = false;
        let out = env.step(&action).unwrap();
        h.f64(out.reward);
        let terms = out.terms.as_array();
        if landing {
            h.all(&terms);
        } else {
            assert!(out.terms.cross_track == 0.0 && out.terms.landing == 0.0);
            h.all(&terms[..8]);
        }
        h.f64(out.t_s);
        h.bytes(&[
            u8::from(out.terminated),
            u8::from(out.truncated),
            out.phase.code(),
            out.active_target.sign() as i8 as u8,
            out.termination.map_or(255, |c| c as u8),
        ]);
        if out.terminated || out.truncated {
            env.reset(None).unwrap();
            start = true;
        }
    }
    h.0
}

#[test]
fn the_numbers_match_the_model_version() {
    let mut scenarios: Vec<(String, u64)> = Vec::new();
    for preset in ["calm", "front", "side", "gusty"] {
        scenarios.push((
            format!("mission {preset} 6dof"),
            mission_digest(preset, PlantKind::SixDof, 3),
        ));
    }
    scenarios.push((
        "mission gusty simplified".into(),
        mission_digest("gusty", PlantKind::Simplified, 5),
    ));
    let noisy = r#""sensors": "prototype", "observe_ground_station": true, "wind": "random""#;
    // The landing suite's sensors; calm air for a landing (the latch and the bonus), the
    // random wind for a miss.
    let rtk_calm = r#""sensors": "prototype_rtk", "wind": "calm""#;
    let rtk_wind = r#""sensors": "prototype_rtk", "wind": "random""#;
    for (id, mode, plant, steps, conditions) in [
        (FIGURE_EIGHT_ID, "guidance", "6dof", 400, noisy),
        (FIGURE_EIGHT_ID, "surfaces", "6dof", 200, noisy),
        (FIGURE_EIGHT_ID, "guidance", "simplified", 300, noisy),
        (TAKEOFF_FIGURE_EIGHT_ID, "guidance", "6dof", 400, noisy),
        (COORDINATED_FIGURE_EIGHT_ID, "guidance", "6dof", 400, noisy),
        // From the landing order to the latch or the miss (50 Hz decisions: 50 s).
        (LANDING_ID, "guidance", "6dof", 2500, rtk_calm),
        (LANDING_ID, "guidance", "6dof", 2500, rtk_wind),
        (LANDING_ID, "surfaces", "6dof", 200, rtk_wind),
    ] {
        let options = format!(r#"{{"action_mode": "{mode}", "plant": "{plant}", {conditions}}}"#);
        scenarios.push((
            format!("task {id} {mode} {plant} {conditions}"),
            task_digest(id, &options, 21, steps),
        ));
    }
    let mut combined = Fnv::new();
    for (_, d) in &scenarios {
        combined.bytes(&d.to_le_bytes());
    }
    let table: String = scenarios
        .iter()
        .map(|(name, d)| format!("\n  {d:#018x}  {name}"))
        .collect();

    let versions: Vec<u32> = HISTORY.iter().map(|(v, _)| *v).collect();
    assert!(
        versions.windows(2).all(|w| w[0] < w[1]),
        "HISTORY versions must increase: {versions:?}"
    );
    let (last_version, last_digest) = *HISTORY.last().unwrap();
    assert_eq!(
        last_version, MODEL_VERSION,
        "HISTORY's last entry must be the current MODEL_VERSION"
    );
    assert!(
        HISTORY[..HISTORY.len() - 1]
            .iter()
            .all(|(_, d)| *d != last_digest),
        "a new model version must come with new numbers"
    );
    assert_eq!(
        combined.0,
        last_digest,
        "the model's numbers moved (combined digest {:#018x}, expected {last_digest:#018x} for \
         MODEL_VERSION {MODEL_VERSION}). If the change is intended and documented, bump \
         MODEL_VERSION and append ({}, {:#018x}) to HISTORY. Scenarios:{table}",
        combined.0,
        MODEL_VERSION + 1,
        combined.0
    );
}
