//! `design.json`: the contract every later stage reads (checks, exporters,
//! the assembly sheet, the preview). Plain data; all coordinates in the
//! handle frame, mm.
//!
//! A design is the [`Controller`] (outline, handle, material, weight and
//! the state of every cell: the truth), what was asked for ([`Request`]) and
//! what the run found ([`RunResult`]). The cut geometry ([`CutGeometry`])
//! and the exact mass properties are written for readers that do not derive
//! them; both are derived from the controller, and [`Design::load`] refuses a
//! file whose lists or mass properties differ from what its cells give, so an
//! edit is never silently ignored ([`validate`]).
//!
//! # Units
//! Lengths mm, mass g, moments of inertia g·mm², static moments g·mm,
//! densities g/cm³; the `units` object of the file says so.

pub mod controller;
pub mod cut;
pub mod records;
pub mod run;
pub mod validate;

pub(crate) use controller::part_mass_properties;
pub use controller::{Cell, CellState, Controller};
pub use cut::{Ball, CutGeometry, Hole, Socket};
pub use records::{
    ModelBasis, ModelRecord, Reachability, Request, RunResult, SolverRecord, StageCosts,
    TargetSource, UnitsRecord, WeightRecord,
};

use crate::error::{Error, Result};
use crate::mass::MassProperties;
use crate::outline::ShapeSize;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` tag of a design file.
pub const DESIGN_FORMAT: &str = "heft-design";
/// The current design file version. Version 1 files (one flat object) are
/// read and converted.
pub const DESIGN_VERSION: u32 = 2;
/// Largest design file heft reads, bytes.
pub const MAX_DESIGN_BYTES: u64 = 256 << 20;

/// A controller design, as written to `design.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// [`DESIGN_FORMAT`].
    pub format: String,
    /// [`DESIGN_VERSION`].
    pub version: u32,
    /// heft's version that wrote it.
    pub generator: String,
    /// Units of every quantity.
    pub units: UnitsRecord,
    /// The controller: the truth every derived list comes from.
    pub controller: Controller,
    /// The cut geometry, derived from the controller ([`Controller::cut`]).
    pub cut: CutGeometry,
    /// Mass properties of exactly this geometry, derived from the controller
    /// ([`Controller::mass_properties`]).
    pub mass_properties: MassProperties,
    /// What was asked for.
    pub request: Request,
    /// What the run found.
    pub result: RunResult,
}

impl Design {
    /// A design of `controller` for `request` with `result`; the cut lists
    /// and the mass properties are derived.
    pub fn new(controller: Controller, request: Request, result: RunResult) -> Self {
        Design {
            format: DESIGN_FORMAT.into(),
            version: DESIGN_VERSION,
            generator: format!("heft {}", env!("CARGO_PKG_VERSION")),
            units: UnitsRecord::default(),
            cut: controller.cut(),
            mass_properties: controller.mass_properties(),
            controller,
            request,
            result,
        }
    }

    /// Whether the design reaches its target (false when not optimized).
    pub fn is_reachable(&self) -> bool {
        self.result.reachable.as_ref().is_some_and(|r| r.reachable)
    }

    /// The target, if the design was made for one.
    pub fn target(&self) -> Option<ShapeSize> {
        self.request.target
    }

    /// The neutral fabrication part, labelled for the writers that print
    /// labels.
    pub fn part(&self) -> heft_formats::Part {
        self.controller.part(self.labels())
    }

    /// The lines printed on the sheet: target, prediction, mass, model.
    pub fn labels(&self) -> Vec<String> {
        let p = self.result.predicted;
        let mut out = Vec::new();
        if let Some(t) = self.request.target {
            out.push(format!(
                "target: {:.0} x {:.0} mm (length x width)",
                t.length_mm, t.width_mm
            ));
        }
        out.push(format!(
            "predicted perceived: {:.1} x {:.1} mm ({})",
            p.length_mm,
            p.width_mm,
            match &self.result.reachable {
                None => "a calibration controller, not optimized",
                Some(r) if r.reachable => "reachable",
                Some(_) => "NOT reachable with this outline",
            }
        ));
        out.push(format!(
            "mass: {:.1} g (limit {:.0} g)",
            self.mass_properties.mass_g, self.request.options.max_mass_g
        ));
        let m = &self.request.model;
        out.push(format!(
            "model: {} [{}]{}",
            m.name,
            m.family,
            match m.basis() {
                ModelBasis::Prior if m.is_paper_consistent() => String::from(
                    ", a PRIOR inferred from the paper's results, not measured on people"
                ),
                ModelBasis::Prior => ", a PRIOR from the literature, not measured on people".into(),
                ModelBasis::Synthetic =>
                    ", fitted to SYNTHETIC data (simulated participants), not to people".into(),
                ModelBasis::Measured => ", fitted to measurements".into(),
            }
        ));
        if let Some([ul, uw]) = self.result.predicted_uncertainty_mm {
            out.push(format!(
                "model error: ± {ul:.0} mm in length, ± {uw:.0} mm in width"
            ));
        }
        if let Some(s) = &self.result.structure {
            if s.safety_factor < crate::structure::SHEET_WARNING_SAFETY {
                out.push(format!(
                    "WARNING: safety factor {:.1} against breaking under a {:.0} rad/s² swing (under {}): swing it gently",
                    s.safety_factor,
                    s.load.alpha_rad_per_s2,
                    crate::structure::SHEET_WARNING_SAFETY
                ));
            }
        }
        out
    }

    /// The design as pretty JSON.
    pub fn to_json(&self) -> Result<String> {
        let mut s = serde_json::to_string_pretty(self)
            .map_err(|e| Error::Internal(format!("design does not serialize: {e}")))?;
        s.push('\n');
        Ok(s)
    }

    /// Parses and validates a design file's text; `origin` names it in
    /// errors. Version 1 files are converted first.
    pub fn from_json(text: &str, origin: &Path) -> Result<Self> {
        let bad = |m: String| Error::bad_file(origin, m);
        let at = |e: serde_json::Error| format!("line {} column {}: {e}", e.line(), e.column());
        // The format and version first (the rest skipped), then the design
        // read straight from the text in its own layout; a version-1 file is
        // brought up to date as a JSON value.
        #[derive(serde::Deserialize)]
        struct Header {
            format: Option<serde_json::Value>,
            version: Option<serde_json::Value>,
        }
        let header: Header = serde_json::from_str(text).map_err(|e| bad(at(e)))?;
        match header.format.as_ref().and_then(|f| f.as_str()) {
            Some(DESIGN_FORMAT) => {}
            other => {
                return Err(bad(format!(
                    "format is {other:?}, expected \"{DESIGN_FORMAT}\""
                )))
            }
        }
        let design: Design = match header.version.as_ref().and_then(|v| v.as_u64()) {
            Some(1) => {
                let value: serde_json::Value =
                    serde_json::from_str(text).map_err(|e| bad(at(e)))?;
                let value = from_version_1(value).map_err(bad)?;
                serde_json::from_value(value).map_err(|e| bad(e.to_string()))?
            }
            Some(v) if v == u64::from(DESIGN_VERSION) => {
                serde_json::from_str(text).map_err(|e| bad(at(e)))?
            }
            other => {
                return Err(bad(format!(
                    "version is {other:?}, expected 1 or {DESIGN_VERSION}"
                )))
            }
        };
        validate::validate(&design, origin)?;
        Ok(design)
    }

    /// Reads and validates `design.json`.
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_json(&crate::io::read_user_file(path, MAX_DESIGN_BYTES)?, path)
    }

    /// [`Design::load`], with the lowercase hex SHA-256 of the very bytes
    /// read (what a folder's manifest lists for it): the file is read once,
    /// so the digest is of the design loaded even if the file changes.
    pub fn load_with_digest(path: &Path) -> Result<(Self, String)> {
        let text = crate::io::read_user_file(path, MAX_DESIGN_BYTES)?;
        let digest = crate::io::manifest::digest_hex(text.as_bytes());
        Ok((Self::from_json(&text, path)?, digest))
    }
}

/// Regroups a version 1 design (one flat object) into version 2's
/// controller, cut, request and result.
fn from_version_1(v: serde_json::Value) -> std::result::Result<serde_json::Value, String> {
    let serde_json::Value::Object(mut flat) = v else {
        return Err("expected a JSON object".into());
    };
    let mut take = |k: &str| flat.remove(k);
    let mut obj = serde_json::Map::new();
    let group = |keys: &[(&str, &str)], take: &mut dyn FnMut(&str) -> Option<serde_json::Value>| {
        let mut m = serde_json::Map::new();
        for (from, to) in keys {
            if let Some(x) = take(from) {
                m.insert((*to).into(), x);
            }
        }
        serde_json::Value::Object(m)
    };
    for k in ["format", "generator", "units", "mass_properties"] {
        if let Some(x) = take(k) {
            obj.insert(k.into(), x);
        }
    }
    take("version");
    obj.insert("version".into(), DESIGN_VERSION.into());
    let controller = group(
        &[
            ("outline_name", "name"),
            ("outline", "outline"),
            ("handle", "handle"),
            ("material", "material"),
            ("weight", "weight"),
            ("cells", "cells"),
        ],
        &mut take,
    );
    let cut = group(
        &[
            ("holes", "holes"),
            ("sockets", "sockets"),
            ("balls", "balls"),
        ],
        &mut take,
    );
    let request = group(
        &[
            ("target", "target"),
            ("target_source", "target_source"),
            ("options", "options"),
            ("model", "model"),
        ],
        &mut take,
    );
    let result = group(
        &[
            ("predicted", "predicted"),
            ("costs", "costs"),
            ("reachable", "reachable"),
            ("solver", "solver"),
        ],
        &mut take,
    );
    obj.insert("controller".into(), controller);
    obj.insert("cut".into(), cut);
    obj.insert("request".into(), request);
    obj.insert("result".into(), result);
    if let Some(k) = flat.keys().next() {
        return Err(format!("version 1 field '{k}' is not known"));
    }
    Ok(serde_json::Value::Object(obj))
}
