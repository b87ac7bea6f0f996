//! Standard normal and exponential variates by the ziggurat (Marsaglia & Tsang 2000) on
//! 256 layers of equal area: one draw and a multiplication for about 99 % of variates, no
//! logarithm, square root or trigonometry. The low 8 bits pick the layer and the top bits
//! the position (53 of a 64-bit draw for exponentials, 24 of each 32-bit half for the
//! normal pairs), so the two never share bits (Doornik 2005). The tables
//! are constants (`ziggurat_tables.rs`, from `make_ziggurat_tables.py`), so the values do
//! not depend on the platform's `exp` or `ln` outside the rare wedge and tail draws.

use super::Stream;
use super::ziggurat_tables::{EXPONENTIAL, NORMAL, Tables};

/// A layer and the top 53 bits of one draw as k + ½ for k < 2⁵³.
#[inline(always)]
fn layer_and_position(stream: &mut Stream) -> (usize, f64) {
    let bits = stream.next_u64();
    ((bits & 0xff) as usize, (bits >> 11) as f64 + 0.5)
}

/// Whether a point at |x| in `layer` (≥ 1), outside its inner rectangle, lies under f.
#[inline]
fn in_wedge(stream: &mut Stream, z: &Tables, layer: usize, f_x: f64) -> bool {
    z.f[layer] + (z.f[layer + 1] - z.f[layer]) * stream.uniform() < f_x
}

/// Two standard normals from one 64-bit draw, one from each 32-bit half: its low 8 bits
/// pick the layer and its top 24 the position (Marsaglia & Tsang's 32-bit ziggurat on
/// these 256 layers). Positions are then 2⁻²³ apart: for proposals, not for data.
#[inline(always)]
pub(super) fn standard_normal_pair(stream: &mut Stream) -> (f64, f64) {
    let bits = stream.next_u64();
    let first = normal_from_half(stream, bits as u32);
    (first, normal_from_half(stream, (bits >> 32) as u32))
}

#[inline(always)]
fn normal_from_half(stream: &mut Stream, half: u32) -> f64 {
    let layer = (half & 0xff) as usize;
    // Symmetric in (−1, 1), never 0.
    let u = (f64::from(half >> 8) + 0.5) * (1.0 / (1u64 << 23) as f64) - 1.0;
    let x = u * NORMAL.x[layer];
    if x.abs() < NORMAL.x[layer + 1] { x } else { normal_outside_rectangle(stream, layer, u, x) }
}

/// The rare rest of `standard_normal_pair` (about 1 % of draws), whose further draws are
/// 64-bit ones (8 bits of layer, 53 of position), for a first draw `u` in
/// `layer` at `x` outside its inner rectangle.
#[cold]
#[inline(never)]
fn normal_outside_rectangle(stream: &mut Stream, mut layer: usize, mut u: f64, mut x: f64) -> f64 {
    let z = &NORMAL;
    loop {
        if x.abs() < z.x[layer + 1] {
            return x;
        }
        if layer == 0 {
            // Beyond R (Marsaglia 1964).
            loop {
                let x = -stream.uniform_open0().ln() / z.r;
                let y = -stream.uniform_open0().ln();
                if 2.0 * y > x * x {
                    return if u < 0.0 { -(z.r + x) } else { z.r + x };
                }
            }
        }
        if in_wedge(stream, z, layer, (-0.5 * x * x).exp()) {
            return x;
        }
        let position;
        (layer, position) = layer_and_position(stream);
        u = position * (1.0 / (1u64 << 52) as f64) - 1.0;
        x = u * z.x[layer];
    }
}

/// One standard exponential from `stream`.
#[inline]
pub(super) fn standard_exponential(stream: &mut Stream) -> f64 {
    let z = &EXPONENTIAL;
    // Beyond R the exponential is R plus a fresh exponential (it has no memory).
    let mut beyond = 0.0;
    loop {
        let (layer, position) = layer_and_position(stream);
        let x = position * (1.0 / (1u64 << 53) as f64) * z.x[layer];
        if x < z.x[layer + 1] {
            return beyond + x;
        }
        if layer == 0 {
            beyond += z.r;
        } else if in_wedge(stream, z, layer, (-x).exp()) {
            return beyond + x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The constants satisfy the equations that define them: every layer has the base
    /// layer's area V, which also covers the rectangle under f(R) and the tail beyond R,
    /// and the top layer ends at f(0) = 1.
    #[test]
    fn layers_have_equal_area() {
        // ∫_R^∞ f: √(π/2)·erfc(R/√2) (erfc from scipy.special) and e^(−R).
        let normal_tail = (std::f64::consts::PI / 2.0).sqrt() * 2.580_324_876_539_012_5e-4;
        let exponential_tail = (-EXPONENTIAL.r).exp();
        for (z, density, tail) in
            [(&NORMAL, (|x: f64| (-0.5 * x * x).exp()) as fn(f64) -> f64, normal_tail), (&EXPONENTIAL, |x: f64| (-x).exp(), exponential_tail)]
        {
            let v = z.x[0] * density(z.r);
            assert_eq!(z.x[1], z.r);
            for i in 1..256 {
                let area = z.x[i] * (z.f[i + 1] - z.f[i]);
                assert!((area - v).abs() < 1e-13 * v, "layer {i}: {area} against {v}");
                assert!((z.f[i] - density(z.x[i])).abs() < 1e-15);
            }
            assert_eq!((z.x[256], z.f[256]), (0.0, 1.0));
            let base = z.r * density(z.r) + tail;
            assert!((base - v).abs() < 1e-9 * v, "{base} against {v}");
        }
    }
}
