//! Random streams: a million draws from one stream (the ChaCha8 keystream, sixteen
//! blocks at a time with AVX-512 where the processor has it) against the same draws
//! through `rand_chacha`'s `ChaCha8Rng` (the portable way), the annealing's normal pairs,
//! and the cost of a new stream that draws four numbers (a member makes about a thousand).

mod timing;

use std::hint::black_box;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use regpipe::random::{Stream, derive_seed};

const DRAWS: usize = 1_000_000;

fn main() {
    let seed = derive_seed(2018, "bench");
    let ours = timing::bench("1e6 draws from a stream", 1, 21, || {
        let mut stream = Stream::from_seed(seed);
        (0..DRAWS).fold(0u64, |sum, _| sum.wrapping_add(stream.next_u64()))
    });
    let reference = timing::bench("1e6 draws from ChaCha8Rng", 1, 21, || {
        let mut rng = ChaCha8Rng::from_seed(seed);
        (0..DRAWS).fold(0u64, |sum, _| sum.wrapping_add(rng.next_u64()))
    });
    let ns = |m: &timing::Measurement| m.median.as_secs_f64() * 1e9 / DRAWS as f64;
    println!("{:<44} {:.2} ns a draw, {:.2} through ChaCha8Rng ({:.2}x)", "", ns(&ours), ns(&reference), ns(&reference) / ns(&ours));
    let pairs = timing::bench("1e6 ziggurat normal pairs", 1, 21, || {
        let mut stream = Stream::from_seed(seed);
        (0..DRAWS).fold(0.0, |sum, _| {
            let (a, b) = stream.ziggurat_normal_pair();
            sum + a + b
        })
    });
    println!("{:<44} {:.2} ns a pair", "", ns(&pairs));
    timing::bench("a new stream and four uniforms", 10_000, 21, || {
        let mut stream = Stream::for_node(2018, black_box("peg-trial/ur5-3pt/S07/3"));
        (0..4).fold(0.0, |sum, _| sum + stream.uniform())
    });
}
