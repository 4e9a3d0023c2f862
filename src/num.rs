//! Conversions between floating-point values and counts or indices, each with
//! its range stated, so every narrowing cast in heft is one of these.

/// `x` as an `i64`: truncated toward zero, saturated at `i64::MIN`/`MAX`,
/// `NaN` → 0. Callers pass a value already floored or ceiled; for the
/// coordinates heft accepts (|x| ≤ 1e7 mm over a step ≥ 1 µm) it is exact.
#[expect(
    clippy::cast_possible_truncation,
    reason = "Rust's float-to-int `as` saturates, which is the documented intent"
)]
pub(crate) fn to_i64(x: f64) -> i64 {
    x as i64
}

/// `x` rounded half away from zero, as `to_i64(x.round())`, without the
/// library call `round` is on baseline x86-64: for `|x| < 2⁵²` truncation is
/// one instruction and `x − trunc(x)` is exact.
pub(crate) fn round_to_i64(x: f64) -> i64 {
    const EXACT: f64 = 4_503_599_627_370_496.0;
    if x.is_nan() || x.abs() >= EXACT {
        return to_i64(x.round());
    }
    let t = to_i64(x);
    #[expect(clippy::cast_precision_loss, reason = "|t| < 2^52 is exact")]
    let f = x - t as f64;
    if f >= 0.5 {
        t + 1
    } else if f <= -0.5 {
        t - 1
    } else {
        t
    }
}

/// `x` as a `usize`: truncated toward zero, saturated at 0 and `usize::MAX`,
/// `NaN` → 0. Callers compare the result against their own limits.
#[expect(
    clippy::cast_possible_truncation,
    reason = "Rust's float-to-int `as` saturates, which is the documented intent"
)]
pub(crate) fn to_usize(x: f64) -> usize {
    x as usize
}

/// `v` as a message shows it: in exponent form when very large or small.
pub(crate) fn show(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// An index or count as a `u32`, saturated at `u32::MAX`. Meshes are refused
/// past their triangle limit (far below `u32::MAX`) before this is used.
pub(crate) fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_to_an_integer_is_the_library_rounding() {
        let mut x = 0.123_456_789_f64;
        let mut cases = vec![
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            0.499_999_999_999_999_94,
            -0.499_999_999_999_999_94,
            4_503_599_627_370_495.5,
            4_503_599_627_370_497.0,
            1e300,
            -1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
        ];
        for _ in 0..10_000 {
            x = (x * 7919.0 + 0.271).fract();
            cases.push((x - 0.5) * 1e7);
            cases.push(((x - 0.5) * 2e4).round() / 2.0);
        }
        for v in cases {
            assert_eq!(round_to_i64(v), to_i64(v.round()), "{v}");
        }
    }

    #[test]
    fn conversions_saturate() {
        assert_eq!(to_i64(-2.0), -2);
        assert_eq!(to_i64(f64::NAN), 0);
        assert_eq!(to_i64(1e300), i64::MAX);
        assert_eq!(to_usize(-3.0), 0);
        assert_eq!(to_usize(7.9), 7);
        assert_eq!(to_u32(usize::MAX), u32::MAX);
        assert_eq!(to_u32(12), 12);
    }
}
