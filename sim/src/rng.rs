//! A tiny deterministic pseudo-random generator for the scenario generator,
//! the prediction noise and the ML stand-in: SplitMix64 for integers and uniforms, and the
//! Box-Muller transform for standard normals. Not cryptographic; its only
//! promise is that the same seed gives the same stream on every host.

/// The SplitMix64 increment (the golden-ratio constant).
const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

/// One SplitMix64 output for an arbitrary 64-bit state: a stateless
/// avalanche hash, used to derive independent values from (seed, index).
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(GOLDEN);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A uniform in [0, 1) derived from (seed, index) without any stream state:
/// the same pair always gives the same value.
pub fn hash_uniform(seed: u64, index: u64) -> f64 {
    to_unit(mix64(
        mix64(seed) ^ index.wrapping_mul(0xd6e8_feb8_6659_fd93),
    ))
}

/// The top 53 bits of `z` as a uniform in [0, 1).
fn to_unit(z: u64) -> f64 {
    (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// SplitMix64 stream with a cached second Box-Muller normal.
#[derive(Clone, Debug, PartialEq)]
pub struct Rng {
    /// Generator state.
    state: u64,
    /// The second normal of the last Box-Muller pair, if not yet returned.
    spare: Option<f64>,
}

impl Rng {
    /// A generator seeded with `seed` (any value, zero included).
    pub fn new(seed: u64) -> Rng {
        Rng {
            state: seed,
            spare: None,
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let out = mix64(self.state);
        self.state = self.state.wrapping_add(GOLDEN);
        out
    }

    /// A uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        to_unit(self.next_u64())
    }

    /// A uniform in [lo, hi).
    pub fn uniform_in(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// A uniform integer in [lo, hi] (inclusive; `lo` when hi <= lo).
    pub fn range(&mut self, lo: u32, hi: u32) -> u32 {
        if hi <= lo {
            return lo;
        }
        lo + (self.next_u64() % u64::from(hi - lo + 1)) as u32
    }

    /// A standard normal (mean 0, variance 1), by Box-Muller.
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1] keeps the logarithm finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_normals_are_standard() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let mut c = Rng::new(8);
        let xa: Vec<u64> = (0..8).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..8).map(|_| b.next_u64()).collect();
        let xc: Vec<u64> = (0..8).map(|_| c.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
        let mut r = Rng::new(1);
        let n = 20_000;
        let zs: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = zs.iter().sum::<f64>() / n as f64;
        let var = zs.iter().map(|z| (z - mean) * (z - mean)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
        let u = hash_uniform(3, 11);
        assert!((0.0..1.0).contains(&u));
        assert_eq!(u, hash_uniform(3, 11));
        assert_ne!(u, hash_uniform(4, 11));
    }
}
