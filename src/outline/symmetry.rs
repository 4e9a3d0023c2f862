//! Whether a design is mirror-symmetric about the handle axis, the `y` axis
//! of the handle frame.

use serde::{Deserialize, Serialize};

/// Whether the design is mirror-symmetric about the handle axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Symmetry {
    /// Mirrored cells share their state; the centre of mass stays on the
    /// axis (Fujinawa et al. 2017, Sec. 5.5.2).
    #[default]
    Mirror,
    /// Every cell is its own variable; the design feels the target's lateral
    /// offset.
    None,
}

impl Symmetry {
    /// Whether this is [`Symmetry::Mirror`] (serde's skip test: a
    /// symmetric design's file does not name it).
    pub fn is_mirror(&self) -> bool {
        *self == Symmetry::Mirror
    }
}
