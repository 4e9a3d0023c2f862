//! The user's bound Ω: the axis-aligned rectangle of the handle frame the
//! controller must lie in (`--bound`, `--max-size`).
//!
//! # Units
//! mm, handle frame.

use crate::error::Field;
use serde::{Deserialize, Serialize};

/// The user's bound Ω in the handle frame, mm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    /// `x_min`.
    pub x_min: f64,
    /// `x_max`.
    pub x_max: f64,
    /// `y_min`.
    pub y_min: f64,
    /// `y_max`.
    pub y_max: f64,
}

impl Bound {
    /// Parses `XMIN,XMAX,YMIN,YMAX` in mm, naming `field` in errors.
    pub fn parse(text: &str, field: impl Into<Field>) -> crate::Result<Self> {
        let field = field.into();
        let v = crate::parse::numbers::<4>(text, field.clone(), "XMIN,XMAX,YMIN,YMAX in mm")?;
        Self::from_array(v, field.clone()).map_err(|_| {
            crate::Error::invalid(
                field,
                format!("'{text}': expected XMIN < XMAX and YMIN < YMAX"),
            )
        })
    }

    /// The bound `[x_min, x_max, y_min, y_max]`, refused unless every value
    /// is finite, `x_min < x_max` and `y_min < y_max`; `field` is named in
    /// errors.
    pub fn from_array(v: [f64; 4], field: impl Into<Field>) -> crate::Result<Self> {
        let [x_min, x_max, y_min, y_max] = v;
        if v.iter().any(|x| !x.is_finite()) || x_min >= x_max || y_min >= y_max {
            return Err(crate::Error::invalid(
                field,
                format!("{v:?}: expected finite x_min < x_max and y_min < y_max, mm"),
            ));
        }
        Ok(Bound {
            x_min,
            x_max,
            y_min,
            y_max,
        })
    }
}

impl std::fmt::Display for Bound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "x {}..{}, y {}..{} mm",
            self.x_min, self.x_max, self.y_min, self.y_max
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_refuses_bounds() {
        let b = Bound::parse("-60,60,-50,330", Field::Bound).unwrap();
        assert_eq!(b.to_string(), "x -60..60, y -50..330 mm");
        for bad in ["1,2,3", "1,0,0,1", "0,1,1,0", "a,b,c,d", "0,1,0,inf"] {
            let e = Bound::parse(bad, Field::Bound).unwrap_err();
            assert!(e.to_string().contains("bound_mm"), "{e}");
        }
    }
}
