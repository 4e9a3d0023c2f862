//! A target or perceived shape, `(length_mm, width_mm)` (ARCHITECTURE.md).

use crate::error::{Error, Field, Result};
use serde::{Deserialize, Serialize};

/// Largest target size heft accepts, mm (the paper's scope is objects up to
/// about 1 m; perceived sizes were measured up to 1.5 m).
pub const MAX_TARGET_MM: f64 = 5000.0;

/// A target or perceived shape: length from the handle's centre along `+y`,
/// full width along `x` (ARCHITECTURE.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShapeSize {
    /// Length, mm.
    pub length_mm: f64,
    /// Width, mm.
    pub width_mm: f64,
}

impl ShapeSize {
    /// Whether `length_mm × width_mm` is within `tolerance_mm` of this size
    /// in both length and width.
    pub fn within_mm(&self, length_mm: f64, width_mm: f64, tolerance_mm: f64) -> bool {
        (length_mm - self.length_mm).abs() <= tolerance_mm
            && (width_mm - self.width_mm).abs() <= tolerance_mm
    }

    /// Parses `LxW` in mm (e.g. `300x160`), naming `field` in errors.
    pub fn parse(text: &str, field: impl Into<Field>) -> Result<Self> {
        let field = field.into();
        let (l, w) = crate::parse::pair(text, field.clone(), "LxW in mm, e.g. 300x160")?;
        let size = ShapeSize {
            length_mm: l,
            width_mm: w,
        };
        size.validate(field)?;
        Ok(size)
    }

    /// Checks that both sizes are positive, finite and within [`MAX_TARGET_MM`].
    pub fn validate(&self, field: impl Into<Field>) -> Result<()> {
        let field = field.into();
        for (name, v) in [("length", self.length_mm), ("width", self.width_mm)] {
            if !(v.is_finite() && v > 0.0 && v <= MAX_TARGET_MM) {
                return Err(Error::invalid(
                    field.clone(),
                    format!(
                        "{name} {v} mm: expected a positive size of at most {MAX_TARGET_MM} mm"
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects_sizes() {
        assert_eq!(
            ShapeSize::parse("300x160", "t").unwrap(),
            ShapeSize {
                length_mm: 300.0,
                width_mm: 160.0
            }
        );
        for bad in ["-300x160", "300", "axb", "0x10", "300x1e9", "NaNx3"] {
            let e = ShapeSize::parse(bad, Field::TargetSize).unwrap_err();
            assert!(e.to_string().contains("target size"), "{e}");
            assert!(e.is_user_error());
        }
    }
}
