//! Shared fixtures of the unit tests: the paper frame in mdf-5.5 with lead-9
//! balls under the embedded prior.

use crate::design::{DesignOptions, DesignRequest};
use crate::material::Catalog;
use crate::outline::{Outline, ShapeSize};
use crate::perception::Model;

/// What a design request on the paper frame borrows.
pub(crate) struct PaperFrame {
    pub catalog: Catalog,
    pub outline: Outline,
    pub model: Model,
}

impl PaperFrame {
    pub(crate) fn new() -> Self {
        PaperFrame {
            catalog: Catalog::builtin(),
            outline: Outline::resolve("paper-frame", None).unwrap(),
            model: Model::default_prior(),
        }
    }

    /// A request for `length_mm × width_mm` with the default options.
    pub(crate) fn request(&self, length_mm: f64, width_mm: f64) -> DesignRequest<'_> {
        DesignRequest {
            target: ShapeSize {
                length_mm,
                width_mm,
            },
            outline: &self.outline,
            material: self.catalog.material("mdf-5.5").unwrap(),
            weight: self.catalog.weight("lead-9").unwrap(),
            model: &self.model,
            options: DesignOptions::default(),
        }
    }
}
