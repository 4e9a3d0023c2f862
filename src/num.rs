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
