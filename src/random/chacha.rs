//! The ChaCha8 keystream of a stream: `rand_chacha`'s `ChaCha8Rng::from_seed(seed)` word
//! for word, sixteen blocks at a time with AVX-512 where the processor has it, else from
//! `rand_chacha` itself.
//!
//! A block is the ChaCha state below after 8 rounds (4 double rounds), plus the state,
//! as its 16 words in order:
//!
//! ```text
//! words  0..4   "expand 32-byte k"
//! words  4..12  key: the seed as 8 little-endian u32
//! words 12, 13  64-bit block counter (low, high), from 0
//! words 14, 15  stream id, 0
//! ```
//!
//! Blocks follow in counter order and a draw joins the next two words as `lo | hi << 32`,
//! as `ChaCha8Rng::next_u64` does. Every draw takes two words at an even index of a buffer
//! refilled whole, so no draw straddles a refill and the draws are `ChaCha8Rng`'s
//! whatever the buffer's size.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Blocks made at a time: one per 32-bit lane of a 512-bit register.
const BLOCKS: usize = 16;
const WORDS: usize = 16 * BLOCKS;

pub struct Keystream {
    /// Words not yet drawn: `buffer[index..]`.
    buffer: [u32; WORDS],
    index: usize,
    blocks: Blocks,
}

/// Where the next words come from.
enum Blocks {
    /// Made here, the next from block `counter`.
    #[cfg(target_arch = "x86_64")]
    Avx512 {
        key: [u32; 8],
        counter: u64,
    },
    Portable(Box<ChaCha8Rng>),
}

impl Keystream {
    pub fn from_seed(seed: [u8; 32]) -> Keystream {
        Keystream::with_avx512(seed, avx512_detected())
    }

    /// `from_seed`, AVX-512 only where `avx512` (the tests take both ways on one machine).
    fn with_avx512(seed: [u8; 32], avx512: bool) -> Keystream {
        let blocks = match avx512 {
            #[cfg(target_arch = "x86_64")]
            true => Blocks::Avx512 {
                key: std::array::from_fn(|i| u32::from_le_bytes([seed[4 * i], seed[4 * i + 1], seed[4 * i + 2], seed[4 * i + 3]])),
                counter: 0,
            },
            _ => Blocks::Portable(Box::new(ChaCha8Rng::from_seed(seed))),
        };
        Keystream { buffer: [0; WORDS], index: WORDS, blocks }
    }

    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        // `index` is even: no word is left when fewer than two are.
        if self.index >= WORDS {
            self.refill();
        }
        let (lo, hi) = (self.buffer[self.index], self.buffer[self.index + 1]);
        self.index += 2;
        u64::from(lo) | (u64::from(hi) << 32)
    }

    #[cold]
    #[inline(never)]
    fn refill(&mut self) {
        match &mut self.blocks {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Avx512` is made only where `avx512_detected` found AVX-512F.
            Blocks::Avx512 { key, counter } => unsafe {
                avx512::blocks(key, *counter, &mut self.buffer);
                *counter = counter.wrapping_add(BLOCKS as u64);
            },
            Blocks::Portable(rng) => self.buffer.iter_mut().for_each(|word| *word = rng.next_u32()),
        }
        self.index = 0;
    }
}

fn avx512_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx512f");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// 16 blocks at once, "vertically": vector `x[j]` holds word `j` of 16 blocks, lane `i`
/// belonging to block `counter + i`, so the rounds are ChaCha's quarter rounds (RFC 8439,
/// section 2.1) on 16 lanes at once; a transpose at the end puts each block's words back
/// in order.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    /// "expand 32-byte k".
    const CONSTANTS: [u32; 4] = [0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574];

    #[inline]
    #[target_feature(enable = "avx512f")]
    fn quarter_round(x: &mut [__m512i; 16], a: usize, b: usize, c: usize, d: usize) {
        x[a] = _mm512_add_epi32(x[a], x[b]);
        x[d] = _mm512_rol_epi32::<16>(_mm512_xor_si512(x[d], x[a]));
        x[c] = _mm512_add_epi32(x[c], x[d]);
        x[b] = _mm512_rol_epi32::<12>(_mm512_xor_si512(x[b], x[c]));
        x[a] = _mm512_add_epi32(x[a], x[b]);
        x[d] = _mm512_rol_epi32::<8>(_mm512_xor_si512(x[d], x[a]));
        x[c] = _mm512_add_epi32(x[c], x[d]);
        x[b] = _mm512_rol_epi32::<7>(_mm512_xor_si512(x[b], x[c]));
    }

    #[target_feature(enable = "avx512f")]
    pub fn blocks(key: &[u32; 8], counter: u64, out: &mut [u32; super::WORDS]) {
        // Per-lane 64-bit counters counter + i, split into low and high words.
        let lo0 = _mm512_set1_epi32(counter as i32);
        let lo = _mm512_add_epi32(lo0, _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
        let carry = _mm512_cmplt_epu32_mask(lo, lo0);
        let hi0 = _mm512_set1_epi32((counter >> 32) as i32);
        let hi = _mm512_mask_add_epi32(hi0, carry, hi0, _mm512_set1_epi32(1));

        let mut input = [_mm512_setzero_si512(); 16]; // words 14, 15 (stream id) stay 0
        for (j, &word) in CONSTANTS.iter().chain(key).enumerate() {
            input[j] = _mm512_set1_epi32(word as i32); // same word in every lane
        }
        (input[12], input[13]) = (lo, hi);
        let mut x = input;
        for _ in 0..4 {
            quarter_round(&mut x, 0, 4, 8, 12);
            quarter_round(&mut x, 1, 5, 9, 13); // columns
            quarter_round(&mut x, 2, 6, 10, 14);
            quarter_round(&mut x, 3, 7, 11, 15);
            quarter_round(&mut x, 0, 5, 10, 15);
            quarter_round(&mut x, 1, 6, 11, 12); // diagonals
            quarter_round(&mut x, 2, 7, 8, 13);
            quarter_round(&mut x, 3, 4, 9, 14);
        }
        for j in 0..16 {
            x[j] = _mm512_add_epi32(x[j], input[j]);
        }

        // Transpose, step 1: for each group of 4 words 4g..4g+3, transpose 4x4
        // inside every 128-bit lane k, so that t[4g + r] lane k = those 4 words
        // of block 4k + r.
        let mut t = [_mm512_setzero_si512(); 16];
        for g in 0..4 {
            let [a, b, c, d] = [x[4 * g], x[4 * g + 1], x[4 * g + 2], x[4 * g + 3]];
            let (ab_lo, ab_hi) = (_mm512_unpacklo_epi32(a, b), _mm512_unpackhi_epi32(a, b));
            let (cd_lo, cd_hi) = (_mm512_unpacklo_epi32(c, d), _mm512_unpackhi_epi32(c, d));
            t[4 * g] = _mm512_unpacklo_epi64(ab_lo, cd_lo);
            t[4 * g + 1] = _mm512_unpackhi_epi64(ab_lo, cd_lo);
            t[4 * g + 2] = _mm512_unpacklo_epi64(ab_hi, cd_hi);
            t[4 * g + 3] = _mm512_unpackhi_epi64(ab_hi, cd_hi);
        }
        // Step 2: for each r, transpose the 4x4 grid of 128-bit lanes of
        // t[r], t[4 + r], t[8 + r], t[12 + r]; result k is block 4k + r.
        for r in 0..4 {
            let (a, b, c, d) = (t[r], t[4 + r], t[8 + r], t[12 + r]);
            let ab01 = _mm512_shuffle_i32x4::<0b01_00_01_00>(a, b); // a0 a1 b0 b1
            let cd01 = _mm512_shuffle_i32x4::<0b01_00_01_00>(c, d); // c0 c1 d0 d1
            let ab23 = _mm512_shuffle_i32x4::<0b11_10_11_10>(a, b); // a2 a3 b2 b3
            let cd23 = _mm512_shuffle_i32x4::<0b11_10_11_10>(c, d); // c2 c3 d2 d3
            let blocks = [
                _mm512_shuffle_i32x4::<0b10_00_10_00>(ab01, cd01), // a0 b0 c0 d0
                _mm512_shuffle_i32x4::<0b11_01_11_01>(ab01, cd01), // a1 b1 c1 d1
                _mm512_shuffle_i32x4::<0b10_00_10_00>(ab23, cd23),
                _mm512_shuffle_i32x4::<0b11_01_11_01>(ab23, cd23),
            ];
            for (k, block) in blocks.into_iter().enumerate() {
                let dst = &mut out[16 * (4 * k + r)..][..16];
                // SAFETY: `dst` is 16 u32 = 64 writable bytes; storeu needs no alignment.
                unsafe { _mm512_storeu_si512(dst.as_mut_ptr().cast(), block) };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seeds() -> [[u8; 32]; 4] {
        [[0; 32], [0xff; 32], std::array::from_fn(|i| i as u8), std::array::from_fn(|i| (i as u8).wrapping_mul(97).wrapping_add(13))]
    }

    /// 300 000 draws a seed (2 300 refills of sixteen blocks), both ways, against
    /// `ChaCha8Rng` (where the processor has no AVX-512, the portable way twice).
    #[test]
    fn the_draws_are_chacha8rngs() {
        for avx512 in [avx512_detected(), false] {
            for seed in seeds() {
                let (mut ours, mut theirs) = (Keystream::with_avx512(seed, avx512), ChaCha8Rng::from_seed(seed));
                for i in 0..300_000 {
                    assert_eq!(ours.next_u64(), theirs.next_u64(), "draw {i}, AVX-512 {avx512}");
                }
            }
        }
    }

    /// The counter carries into its high word at 2³² blocks and wraps at 2⁶⁴, as
    /// `ChaCha8Rng`'s does.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_counter_carries_as_chacha8rngs_does() {
        if !avx512_detected() {
            return eprintln!("skipped: this processor has no AVX-512");
        }
        for start in [(1u64 << 32) - 5, u64::MAX - 5] {
            let mut ours = Keystream::with_avx512([3; 32], true);
            if let Blocks::Avx512 { counter, .. } = &mut ours.blocks {
                *counter = start;
            }
            let mut theirs = ChaCha8Rng::from_seed([3; 32]);
            theirs.set_word_pos(u128::from(start) * 16);
            for i in 0..10_000 {
                assert_eq!(ours.next_u64(), theirs.next_u64(), "draw {i} from block {start}");
            }
        }
    }
}
