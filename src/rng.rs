//! A small seeded generator for the calibration kit's space-filling design
//! and the synthetic data: xorshift64* (Vigna 2016) seeded by SplitMix64,
//! normals by Box–Muller. Deterministic across platforms for a given seed.

/// The generator.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed (any value, 0 included).
    pub fn new(seed: u64) -> Self {
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        Rng((z ^ (z >> 31)).max(1))
    }

    /// Uniform in `[0, 1)`.
    pub(crate) fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        crate::num::to_usize(self.uniform() * n as f64).min(n.saturating_sub(1))
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(f64::MIN_POSITIVE);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Unguessable ids (a server's sessions, a study's claims): 128 bits as
/// 32 hex digits, from the process's randomly keyed SipHash
/// (`RandomState`) over a counter and the clock. Not a cryptographic
/// generator; as unpredictable as the hash keys the standard library draws
/// from the operating system.
#[derive(Debug)]
pub struct Ids {
    keys: std::collections::hash_map::RandomState,
    counter: std::sync::atomic::AtomicU64,
}

impl Default for Ids {
    fn default() -> Self {
        Ids {
            keys: std::collections::hash_map::RandomState::new(),
            counter: std::sync::atomic::AtomicU64::new(0),
        }
    }
}

impl Ids {
    /// A new id.
    pub fn next(&self) -> String {
        use std::hash::{BuildHasher, Hasher};
        let mut out = String::with_capacity(32);
        for _ in 0..2 {
            let mut h = self.keys.build_hasher();
            h.write_u64(
                self.counter
                    .fetch_add(1, std::sync::atomic::Ordering::SeqCst),
            );
            h.write_u128(
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_nanos())
                    .unwrap_or(0),
            );
            out.push_str(&format!("{:016x}", h.finish()));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_and_determinism() {
        let mut r = Rng::new(7);
        let n = 20000;
        let v: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
        assert_eq!(Rng::new(7).uniform(), Rng::new(7).uniform());
        assert_ne!(Rng::new(7).uniform(), Rng::new(8).uniform());
    }
}
