use super::*;
use crate::task::{FIGURE_EIGHT_ID, task_config};

fn small() -> OverheadOptions {
    OverheadOptions {
        episodes: 1,
        batch_envs: vec![2],
        rounds: 1,
        env_steps_per_round: 4,
    }
}

#[test]
fn the_plant_reference_flies_the_episode_from_its_first_state() {
    let mut params = task_config(FIGURE_EIGHT_ID, "{}").unwrap();
    params.episode_duration_s = 5.0;
    let run = measure_overhead(&params, &small()).unwrap();
    let e = run.episodes[0];
    assert!(e.same_start, "{e:?}");
    // Both flights stay airborne: the figures are flight's, not a wreck's.
    assert!(e.min_altitude_m.iter().all(|h| *h > 10.0), "{e:?}");
    assert!((e.sim_s - 5.0).abs() < 1e-9 && e.reset_sim_s > 1.0, "{e:?}");
    let names: Vec<String> = run.figures().into_iter().map(|(n, _)| n).collect();
    for name in [
        "task_over_plant",
        "reset_over_plant",
        "batch_over_plant_2t_2",
        "batch_scaling_2t_2",
    ] {
        assert!(names.iter().any(|n| n == name), "{name} in {names:?}");
    }
    assert!(run.figures().iter().all(|(_, v)| v.is_finite() && *v > 0.0));
}

#[test]
fn zero_counts_are_refused_by_name() {
    let params = task_config(FIGURE_EIGHT_ID, "{}").unwrap();
    for field in ["episodes", "rounds", "env_steps_per_round"] {
        let mut opts = small();
        match field {
            "episodes" => opts.episodes = 0,
            "rounds" => opts.rounds = 0,
            _ => opts.env_steps_per_round = 0,
        }
        let err = measure_overhead(&params, &opts).unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
}

#[test]
fn the_median_is_the_middle_value() {
    assert_eq!(median([3.0, 1.0, 2.0].into_iter()), 2.0);
    assert!(median(std::iter::empty()).is_nan());
}
