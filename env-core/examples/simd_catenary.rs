//! Issue 14's moonshot, evaluated on its best candidate: the catenary tether's loads (the
//! largest single kernel of a physics step, docs/performance.md "Where a task step goes")
//! for 4 environments in the lanes of `wide::f64x4`, against the scalar
//! `QuasiStaticTether::loads` that the simulator runs. Each environment follows its own smooth
//! flight-like trajectory at 1 ms (so the Newton warm start behaves as in flight); the lanes'
//! results must equal the scalar ones bitwise, checked on every step. Prints the kernel's cost
//! per environment-step for both, the speed-up, the mean Newton iterations (scalar: per env;
//! lock-step: the slowest lane's, which every lane pays), and the plant's cost per physics
//! step in the same run (the kernel's share bounds what the step can gain, Amdahl).
//!
//! `cargo run --release -p tetherfly-core --example simd_catenary`
//! (with `RUSTFLAGS="-C target-feature=+avx2,+fma"` for 256-bit lanes; the default x86-64
//! target has SSE2 only, where `wide` runs an f64x4 as two 128-bit halves).

use std::time::Instant;

use tetherfly_core::bench::plant_cost;
use tetherfly_core::frames::{G_M_S2, Vec3};
use tetherfly_core::mission::MissionParams;
use tetherfly_core::tether::{QuasiStaticTether, TetherEnds, TetherModel, TetherParams};
use wide::f64x4;

const LANES: usize = 4;
const STEPS: usize = 200_000;
const DT_S: f64 = 1e-3;
const REPEATS: usize = 5;
/// Shortest free length used to scale the line's stiffness (m), as in the scalar kernel.
const MIN_LENGTH_M: f64 = 0.05;

/// The ends of environment `lane` at step `k`: a figure-of-eight-like orbit 40-90 m from the
/// pulley at about 20 m/s, a line paid out with 0.1-0.6 m of slack, a 4 m/s wind with gusts.
fn ends(lane: usize, k: usize) -> TetherEnds {
    let t = k as f64 * DT_S + lane as f64 * 3.7;
    let w = 0.25 + 0.03 * lane as f64;
    let (s1, c1) = (w * t).sin_cos();
    let (s2, c2) = (2.0 * w * t).sin_cos();
    let radius = 65.0 + 25.0 * s1;
    let attach = Vec3::new(radius * 0.8, 30.0 * s2, -(35.0 + 10.0 * c1));
    let attach_v = Vec3::new(20.0 * c1, 60.0 * w * c2, 10.0 * w * s1);
    let pulley = Vec3::new(0.3, 0.0, -1.2);
    let ground_path = 6.0;
    let slack = 0.35 + 0.25 * (0.7 * t).sin();
    TetherEnds {
        pulley_ned_m: pulley,
        pulley_velocity_ned_m_s: Vec3::zeros(),
        attach_ned_m: attach,
        attach_velocity_ned_m_s: attach_v,
        ground_path_m: ground_path,
        ground_path_rate_m_s: 0.0,
        unwound_m: ground_path + (attach - pulley).norm() + slack,
        unwound_rate_m_s: attach_v.dot(&(attach - pulley).normalize()),
        wind_ned_m_s: Vec3::new(-4.0 - 0.8 * (1.3 * t).sin(), 0.5, 0.0),
    }
}

type V3 = [f64x4; 3];

fn dot(a: &V3, b: &V3) -> f64x4 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn scale(a: &V3, s: f64x4) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn lanes3(v: [Vec3; LANES]) -> V3 {
    std::array::from_fn(|i| f64x4::new(std::array::from_fn(|l| v[l][i])))
}

fn lanes(v: [f64; LANES]) -> f64x4 {
    f64x4::new(v)
}

/// The scalar kernel's arithmetic, lane by lane, in the same order (so that every lane is
/// bitwise the scalar result): the tension, the force on the aircraft, and the iterations
/// the lock-step Newton solve ran.
struct LaneTether {
    p: TetherParams,
    last: f64x4,
    before: f64x4,
}

impl LaneTether {
    fn loads(&mut self, e: &[TetherEnds; LANES]) -> (f64x4, V3, u32) {
        let p = &self.p;
        let zero = f64x4::splat(0.0);
        let attach = lanes3(e.map(|x| x.attach_ned_m));
        let pulley = lanes3(e.map(|x| x.pulley_ned_m));
        let rel = sub(&attach, &pulley);
        let distance = dot(&rel, &rel).sqrt();
        let far = distance.simd_gt(f64x4::splat(1e-9));
        let dir = rel.map(|c| far.select(c / distance, zero));
        let ground_path = lanes(e.map(|x| x.ground_path_m));
        let unwound_raw = lanes(e.map(|x| x.unwound_m));
        let free_length = unwound_raw - ground_path;
        let geo = ground_path + distance;
        let rel_v = sub(
            &lanes3(e.map(|x| x.attach_velocity_ned_m_s)),
            &lanes3(e.map(|x| x.pulley_velocity_ned_m_s)),
        );
        let geo_rate = lanes(e.map(|x| x.ground_path_rate_m_s)) + dot(&rel_v, &dir);
        let unwound = unwound_raw.max(f64x4::splat(MIN_LENGTH_M));
        let line_length = free_length.max(zero);
        let v_app = sub(
            &lanes3(e.map(|x| x.wind_ned_m_s)),
            &lanes3(e.map(|x| x.attach_velocity_ned_m_s)),
        );
        let v_perp = sub(&v_app, &scale(&dir, dot(&v_app, &dir)));
        let v_perp_norm = dot(&v_perp, &v_perp).sqrt();
        let weight_per_m = [zero, zero, f64x4::splat(p.linear_density_kg_m * G_M_S2)];
        let drag_per_m = scale(
            &v_perp,
            f64x4::splat(0.5 * p.air_density_kg_m3 * p.drag_coefficient * p.diameter_m)
                * v_perp_norm
                / f64x4::splat(3.0),
        );
        let load_per_m = add(&weight_per_m, &drag_per_m);
        let q = sub(&load_per_m, &scale(&dir, dot(&load_per_m, &dir)));
        let q_perp = dot(&q, &q).sqrt();
        let sag_c = q_perp * q_perp * (distance * distance * distance) / f64x4::splat(24.0);
        let elastic_rate = f64x4::splat(p.unit_damping_n_s)
            * (geo_rate - lanes(e.map(|x| x.unwound_rate_m_s)))
            / unwound;
        let (t, iterations) = self.tension(unwound, geo, sag_c);
        self.before = self.last;
        self.last = t;
        let ea = f64x4::splat(p.axial_stiffness_n);
        let elastic_share =
            (unwound / ea) / (unwound / ea + f64x4::splat(2.0) * sag_c / (t * t * t));
        let tension = (t + elastic_share * elastic_rate).max(zero);
        let weight = scale(&weight_per_m, f64x4::splat(0.5) * line_length);
        let drag = scale(
            &v_perp,
            f64x4::splat(0.125)
                * f64x4::splat(p.air_density_kg_m3)
                * f64x4::splat(p.drag_coefficient)
                * f64x4::splat(p.diameter_m)
                * line_length
                * v_perp_norm,
        );
        let force = add(&add(&scale(&dir.map(|c| -c), tension), &weight), &drag);
        (tension, force, iterations)
    }

    /// The safeguarded Newton solve of every lane, in lock-step: a lane that has converged
    /// keeps its root while the others iterate.
    fn tension(&self, unwound: f64x4, geo: f64x4, sag_c: f64x4) -> (f64x4, u32) {
        let zero = f64x4::splat(0.0);
        let inv_ea = f64x4::splat(1.0) / f64x4::splat(self.p.axial_stiffness_n);
        let slack = unwound - geo;
        let (last, before) = (self.last, self.before);
        let warm2 = last.simd_gt(zero) & before.simd_gt(zero);
        let warm1 = last.simd_gt(zero);
        let cold = slack.simd_gt(zero).select(
            (sag_c / slack).sqrt(),
            -slack / (unwound * inv_ea) + f64x4::splat(1e-6),
        );
        let mut t = warm2.select(
            (f64x4::splat(2.0) * last - before).max(f64x4::splat(0.5) * last),
            warm1.select(last, cold),
        );
        let mut done = f64x4::splat(0.0).simd_gt(f64x4::splat(1.0));
        let mut iterations = 0;
        while iterations < 50 && !done.all() {
            iterations += 1;
            let inv_t = f64x4::splat(1.0) / t;
            let sag_inv_t2 = sag_c * inv_t * inv_t;
            let g = unwound * (f64x4::splat(1.0) + t * inv_ea) - geo - sag_inv_t2;
            let slope = unwound * inv_ea + f64x4::splat(2.0) * sag_inv_t2 * inv_t;
            let next = (t - g / slope).max(f64x4::splat(0.1) * t);
            let converged = (next - t).abs().simd_le(f64x4::splat(1e-6) * t);
            t = done.select(t, next);
            done |= converged;
        }
        (t, iterations)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = TetherParams {
        model: TetherModel::Catenary,
        ..TetherParams::default()
    };
    // The inputs, precomputed so that both paths time only the kernel.
    let inputs: Vec<[TetherEnds; LANES]> = (0..STEPS)
        .map(|k| std::array::from_fn(|lane| ends(lane, k)))
        .collect();
    let mut scalar_s = Vec::new();
    let mut lanes_s = Vec::new();
    let mut mismatches = 0usize;
    let mut lock_step_iterations = 0u64;
    for _ in 0..REPEATS {
        let mut scalar: Vec<QuasiStaticTether> = (0..LANES)
            .map(|_| QuasiStaticTether::new(&params))
            .collect::<Result<_, _>>()?;
        let mut out = vec![[(0.0, Vec3::zeros()); LANES]; STEPS];
        let started = Instant::now();
        // As the simulator runs them: one env's steps after the other's (the out-of-order
        // core cannot overlap two envs' Newton solves, as it could in a step-major loop).
        for (lane, tether) in scalar.iter_mut().enumerate() {
            for (e, o) in inputs.iter().zip(out.iter_mut()) {
                let l = tether.loads(&e[lane]);
                o[lane] = (l.tension_n, l.force_on_aircraft_ned_n);
            }
        }
        scalar_s.push(started.elapsed().as_secs_f64());
        let mut simd = LaneTether {
            p: params.clone(),
            last: f64x4::splat(0.0),
            before: f64x4::splat(0.0),
        };
        let mut lane_out = Vec::with_capacity(STEPS);
        lock_step_iterations = 0;
        let started = Instant::now();
        for e in &inputs {
            let (t, f, n) = simd.loads(e);
            lock_step_iterations += u64::from(n);
            lane_out.push((t, f));
        }
        lanes_s.push(started.elapsed().as_secs_f64());
        mismatches = out
            .iter()
            .zip(&lane_out)
            .map(|(o, (t, f))| {
                let (t, f) = (t.to_array(), f.map(|c| c.to_array()));
                (0..LANES)
                    .filter(|&l| {
                        o[l].0.to_bits() != t[l].to_bits()
                            || (0..3).any(|i| o[l].1[i].to_bits() != f[i][l].to_bits())
                    })
                    .count()
            })
            .sum();
    }
    scalar_s.sort_by(f64::total_cmp);
    lanes_s.sort_by(f64::total_cmp);
    let per = (STEPS * LANES) as f64;
    let (scalar_ns, lanes_ns) = (
        scalar_s[REPEATS / 2] / per * 1e9,
        lanes_s[REPEATS / 2] / per * 1e9,
    );
    // The plant's cost per physics step in the same run (the default model in flight).
    let flight = plant_cost::record_flight(&MissionParams::preset("front")?, 0, 30.0, 20.0)?;
    let plant = plant_cost::time_plant(&flight)?;
    let plant_ns =
        plant.wall_s / (flight.inputs.len() as f64 * flight.steps_per_sample as f64) * 1e9;
    println!(
        "# {LANES} envs x {STEPS} steps, median of {REPEATS}; lanes: wide::f64x4 ({})",
        if cfg!(target_feature = "avx") {
            "AVX, 256-bit"
        } else {
            "SSE2, two 128-bit halves"
        }
    );
    println!("catenary_scalar_ns_per_env_step: {scalar_ns:.1}");
    println!("catenary_lanes_ns_per_env_step: {lanes_ns:.1}");
    println!("catenary_lanes_speedup: {:.2}", scalar_ns / lanes_ns);
    println!(
        "catenary_lock_step_iterations: {:.2}",
        lock_step_iterations as f64 / STEPS as f64
    );
    println!("catenary_lanes_bitwise_mismatches: {mismatches}");
    println!("plant_ns_per_physics_step: {plant_ns:.1}");
    // The step's other kernels call libm; `wide` computes these functions its own way.
    let n = 100_000;
    let mismatches = |f: fn(f64x4, f64x4) -> f64x4, g: fn(f64, f64) -> f64| {
        (0..n)
            .filter(|&i| {
                let x = -3.0 + 6.0 * (i as f64 / n as f64);
                let y = 0.37 + 0.5 * (i as f64 * 1e-3).sin();
                f(f64x4::splat(y), f64x4::splat(x)).to_array()[0].to_bits() != g(y, x).to_bits()
            })
            .count()
    };
    println!(
        "# wide against glibc over {n} arguments in [-3, 3], results not bitwise equal: atan2 \
         {}, exp {}, cosh {}, ln {}",
        mismatches(|y, x| y.atan2(x), f64::atan2),
        mismatches(|_, x| x.exp(), |_, x| x.exp()),
        mismatches(|_, x| x.cosh(), |_, x| x.cosh()),
        mismatches(|y, _| y.ln(), |y, _| y.ln()),
    );
    let share = scalar_ns / plant_ns;
    println!(
        "# the kernel alone is {:.0} % of a physics step here; with its lanes' speed-up the \
         step would gain at most {:.2}x (Amdahl), before the cost of gathering 4 envs' state \
         into lanes",
        100.0 * share,
        1.0 / (1.0 - share + share * lanes_ns / scalar_ns)
    );
    Ok(())
}
