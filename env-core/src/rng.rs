//! The one seeded, portable random generator of a simulation.
//!
//! PCG64 (rand_pcg) is specified bit for bit and does not change between rand versions, unlike
//! `StdRng`; every random draw of a simulation (turbulence, gusts, sensor noise) comes from the
//! one instance that the simulation owns, in a fixed order, so that the same seed gives bitwise
//! the same trajectory on any machine, thread count or batch layout.

use rand::SeedableRng;

/// The generator type of every simulation.
pub type SimRng = rand_pcg::Pcg64;

/// A generator from a 64-bit seed (expanded by `seed_from_u64`'s PCG32 stream, stable by spec).
pub fn sim_rng(seed: u64) -> SimRng {
    SimRng::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn same_seed_same_stream_different_seed_different_stream() {
        let a: Vec<u64> = (0..4)
            .map({
                let mut r = sim_rng(7);
                move |_| r.random()
            })
            .collect();
        let b: Vec<u64> = (0..4)
            .map({
                let mut r = sim_rng(7);
                move |_| r.random()
            })
            .collect();
        let c: Vec<u64> = (0..4)
            .map({
                let mut r = sim_rng(8);
                move |_| r.random()
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn stream_is_pinned() {
        // Pins the generator: if a dependency update changed the stream, every recorded
        // trajectory and benchmark seed would silently change meaning.
        let mut r = sim_rng(0);
        let first: u64 = r.random();
        assert_eq!(first, PINNED_FIRST_DRAW_SEED0);
    }

    const PINNED_FIRST_DRAW_SEED0: u64 = 2_354_861_276_966_075_475;
}
