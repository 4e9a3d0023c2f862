//! Parsers of the values users type: one per kind of value, each naming the
//! flag or field in its error and saying what was expected.
//!
//! # Units
//! Every number is in mm unless the caller says otherwise.

use crate::error::{Error, Field, Result};

/// Parses `AxB` into two numbers (e.g. `300x160`), naming `field` in errors.
pub fn pair(text: &str, field: impl Into<Field>, expected: &str) -> Result<(f64, f64)> {
    let field = field.into();
    let bad = || Error::invalid(field.clone(), format!("'{text}': expected {expected}"));
    let (a, b) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    Ok((a, b))
}

/// Parses `N` finite numbers separated by commas (e.g. `0,1,0`).
pub fn numbers<const N: usize>(
    text: &str,
    field: impl Into<Field>,
    expected: &str,
) -> Result<[f64; N]> {
    let field = field.into();
    let bad = || Error::invalid(field.clone(), format!("'{text}': expected {expected}"));
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad())?;
    let arr: [f64; N] = v.try_into().map_err(|_| bad())?;
    if arr.iter().any(|x| !x.is_finite()) {
        return Err(Error::invalid(
            field,
            format!("'{text}': expected finite numbers"),
        ));
    }
    Ok(arr)
}

pub(crate) use crate::num::show;

/// Checks that `v` lies in `[lo, hi]` and is finite.
pub(crate) fn in_range(field: impl Into<Field>, v: f64, lo: f64, hi: f64) -> Result<f64> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(Error::invalid(
            field,
            format!("{}: expected a number from {lo} to {hi}", show(v)),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_and_lists_name_their_field() {
        assert_eq!(pair("300x160", "--t", "LxW").unwrap(), (300.0, 160.0));
        assert_eq!(
            numbers::<3>("0, 1,0", "--n", "X,Y,Z").unwrap(),
            [0.0, 1.0, 0.0]
        );
        for e in [
            pair("300", "--t", "LxW").unwrap_err(),
            pair("ax3", "--t", "LxW").unwrap_err(),
            numbers::<3>("0,1", "--t", "X,Y,Z").unwrap_err(),
            numbers::<2>("0,inf", "--t", "X,Y").unwrap_err(),
            in_range("--t", f64::NAN, 0.0, 1.0).unwrap_err(),
            in_range("--t", 2.0, 0.0, 1.0).unwrap_err(),
        ] {
            assert!(e.to_string().contains("--t"), "{e}");
            assert!(e.is_user_error());
        }
    }
}
