//! The workspace's one seeded random generator: SplitMix64 (Steele, Lea and Flood, "Fast
//! splittable pseudorandom number generators", 2014; the seeding generator of Vigna's
//! xoshiro family). It is small, fast and fully determined by its seed on every platform and
//! version, which the dances (a seed gives the same dance), the thesis network's shuffles
//! (a resumed training repeats its order) and dropout masks rely on. It is not for secrets.
//!
//! Two ways to use it: a stream ([`SplitMix64`]), or counter-based ([`mix`] of a seed and an
//! index), where the number at an index depends on the seed and that index only.

/// SplitMix64's increment: 2^64 divided by the golden ratio, odd.
pub const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function: a bijective 64-bit mix in which every input bit moves every
/// output bit. `mix(seed + (i + 1) * GOLDEN_GAMMA)` is the `i`-th number of the stream
/// [`SplitMix64::new(seed)`](SplitMix64::new).
#[inline]
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The top 53 bits of `bits` as a uniform number in `[0, 1)` (every double of that grid
/// equally likely).
#[inline]
pub fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// A SplitMix64 stream.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The stream of `seed` (any value, 0 included).
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        mix(self.state)
    }

    /// The next number, uniform in `[0, 1)`.
    pub fn next_unit(&mut self) -> f64 {
        unit(self.next_u64())
    }

    /// Shuffles `items` in place (Fisher-Yates, from the last item down; the index drawn as
    /// the next number modulo the count left, whose bias is below 2^-40 for any slice that
    /// fits in memory).
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = (self.next_u64() % (i as u64 + 1)) as usize;
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference implementation's (Vigna's `splitmix64.c`) first output for seed 0.
    #[test]
    fn the_stream_of_seed_zero_starts_as_the_reference_implementations() {
        assert_eq!(SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn the_counter_form_is_the_stream() {
        let seed = 0x5EED_u64;
        let mut stream = SplitMix64::new(seed);
        for i in 0..100u64 {
            let counted = mix(seed.wrapping_add((i + 1).wrapping_mul(GOLDEN_GAMMA)));
            assert_eq!(stream.next_u64(), counted, "index {i}");
        }
    }

    #[test]
    fn units_are_in_the_unit_interval_and_spread_over_it() {
        let mut stream = SplitMix64::new(7);
        let values: Vec<f64> = (0..10_000).map(|_| stream.next_unit()).collect();
        assert!(values.iter().all(|v| (0.0..1.0).contains(v)));
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
        for decile in 0..10 {
            let lower = decile as f64 / 10.0;
            let share = values
                .iter()
                .filter(|v| (lower..lower + 0.1).contains(*v))
                .count();
            assert!((900..1100).contains(&share), "decile {decile}: {share}");
        }
        assert_eq!(unit(u64::MAX), 1.0 - f64::EPSILON / 2.0);
    }

    #[test]
    fn a_shuffle_is_a_permutation_fixed_by_the_seed() {
        let shuffled = |seed| {
            let mut items: Vec<u32> = (0..50).collect();
            SplitMix64::new(seed).shuffle(&mut items);
            items
        };
        let mut sorted = shuffled(3);
        assert_ne!(sorted, (0..50).collect::<Vec<_>>());
        assert_eq!(shuffled(3), sorted);
        assert_ne!(shuffled(4), sorted);
        sorted.sort();
        assert_eq!(sorted, (0..50).collect::<Vec<_>>());
    }
}
