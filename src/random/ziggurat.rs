//! Standard normals by the ziggurat (Marsaglia & Tsang 2000) on 256 layers of equal
//! area: one 64-bit draw and a multiplication for about 98.8 % of variates, no
//! logarithm, square root or trigonometry. The low 8 bits pick the layer and the top 53
//! bits the position, so the two never share bits (Doornik 2005). The tables are
//! constants (`ziggurat_tables.rs`, from `make_ziggurat_tables.py`), so the values do not
//! depend on the platform's `exp` or `ln` outside the rare wedge and tail draws.

use super::Stream;
use super::ziggurat_tables::{F, R, X};

/// One standard normal from `stream`.
pub(super) fn standard_normal(stream: &mut Stream) -> f64 {
    loop {
        let bits = stream.next_u64();
        let layer = (bits & 0xff) as usize;
        // (k + ½)/2⁵² − 1 for the top 53 bits k: symmetric in (−1, 1), never 0.
        let u = ((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 52) as f64) - 1.0;
        let x = u * X[layer];
        if x.abs() < X[layer + 1] {
            return x;
        }
        if layer == 0 {
            return tail(stream, u < 0.0);
        }
        // The wedge between the layer's inner rectangle and the curve.
        let y = F[layer] + (F[layer + 1] - F[layer]) * stream.uniform();
        if y < (-0.5 * x * x).exp() {
            return x;
        }
    }
}

/// A variate beyond R (Marsaglia 1964).
fn tail(stream: &mut Stream, negative: bool) -> f64 {
    loop {
        let x = -stream.uniform_open0().ln() / R;
        let y = -stream.uniform_open0().ln();
        if 2.0 * y > x * x {
            return if negative { -(R + x) } else { R + x };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn density(x: f64) -> f64 {
        (-0.5 * x * x).exp()
    }

    /// The constants satisfy the equations that define them: every layer has the base
    /// layer's area V, and the top layer ends at f(0) = 1.
    #[test]
    fn layers_have_equal_area() {
        let v = X[0] * density(R);
        assert_eq!(X[1], R);
        for i in 1..256 {
            let area = X[i] * (F[i + 1] - F[i]);
            assert!((area - v).abs() < 1e-13 * v, "layer {i}: {area} against {v}");
            assert!((F[i] - density(X[i])).abs() < 1e-15);
        }
        assert_eq!((X[256], F[256]), (0.0, 1.0));
        // V also covers the base: the rectangle under f(R) and the tail beyond R.
        // ∫_R^∞ f = √(π/2)·erfc(R/√2), erfc(R/√2) from scipy.special.
        let tail = (std::f64::consts::PI / 2.0).sqrt() * 2.580_324_876_539_012_5e-4;
        let base = R * density(R) + tail;
        assert!((base - v).abs() < 1e-9 * v, "{base} against {v}");
    }
}
