//! A small timing harness for `cargo bench` (harness = false): runs a closure in
//! batches, reports the median time per call over the samples, and the spread.

#![allow(dead_code)]

use std::hint::black_box;
use std::time::{Duration, Instant};

/// The measured time per call of one benchmark.
pub struct Measurement {
    pub name: String,
    pub median: Duration,
    pub min: Duration,
    pub max: Duration,
}

impl Measurement {
    pub fn per_second(&self) -> f64 {
        1.0 / self.median.as_secs_f64()
    }
}

/// Times `f` over `samples` batches of `batch` calls each and prints one line.
pub fn bench<T>(name: &str, batch: u32, samples: usize, mut f: impl FnMut() -> T) -> Measurement {
    for _ in 0..batch.min(10) {
        black_box(f());
    }
    let mut per_call: Vec<Duration> = (0..samples.max(1))
        .map(|_| {
            let start = Instant::now();
            for _ in 0..batch {
                black_box(f());
            }
            start.elapsed() / batch.max(1)
        })
        .collect();
    per_call.sort();
    let m = Measurement { name: name.to_string(), median: per_call[per_call.len() / 2], min: per_call[0], max: per_call[per_call.len() - 1] };
    println!(
        "{:<44} median {:>12}  (min {}, max {}, {} samples x {})",
        m.name,
        format_duration(m.median),
        format_duration(m.min),
        format_duration(m.max),
        samples,
        batch
    );
    m
}

pub fn format_duration(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s >= 1.0 {
        format!("{s:.3} s")
    } else if s >= 1e-3 {
        format!("{:.3} ms", s * 1e3)
    } else if s >= 1e-6 {
        format!("{:.3} us", s * 1e6)
    } else {
        format!("{:.1} ns", s * 1e9)
    }
}
