//! A study folder's definition, `study.json`: what kind of study, its
//! options, the handle, and the sample controllers (a calibration, with
//! their mass properties from the kit's `controllers.csv`) or the test
//! controllers with their target shapes (a user study, from each design's
//! `design.json`). Made by [`new_calibration`] and [`new_user_study`],
//! read by [`Study::open`] (any version up to [`STUDY_VERSION`]).
//!
//! # Units
//! mm, g, g·mm², g·mm.

use super::options::StudyOptions;
use crate::document::Design;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `study.json`'s `format`.
pub const STUDY_FORMAT: &str = "heft-study";
/// `study.json`'s version written; every version up to it is read.
pub const STUDY_VERSION: u32 = 1;
/// Largest `study.json` heft reads, bytes.
pub const MAX_STUDY_BYTES: u64 = 4 << 20;
/// Most sample controllers of a calibration.
pub const MAX_SAMPLES: usize = 256;
/// Most test controllers of a user study.
pub const MAX_DESIGNS: usize = 26;
/// Smallest `|M_x|` of a sample off the axis, g·mm (a kit writes 0 for
/// those on it).
pub const MIN_OFF_AXIS_G_MM: f64 = 1e-6;
/// The definition's file name in a study folder.
pub const STUDY_FILE: &str = "study.json";

/// What a study measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StudyKind {
    /// The perception experiment (Sec. 4.1): participants resize the
    /// evaluation model to what they feel of each sample controller.
    Calibration,
    /// The user study (Sec. 6.2): participants pick the test controller
    /// that matches a shown shape.
    UserStudy,
}

/// A sample controller of a calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sample {
    /// Its id in the kit (`C01`…), as `responses.csv` names it.
    pub id: String,
    /// Mass, g, when the kit gives it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_g: Option<f64>,
    /// `I_x` about the handle centre, g·mm².
    pub ix_g_mm2: f64,
    /// `I_y`, g·mm².
    pub iy_g_mm2: f64,
    /// `M_y`, g·mm.
    pub my_g_mm: f64,
    /// `M_x`, g·mm, for an asymmetric kit's controllers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mx_g_mm: Option<f64>,
}

impl Sample {
    /// `[I_x, I_y, M_y]`.
    pub fn features(&self) -> [f64; 3] {
        [self.ix_g_mm2, self.iy_g_mm2, self.my_g_mm]
    }

    /// Whether its centre of mass is off the handle axis (an asymmetric
    /// kit's off-axis controller): the participant then also places where
    /// they feel it.
    pub fn is_off_axis(&self) -> bool {
        self.mx_g_mm.is_some_and(|m| m.abs() > MIN_OFF_AXIS_G_MM)
    }
}

/// A test controller of a user study and the shape it was designed for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestDesign {
    /// Its id: `T1`…, the number written on it.
    pub id: String,
    /// The design folder it was read from, as given.
    pub folder: String,
    /// The target shape, `[length, width]` mm: what the participant is shown.
    pub target_mm: [f64; 2],
    /// What the design's model predicts is felt, `[length, width]` mm.
    pub predicted_mm: [f64; 2],
    /// Mass, g.
    pub mass_g: f64,
    /// `[I_x g·mm², I_y g·mm², M_y g·mm]`.
    pub features: [f64; 3],
}

/// The handle, as the virtual handle is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandleSize {
    /// Extent across, mm.
    pub width_mm: f64,
    /// Extent along, mm.
    pub length_mm: f64,
}

/// `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// [`STUDY_FORMAT`].
    pub format: String,
    /// Its version, at most [`STUDY_VERSION`].
    pub version: u32,
    /// heft's version that made it.
    pub generator: String,
    /// What it measures.
    pub kind: StudyKind,
    /// The protocol's numbers.
    #[serde(default)]
    pub options: StudyOptions,
    /// The handle of every controller.
    pub handle: HandleSize,
    /// The reference controller's plate, `[length, width]` mm (length from
    /// the handle's centre to its far edge): a plain plate whose real shape
    /// is what the participant sees.
    pub reference_mm: [f64; 2],
    /// The sample controllers (a calibration).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub samples: Vec<Sample>,
    /// The test controllers (a user study).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub designs: Vec<TestDesign>,
}

/// An open study: its folder and its definition.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// The folder.
    pub dir: PathBuf,
    /// `study.json`.
    pub file: StudyFile,
}

/// Whether `id` may name a participant or a controller: 1 to 32 ASCII
/// letters, digits, `-` or `_`.
pub fn is_valid_id(id: &str) -> bool {
    (1..=32).contains(&id.len())
        && id
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

impl Study {
    /// Opens the study in `dir`, naming what is wrong: not a folder, no
    /// `study.json`, a file of another format, a newer version, a field out
    /// of range.
    pub fn open(dir: &Path) -> Result<Self> {
        if !dir.is_dir() {
            return Err(Error::bad_file(
                dir,
                "is not a folder (a study folder is made by `heft study new`)",
            ));
        }
        let path = dir.join(STUDY_FILE);
        if !path.is_file() {
            return Err(Error::bad_file(
                dir,
                format!("is not a study folder: it has no {STUDY_FILE} (make one with `heft study new`)"),
            ));
        }
        let text = crate::io::read_user_file(&path, MAX_STUDY_BYTES)?;
        let file = StudyFile::from_json(&text, &path)?;
        Ok(Study {
            dir: dir.to_path_buf(),
            file,
        })
    }

    /// The number of items a trial shows: samples or test designs.
    pub fn items(&self) -> usize {
        match self.file.kind {
            StudyKind::Calibration => self.file.samples.len(),
            StudyKind::UserStudy => self.file.designs.len(),
        }
    }

    /// `participant`'s trials in their order ([`super::plan`]).
    pub fn plan(&self, participant: &str) -> Vec<super::plan::PlannedTrial> {
        let o = &self.file.options;
        match self.file.kind {
            StudyKind::Calibration => super::plan::calibration(self.items(), o, participant),
            StudyKind::UserStudy => super::plan::user_study(self.items(), o, participant),
        }
    }

    /// Trials in every participant's plan: items × 2 initial sizes ×
    /// repetitions (calibration), items × repetitions (user study).
    pub fn trials_per_participant(&self) -> usize {
        let o = &self.file.options;
        match self.file.kind {
            StudyKind::Calibration => self.items() * 2 * o.repetitions,
            StudyKind::UserStudy => self.items() * o.choice_repetitions,
        }
    }

    /// The id of item `k`.
    pub fn item_id(&self, k: usize) -> &str {
        match self.file.kind {
            StudyKind::Calibration => &self.file.samples[k].id,
            StudyKind::UserStudy => &self.file.designs[k].id,
        }
    }
}

impl StudyFile {
    /// A definition of this heft's version, with the default reference plate.
    pub fn new(
        kind: StudyKind,
        options: StudyOptions,
        handle: HandleSize,
        samples: Vec<Sample>,
        designs: Vec<TestDesign>,
    ) -> Self {
        StudyFile {
            format: STUDY_FORMAT.into(),
            version: STUDY_VERSION,
            generator: format!("heft {}", env!("CARGO_PKG_VERSION")),
            kind,
            options,
            handle,
            reference_mm: DEFAULT_REFERENCE_MM,
            samples,
            designs,
        }
    }

    /// Parses and checks `study.json`'s text; `origin` names it in errors.
    pub fn from_json(text: &str, origin: &Path) -> Result<Self> {
        let bad = |m: String| Error::bad_file(origin, m);
        let v: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| bad(format!("line {} column {}: {e}", e.line(), e.column())))?;
        match v.get("format").and_then(|f| f.as_str()) {
            Some(STUDY_FORMAT) => {}
            other => {
                return Err(bad(format!(
                    "format is {other:?}, expected \"{STUDY_FORMAT}\""
                )))
            }
        }
        match v.get("version").and_then(|f| f.as_u64()) {
            Some(n) if (1..=u64::from(STUDY_VERSION)).contains(&n) => {}
            other => {
                return Err(bad(format!(
                    "version is {other:?}: this heft reads study versions 1 to {STUDY_VERSION} (a newer heft made it?)"
                )))
            }
        }
        let file: StudyFile = serde_json::from_value(v).map_err(|e| bad(e.to_string()))?;
        file.validate().map_err(|e| bad(e.to_string()))?;
        Ok(file)
    }

    /// Checks the definition: options in range, items present, unique and
    /// well named, mass properties finite.
    pub fn validate(&self) -> Result<()> {
        let wrong = |m: String| Error::invalid("study", m);
        self.options.validate()?;
        let (ids, max): (Vec<&str>, usize) = match self.kind {
            StudyKind::Calibration => (
                self.samples.iter().map(|s| s.id.as_str()).collect(),
                MAX_SAMPLES,
            ),
            StudyKind::UserStudy => (
                self.designs.iter().map(|d| d.id.as_str()).collect(),
                MAX_DESIGNS,
            ),
        };
        let what = match self.kind {
            StudyKind::Calibration => "samples",
            StudyKind::UserStudy => "designs",
        };
        if ids.is_empty() || ids.len() > max {
            return Err(wrong(format!(
                "{what}: {} listed, expected 1 to {max}",
                ids.len()
            )));
        }
        if self.kind == StudyKind::UserStudy && ids.len() < 2 {
            return Err(wrong(format!(
                "{what}: a user study needs at least 2 test controllers to choose from"
            )));
        }
        for (k, id) in ids.iter().enumerate() {
            if !is_valid_id(id) {
                return Err(wrong(format!(
                    "{what}[{k}].id '{id}': expected 1 to 32 letters, digits, - or _"
                )));
            }
            if ids[..k].contains(id) {
                return Err(wrong(format!("{what}[{k}].id '{id}' appears twice")));
            }
        }
        for (k, s) in self.samples.iter().enumerate() {
            let f = s.features();
            if !(f[0] > 0.0 && f[1] > 0.0 && f.iter().all(|v| v.is_finite()))
                || s.mx_g_mm.is_some_and(|v| !v.is_finite())
            {
                return Err(wrong(format!("samples[{k}] ('{}'): mass properties must be finite with positive moments of inertia", s.id)));
            }
        }
        for (k, d) in self.designs.iter().enumerate() {
            if !d
                .target_mm
                .iter()
                .chain(&d.predicted_mm)
                .all(|v| v.is_finite() && *v > 0.0)
            {
                return Err(wrong(format!(
                    "designs[{k}] ('{}'): sizes must be positive",
                    d.id
                )));
            }
        }
        let h = self.handle;
        if !(h.width_mm > 0.0 && h.length_mm > 0.0 && h.width_mm <= 1000.0 && h.length_mm <= 1000.0)
        {
            return Err(wrong(
                "handle: expected a width and length of more than 0 and at most 1000 mm".into(),
            ));
        }
        if !self
            .reference_mm
            .iter()
            .all(|v| v.is_finite() && *v > 0.0 && *v <= 10_000.0)
        {
            return Err(wrong(
                "reference_mm: expected two sizes of more than 0 and at most 10000 mm".into(),
            ));
        }
        Ok(())
    }

    /// The definition as pretty JSON.
    pub fn to_json(&self) -> Result<String> {
        let mut s = serde_json::to_string_pretty(self)
            .map_err(|e| Error::Internal(format!("study.json does not serialize: {e}")))?;
        s.push('\n');
        Ok(s)
    }
}

/// Default reference controller's plate, `[length, width]` mm.
pub const DEFAULT_REFERENCE_MM: [f64; 2] = [300.0, 160.0];

/// A calibration's definition from the kit in `kit_dir`: its
/// `controllers.csv` (the mass properties) and a controller's
/// `design.json` for the handle (the kit's default when there is none).
pub fn new_calibration(kit_dir: &Path, options: StudyOptions) -> Result<StudyFile> {
    let table = kit_dir.join("controllers.csv");
    if !table.is_file() {
        return Err(Error::bad_file(
            kit_dir,
            "has no controllers.csv with the sample controllers' mass properties (is it a folder made by `heft kit`?)",
        ));
    }
    let (features, mx, mass) = crate::perception::data::read_kit_table(&table)?;
    let mut samples = Vec::with_capacity(features.len());
    for (id, f) in &features {
        samples.push(Sample {
            id: id.clone(),
            mass_g: mass.as_ref().and_then(|m| m.get(id).copied()),
            ix_g_mm2: f[0],
            iy_g_mm2: f[1],
            my_g_mm: f[2],
            mx_g_mm: mx.as_ref().and_then(|m| m.get(id).copied()),
        });
    }
    let handle = samples
        .iter()
        .map(|s| kit_dir.join(&s.id).join("design.json"))
        .find(|p| p.is_file())
        .map(|p| Design::load(&p))
        .transpose()?
        .map_or(
            HandleSize {
                width_mm: crate::kit::KitOptions::default().handle.width_mm,
                length_mm: crate::kit::KitOptions::default().handle.length_mm,
            },
            |d| HandleSize {
                width_mm: d.controller.handle.width_mm,
                length_mm: d.controller.handle.length_mm,
            },
        );
    let file = StudyFile::new(StudyKind::Calibration, options, handle, samples, Vec::new());
    file.validate()
        .map_err(|e| Error::bad_file(&table, e.to_string()))?;
    Ok(file)
}

/// A user study's definition from design folders (each with a
/// `design.json` made for a target shape), numbered `T1`… in the order given.
pub fn new_user_study(design_dirs: &[PathBuf], options: StudyOptions) -> Result<StudyFile> {
    if !(2..=MAX_DESIGNS).contains(&design_dirs.len()) {
        return Err(Error::invalid(
            "designs",
            format!(
                "{} design folders: a user study takes 2 to {MAX_DESIGNS}",
                design_dirs.len()
            ),
        ));
    }
    let mut designs = Vec::with_capacity(design_dirs.len());
    let mut handle = None;
    for (k, dir) in design_dirs.iter().enumerate() {
        let path = if dir.is_dir() {
            dir.join("design.json")
        } else {
            dir.clone()
        };
        if !path.is_file() {
            return Err(Error::bad_file(
                dir,
                "has no design.json (a folder made by `heft design --out`)",
            ));
        }
        let d = Design::load(&path)?;
        let Some(target) = d.target() else {
            return Err(Error::bad_file(&path, "request.target: the design was made for no target shape, so there is nothing to show the participant"));
        };
        handle.get_or_insert(HandleSize {
            width_mm: d.controller.handle.width_mm,
            length_mm: d.controller.handle.length_mm,
        });
        designs.push(TestDesign {
            id: format!("T{}", k + 1),
            folder: dir.display().to_string(),
            target_mm: [target.length_mm, target.width_mm],
            predicted_mm: [d.result.predicted.length_mm, d.result.predicted.width_mm],
            mass_g: d.mass_properties.mass_g,
            features: d.mass_properties.features(),
        });
    }
    let handle = handle.ok_or_else(|| Error::Internal("no designs".into()))?;
    let file = StudyFile::new(StudyKind::UserStudy, options, handle, Vec::new(), designs);
    file.validate()?;
    Ok(file)
}
