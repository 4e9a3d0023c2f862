//! Shared fixtures of the unit tests: the paper frame in mdf-5.5 with lead-9
//! balls under the embedded prior, and a two-variable affine space under the
//! identity model for the solvers.

use crate::design::space::AffineSpace;
use crate::design::{DesignOptions, DesignRequest};
use crate::mass::MassProperties;
use crate::material::Catalog;
use crate::outline::{Outline, ShapeSize};
use crate::perception::linear::{Linear, LinearOutput};
use crate::perception::{FeatureUnits, Model, ModelFile, PerceptionModel};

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
            model: Model::true_size_prior(),
        }
    }

    /// A request for `length_mm × width_mm` with the default options.
    pub(crate) fn request(&self, length_mm: f64, width_mm: f64) -> DesignRequest<'_> {
        DesignRequest {
            target: ShapeSize {
                length_mm,
                width_mm,
            },
            target_offset_mm: None,
            outline: &self.outline,
            material: self.catalog.material("mdf-5.5").unwrap(),
            weight: self.catalog.weight("lead-9").unwrap(),
            model: &self.model,
            options: DesignOptions::default(),
            carve_caps: None,
        }
    }
}

/// The identity model: `L = I_x`, `W = I_y` (mm per g·mm²).
pub(crate) fn linear_model() -> Model {
    let eval = Linear {
        length: LinearOutput {
            intercept_mm: 0.0,
            coef: [1.0, 0.0, 0.0],
        },
        width: LinearOutput {
            intercept_mm: 0.0,
            coef: [0.0, 1.0, 0.0],
        },
    };
    let file = ModelFile {
        format: crate::perception::MODEL_FORMAT.into(),
        version: 1,
        name: "identity".into(),
        family: "linear".into(),
        is_prior: false,
        features: FeatureUnits::default(),
        parameters: eval.parameters(),
        provenance: serde_json::json!({"source": "test", "description": "L = Ix, W = Iy"}),
        offset: None,
    };
    // Built directly: its predictions (g·mm² as mm) are far outside what
    // `from_file` accepts from a user.
    Model {
        file,
        eval: Box::new(eval),
        offset: None,
    }
}

/// Mass properties with `M_y` 1 g·mm and no `M_x`.
pub(crate) fn mp(mass: f64, ix: f64, iy: f64) -> MassProperties {
    MassProperties {
        mass_g: mass,
        ix_g_mm2: ix,
        iy_g_mm2: iy,
        my_g_mm: 1.0,
        mx_g_mm: 0.0,
        ixy_g_mm2: 0.0,
    }
}

/// Two variables; L = 1 + 2 x0 + x1, W = 1 + x1, mass = x0 + x1.
pub(crate) fn space() -> AffineSpace {
    AffineSpace {
        base: mp(0.0, 1.0, 1.0),
        columns: vec![mp(1.0, 2.0, 0.0), mp(1.0, 1.0, 1.0)],
        lower: vec![0.0; 2],
        upper: vec![1.0; 2],
        rows: vec![],
    }
}
