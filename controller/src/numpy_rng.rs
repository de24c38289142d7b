//! Bit-exact reproduction of `numpy.random.default_rng(seed).random()`.
//!
//! numpy seeds its default generator (PCG64, XSL-RR 128/64) through a
//! `SeedSequence`: the integer seed is split into little-endian 32-bit words,
//! hashed into a pool of four words, and the pool expanded into eight words
//! read as four little-endian `u64`s `w₀…w₃`. Then `state = w₀·2⁶⁴ + w₁`,
//! `inc = w₂·2⁶⁴ + w₃`, and `pcg64_set_seed` does `s ← 0; c ← 2·inc + 1;
//! step; s ← s + state; step`, which is exactly `rand_pcg::Pcg64::new(state, inc)`.
//! A double is `(next_u64 >> 11) · 2⁻⁵³`.

use rand::RngCore;
use rand_pcg::Pcg64;

const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
const XSHIFT: u32 = 16;
const POOL_SIZE: usize = 4;

/// A generator whose `next_f64` sequence equals numpy's `default_rng(seed).random()`.
pub(crate) struct NumpyRandom {
    pcg: Pcg64,
}

impl NumpyRandom {
    /// Seeds like `numpy.random.default_rng(seed)`.
    pub(crate) fn new(seed: u64) -> Self {
        let pool = pool(&entropy_words(seed));
        let mut hash_const = INIT_B;
        let mut words = [0u32; 8];
        for (i, word) in words.iter_mut().enumerate() {
            let mut v = pool[i % POOL_SIZE] ^ hash_const;
            hash_const = hash_const.wrapping_mul(MULT_B);
            v = v.wrapping_mul(hash_const);
            *word = v ^ (v >> XSHIFT);
        }
        let w = |k: usize| u128::from(words[2 * k]) | (u128::from(words[2 * k + 1]) << 32);
        let state = (w(0) << 64) | w(1);
        let inc = (w(2) << 64) | w(3);
        NumpyRandom {
            pcg: Pcg64::new(state, inc),
        }
    }

    /// The next uniform double in `[0, 1)`, as numpy's `random()`.
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.pcg.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

/// The seed as numpy's `_int_to_uint32_array`: little-endian 32-bit words, `[0]` for 0.
fn entropy_words(seed: u64) -> Vec<u32> {
    let lo = seed as u32;
    let hi = (seed >> 32) as u32;
    if hi == 0 { vec![lo] } else { vec![lo, hi] }
}

/// numpy's `hashmix`.
fn hashmix(value: u32, hash_const: &mut u32) -> u32 {
    let mut v = value ^ *hash_const;
    *hash_const = hash_const.wrapping_mul(MULT_A);
    v = v.wrapping_mul(*hash_const);
    v ^ (v >> XSHIFT)
}

/// numpy's `mix`.
fn mix(x: u32, y: u32) -> u32 {
    let r = MIX_MULT_L
        .wrapping_mul(x)
        .wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    r ^ (r >> XSHIFT)
}

/// numpy's `SeedSequence.mix_entropy` into a pool of four words.
fn pool(entropy: &[u32]) -> [u32; POOL_SIZE] {
    let mut hash_const = INIT_A;
    let mut mixer = [0u32; POOL_SIZE];
    for (i, slot) in mixer.iter_mut().enumerate() {
        *slot = hashmix(entropy.get(i).copied().unwrap_or(0), &mut hash_const);
    }
    for i_src in 0..POOL_SIZE {
        for i_dst in 0..POOL_SIZE {
            if i_src != i_dst {
                let h = hashmix(mixer[i_src], &mut hash_const);
                mixer[i_dst] = mix(mixer[i_dst], h);
            }
        }
    }
    for &word in entropy.iter().skip(POOL_SIZE) {
        for slot in mixer.iter_mut() {
            let h = hashmix(word, &mut hash_const);
            *slot = mix(*slot, h);
        }
    }
    mixer
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_draw_of_seed_zero() {
        assert_eq!(NumpyRandom::new(0).next_f64(), 0.6369616873214543);
    }
}
