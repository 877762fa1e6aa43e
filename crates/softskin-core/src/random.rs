//! The workspace's one random generator: SplitMix64 (Steele, Lea and Flood
//! 2014) with Box-Muller standard normals, seeded, so that simulated logs,
//! synthetic measurements and tests are reproducible bit for bit.
//! Fixed size, no heap, `no_std` (the elementary functions of
//! [`crate::math`]).

/// SplitMix64 with Box-Muller normals (the second normal of each pair kept
/// for the next call).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplitMix64 {
    state: u64,
    spare: Option<f64>,
}

impl SplitMix64 {
    /// A generator from a seed.
    pub const fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `(0, 1)` (53 bits, never 0 or 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = crate::math::sqrt(-2.0 * crate::math::ln(u1));
        let t = 2.0 * core::f64::consts::PI * u2;
        self.spare = Some(r * crate::math::sin(t));
        r * crate::math::cos(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_are_standard_and_repeatable() {
        let mut a = SplitMix64::new(7);
        let n = 20_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        let mut first = 0.0;
        for i in 0..n {
            let x = a.normal();
            if i == 0 {
                first = x;
            }
            sum += x;
            sq += x * x;
        }
        let mean = sum / n as f64;
        let var = sq / n as f64 - mean * mean;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.04, "{var}");
        assert_eq!(SplitMix64::new(7).normal(), first);
        // the reference sequence of SplitMix64 from seed 0 (Vigna's splitmix64.c)
        let mut z = SplitMix64::new(0);
        assert_eq!(z.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(z.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }
}
