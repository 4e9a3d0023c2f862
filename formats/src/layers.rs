//! The layers of the laser files, one colour per operation and the same in
//! the DXF and the SVG, in the order a laser runs them: engrave the marks
//! while the part is still held by the sheet, cut the holes and sockets,
//! cut the outline last (a part that drops out of the sheet cannot be cut
//! any more).
//!
//! | Layer | Colour | DXF ACI | Operation |
//! |---|---|---|---|
//! | `MARK` | black `#000000` | 7 | score: ball numbers |
//! | `MARK_SCALE` | black `#000000` | 7 | score: the scale bar (same operation as `MARK`) |
//! | `CUT_INNER` | blue `#0000ff` | 5 | cut, first: squares and sockets |
//! | `CUT_OUTER` | red `#ff0000` | 1 | cut, last: the outline |
//!
//! Laser programs that assign operations by colour (LightBurn, xTool
//! Creative Space, Glowforge) make one layer of each colour; LightBurn's
//! palette numbers them 00 black, 01 blue, 02 red, which is this order.

/// One layer of the laser files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaserLayer {
    /// Layer name in the DXF, group id in the SVG.
    pub name: &'static str,
    /// Stroke colour in the SVG, `#rrggbb`.
    pub rgb: &'static str,
    /// AutoCAD colour index of the DXF layer.
    pub aci: u8,
    /// What the laser does with it.
    pub operation: &'static str,
}

/// Ball numbers, scored.
pub const MARK: LaserLayer = LaserLayer {
    name: "MARK",
    rgb: "#000000",
    aci: 7,
    operation: "score (engrave as lines), first",
};

/// The scale bar, scored like [`MARK`]; a layer of its own so it can be
/// left out.
pub const MARK_SCALE: LaserLayer = LaserLayer {
    name: "MARK_SCALE",
    rgb: "#000000",
    aci: 7,
    operation: "score (engrave as lines), with MARK",
};

/// Squares and sockets, cut before the outline.
pub const CUT_INNER: LaserLayer = LaserLayer {
    name: "CUT_INNER",
    rgb: "#0000ff",
    aci: 5,
    operation: "cut through, before CUT_OUTER",
};

/// The outline, cut last.
pub const CUT_OUTER: LaserLayer = LaserLayer {
    name: "CUT_OUTER",
    rgb: "#ff0000",
    aci: 1,
    operation: "cut through, last",
};

/// Every layer, in the order a laser runs them.
pub const LASER_LAYERS: [LaserLayer; 4] = [MARK, MARK_SCALE, CUT_INNER, CUT_OUTER];

/// A coordinate rounded to 0.001 mm, as the laser files write it (no float
/// noise such as `8.999999992414576`; `-0` written as `0`).
pub fn micrometre(x_mm: f64) -> f64 {
    (x_mm * 1000.0).round() / 1000.0 + 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_colour_per_operation() {
        assert_ne!(CUT_INNER.rgb, CUT_OUTER.rgb);
        assert_ne!(CUT_INNER.rgb, MARK.rgb);
        assert_ne!(CUT_OUTER.rgb, MARK.rgb);
        assert_eq!(MARK.rgb, MARK_SCALE.rgb);
        assert_eq!(micrometre(8.999999992414576), 9.0);
        assert_eq!(micrometre(-0.0000001).to_string(), "0");
    }
}
