//! Seeded Gaussian noise for the simulated sensors: xorshift64* uniform numbers turned into
//! normal ones by the Box–Muller transform. Deterministic for a seed, allocation-free.

use std::f64::consts::PI;

/// A deterministic stream of N(0, σ²) samples.
#[derive(Debug, Clone)]
pub struct GaussianNoise {
    state: u64,
    std_dev: f64,
    /// The second normal of the last Box–Muller pair, not yet returned.
    spare: Option<f64>,
}

impl GaussianNoise {
    /// A stream with standard deviation `std_dev` (in the unit of the samples) from `seed`.
    /// Every seed, 0 included, gives a usable stream: the seed is first mixed by SplitMix64.
    pub fn new(seed: u64, std_dev: f64) -> Self {
        let mut state = splitmix64(seed);
        if state == 0 {
            // xorshift's one fixed point; SplitMix64 maps a single seed there.
            state = 0x9E37_79B9_7F4A_7C15;
        }
        Self {
            state,
            std_dev,
            spare: None,
        }
    }

    /// Standard deviation of the samples.
    pub fn std_dev(&self) -> f64 {
        self.std_dev
    }

    /// The next sample (exactly 0 when the standard deviation is 0, without advancing).
    pub fn sample(&mut self) -> f64 {
        if self.std_dev == 0.0 {
            return 0.0;
        }
        if let Some(z) = self.spare.take() {
            return self.std_dev * z;
        }
        let u1 = self.uniform_open();
        let u2 = self.uniform_open();
        let r = (-2.0 * u1.ln()).sqrt();
        let theta = 2.0 * PI * u2;
        self.spare = Some(r * theta.sin());
        self.std_dev * r * theta.cos()
    }

    /// xorshift64* (Vigna): 64 bits per call.
    fn next_u64(&mut self) -> u64 {
        let mut x = self.state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.state = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in (0, 1]: the top 53 bits, shifted by one so the logarithm is finite.
    fn uniform_open(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) * (1.0 / (1u64 << 53) as f64)
    }
}

/// SplitMix64 finaliser: spreads a seed over all 64 bits.
fn splitmix64(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_of_the_samples() {
        let n = 200_000;
        let mut g = GaussianNoise::new(7, 0.5);
        let (mut s1, mut s2, mut s4) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let x = g.sample();
            s1 += x;
            s2 += x * x;
            s4 += x * x * x * x;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        let kurtosis = s4 / n as f64 / (var * var);
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var.sqrt() - 0.5).abs() < 0.01, "{}", var.sqrt());
        assert!((kurtosis - 3.0).abs() < 0.1, "{kurtosis}");
    }

    #[test]
    fn deterministic_per_seed() {
        let take = |seed| {
            let mut g = GaussianNoise::new(seed, 1.0);
            (0..100).map(|_| g.sample()).collect::<Vec<_>>()
        };
        assert_eq!(take(0), take(0));
        assert_ne!(take(0), take(1));
        assert!(take(0).iter().all(|x| x.is_finite()));
        let mut silent = GaussianNoise::new(3, 0.0);
        assert_eq!(silent.sample(), 0.0);
    }
}
