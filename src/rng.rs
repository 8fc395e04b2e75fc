//! The one small seeded generator: the poses the engines are measured on
//! and the tests' random values come from it, the same on every machine.

/// xorshift64*: tiny, deterministic, good enough to spread poses and make
/// test pictures (not for anything that needs real randomness).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed` (any value, 0 included).
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }

    /// The next 48-bit value.
    pub fn next_u48(&mut self) -> u64 {
        let z = &mut self.0;
        *z ^= *z >> 12;
        *z ^= *z << 25;
        *z ^= *z >> 27;
        z.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 16
    }

    /// A value in `0..n` (n > 0).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u48() % n
    }
}
