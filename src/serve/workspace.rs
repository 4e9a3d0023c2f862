//! One page's workspace: its uploads (target models and perception
//! models), the design session it re-designs in (cached while the outline,
//! material, weight, model and options stay the same: a target change
//! re-uses the grid, web rules and reachable region and warm-starts), and
//! its current design, which the checks and the downloads read.
//!
//! Requests of one session are served one at a time; a design request
//! whose `seq` is below one the session has already received is answered
//! 409 when its turn comes, so a drag's stale requests are dropped.
//!
//! # Units
//! mm, g, handle frame.

use super::body::{CheckBody, DesignBody, ModelChoice, TargetBody};
use super::sessions::{Held, State};
use crate::app::export::CheckSpec;
use crate::app::session::{DesignSession, SessionRequest};
use crate::app::target::TargetSpec;
use crate::design::DesignOptions;
use crate::document::Design;
use crate::error::{Error, Field, Result};
use crate::import::from_model::HandleSpec;
use crate::import::model::{Model3, ModelUnits};
use crate::material::{DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use crate::outline::{Bound, ShapeSize};
use crate::perception::{Model, ModelFile};
use crate::preview::Overlay;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// Most target models a session keeps; an older one is dropped.
pub const MAX_UPLOADS_PER_SESSION: usize = 4;
/// Most triangles of a model sent to the page's 3D view (every k-th
/// triangle beyond it).
pub const MAX_VIEW_TRIANGLES: usize = 100_000;

/// An uploaded target model.
#[derive(Debug)]
struct Upload {
    id: String,
    name: String,
    bytes: Vec<u8>,
    _held: Held,
    /// The model read with these units.
    parsed: Option<(Option<ModelUnits>, Arc<Model3>)>,
}

/// An uploaded perception model.
#[derive(Debug)]
struct PerceptionUpload {
    id: String,
    name: String,
    file: ModelFile,
}

/// The current design of a session and how it is drawn.
#[derive(Debug, Clone)]
struct Current {
    design: Design,
    preview_svg: String,
}

/// One page's state.
#[derive(Debug, Default)]
pub struct Workspace {
    uploads: Vec<Upload>,
    perception: Vec<PerceptionUpload>,
    next_upload: u64,
    session: DesignSession,
    current: Option<Current>,
}

fn units_of(text: Option<&str>) -> Result<Option<ModelUnits>> {
    match text {
        None => Ok(None),
        Some("mm") => Ok(Some(ModelUnits::Mm)),
        Some("cm") => Ok(Some(ModelUnits::Cm)),
        Some("m") => Ok(Some(ModelUnits::M)),
        Some(other) => Err(Error::invalid(
            "units",
            format!("'{other}': expected mm, cm or m"),
        )),
    }
}

/// A file name of an upload: its last component, printable, for messages
/// and the format (by extension) only.
fn upload_name(name: &str) -> Result<String> {
    let base = name.rsplit(['/', '\\']).next().unwrap_or("");
    if base.is_empty() || base.len() > 255 || base.chars().any(char::is_control) {
        return Err(Error::invalid(
            "name",
            "expected the uploaded file's name, e.g. sword.obj",
        ));
    }
    Ok(base.to_string())
}

/// A model's triangles for the 3D view: positions flattened (mm, model
/// coordinates, 0.01 mm), triangles flattened, at most
/// [`MAX_VIEW_TRIANGLES`] (every k-th beyond it).
fn view_mesh(m: &Model3) -> Value {
    let count = m.placed_triangle_count();
    let step = count.div_ceil(MAX_VIEW_TRIANGLES).max(1);
    let mut index = HashMap::new();
    let mut positions: Vec<f64> = Vec::new();
    let mut triangles: Vec<u32> = Vec::new();
    for t in m.placed_triangles().step_by(step) {
        for p in t {
            let p = p.map(|x| (x * 100.0).round() / 100.0);
            let next = u32::try_from(index.len()).unwrap_or(u32::MAX);
            let i = *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
                positions.extend(p);
                next
            });
            triangles.push(i);
        }
    }
    json!({
        "positions_mm": positions,
        "triangles": triangles,
        "shown_triangles": triangles.len() / 3,
        "triangles_in_model": count,
    })
}

impl Workspace {
    /// Reads an uploaded target model and keeps it; answers its id, parts
    /// and the mesh to show.
    pub fn upload_target(
        &mut self,
        state: &State,
        name: &str,
        units: Option<&str>,
        bytes: Vec<u8>,
    ) -> Result<Value> {
        let name = upload_name(name)?;
        let units = units_of(units)?;
        let model = Model3::from_bytes(&bytes, Path::new(&name), units)?;
        let held = state.hold(bytes.len() as u64)?;
        self.next_upload += 1;
        let id = format!("u{}", self.next_upload);
        let guess = crate::import::handle_guess::guess_handle(&model);
        let reply = json!({
            "id": id,
            "name": name,
            "parts": model.part_names(),
            "handle_guess": guess.map(guess_json),
            "triangles": model.placed_triangle_count(),
            "warnings": model.warnings,
            "mesh": view_mesh(&model),
        });
        if self.uploads.len() >= MAX_UPLOADS_PER_SESSION {
            self.uploads.remove(0);
        }
        self.uploads.push(Upload {
            id,
            name,
            bytes,
            _held: held,
            parsed: Some((units, Arc::new(model))),
        });
        Ok(reply)
    }

    /// Reads an uploaded perception model JSON and keeps it.
    pub fn upload_model(&mut self, name: &str, bytes: &[u8]) -> Result<Value> {
        let name = upload_name(name)?;
        let text = std::str::from_utf8(bytes)
            .map_err(|_| Error::invalid(name.clone(), "a perception model is UTF-8 JSON"))?;
        let model = Model::from_json(text, Path::new(&name))?;
        self.next_upload += 1;
        let id = format!("m{}", self.next_upload);
        let reply = json!({"id": id, "name": name, "family": model.file.family});
        if self.perception.len() >= MAX_UPLOADS_PER_SESSION {
            self.perception.remove(0);
        }
        self.perception.push(PerceptionUpload {
            id,
            name,
            file: model.file,
        });
        Ok(reply)
    }

    /// The uploaded model `id`, read with `units`.
    fn target_model(
        &mut self,
        id: &str,
        units: Option<ModelUnits>,
    ) -> Result<(Arc<Model3>, String)> {
        let up = self
            .uploads
            .iter_mut()
            .find(|u| u.id == id)
            .ok_or_else(|| Error::UnknownName {
                kind: "upload",
                name: id.into(),
                known: "the ids answered by POST /api/sessions/{id}/uploads".into(),
            })?;
        if let Some((u, m)) = &up.parsed {
            if *u == units {
                return Ok((m.clone(), up.name.clone()));
            }
        }
        let m = Arc::new(Model3::from_bytes(&up.bytes, Path::new(&up.name), units)?);
        up.parsed = Some((units, m.clone()));
        Ok((m, up.name.clone()))
    }

    /// A key naming the perception model chosen and its source for
    /// `design.json`; an unknown file or upload is refused here.
    fn model_key(&self, state: &State, choice: &ModelChoice) -> Result<(String, String)> {
        match choice {
            ModelChoice::Prior => Ok(("prior".into(), "embedded".into())),
            ModelChoice::TrueSize => Ok(("true-size".into(), "embedded".into())),
            ModelChoice::File(name) => {
                state.model_file(name)?;
                Ok((format!("file:{name}"), name.clone()))
            }
            ModelChoice::Upload(id) => {
                let up = self.perception_upload(id)?;
                Ok((format!("upload:{id}"), up.name.clone()))
            }
        }
    }

    /// The uploaded perception model `id`.
    fn perception_upload(&self, id: &str) -> Result<&PerceptionUpload> {
        perception_upload(&self.perception, id)
    }

    /// Designs for a request: the body translated into the application's
    /// [`SessionRequest`], designed in the page's [`DesignSession`], and the
    /// answer translated into the reply (with the preview and the report).
    pub fn design(&mut self, state: &State, b: &DesignBody) -> Result<Value> {
        let t0 = Instant::now();
        let mut options = DesignOptions::default();
        if let Some(m) = b.max_mass_g {
            options.max_mass_g = m;
        }
        if let Some(r) = b.rounding {
            options.rounding = r;
        }
        if let Some(o) = b.objective {
            options.objective = o;
        }
        let units = units_of(b.units.as_deref())?;
        let bound = b
            .bound_mm
            .map(|v| Bound::from_array(v, Field::Bound))
            .transpose()?;
        let target = self.target_spec(&b.target, units)?;
        let (model_key, model_source) = self.model_key(state, &b.model)?;
        let req = SessionRequest {
            target,
            target_key: format!("{:?}", (&b.target, units)),
            bound,
            outline: b.outline.clone(),
            material: b
                .material
                .clone()
                .unwrap_or_else(|| DEFAULT_MATERIAL.into()),
            weight: b.weight.clone().unwrap_or_else(|| DEFAULT_WEIGHT.into()),
            fit: b.fit,
            options,
            grid: crate::app::design::GridSpec {
                symmetry: b.symmetry,
                ..Default::default()
            },
            model_key,
            model_source,
            explain: b.explain,
            target_offset_mm: match b.target {
                TargetBody::Size { offset_mm, .. } => offset_mm,
                _ => None,
            },
            // The structural analysis with the settled request, as what
            // it would take: a drag's re-designs answer at once.
            structure: b
                .explain
                .then(crate::app::structure::StructureSpec::default),
        };
        let perception = &self.perception;
        let done = self
            .session
            .design(&req, || perception_model(state, perception, &b.model))?;
        let t_render = Instant::now();
        let design = done.design;
        let overlay =
            Overlay {
                bound_mm: design
                    .request
                    .target_source
                    .as_ref()
                    .and_then(|s| s.bound_mm)
                    .filter(|_| done.target_outline_mm.is_some()),
                target_outline_mm: done.target_outline_mm,
                stress: done.analysis.as_ref().filter(|_| b.stress_map).map(|a| {
                    crate::preview::StressMap::of(a, crate::structure::DEFAULT_MIN_SAFETY)
                }),
            };
        let preview_svg = crate::preview::render_with(&design, &overlay);
        let report = crate::report::render(&design, None);
        let render_ms = t_render.elapsed().as_secs_f64() * 1e3;
        let reply = json!({
            "seq": b.seq,
            "summary": summary(&design),
            "report": report,
            "warnings": done.warnings,
            "frame": done.frame.map(|f| json!({"origin_mm": f.origin, "axes": f.axes})),
            "preview_svg": preview_svg,
            "design": design,
            "session_reused": done.session_reused,
            "timings_ms": {
                "open_session": done.open_ms,
                "design": done.design_ms,
                "assemble": done.assemble_ms,
                "render": render_ms,
                "total": t0.elapsed().as_secs_f64() * 1e3,
            },
        });
        self.current = Some(Current {
            design,
            preview_svg,
        });
        Ok(reply)
    }

    /// The application's target of a request's target.
    fn target_spec(
        &mut self,
        target: &TargetBody,
        units: Option<ModelUnits>,
    ) -> Result<TargetSpec> {
        Ok(match target {
            TargetBody::Size {
                length_mm,
                width_mm,
                ..
            } => {
                let s = ShapeSize {
                    length_mm: *length_mm,
                    width_mm: *width_mm,
                };
                s.validate(Field::TargetSize)?;
                TargetSpec::Size(s)
            }
            TargetBody::Template(name) => TargetSpec::Template(name.clone()),
            TargetBody::Upload {
                id,
                handle_node,
                handle,
            } => {
                let handle = match (handle_node, handle) {
                    (Some(n), None) => HandleSpec::Named(n.clone()),
                    (None, Some(h)) => HandleSpec::Explicit {
                        point: h.point,
                        axis: h.axis,
                        normal: h.normal,
                    },
                    _ => {
                        return Err(Error::invalid(
                            "target.upload",
                            "give the handle: handle_node, or handle {point, axis, normal}",
                        ))
                    }
                };
                let (model, name) = self.target_model(id, units)?;
                TargetSpec::Loaded {
                    model,
                    name,
                    handle,
                }
            }
        })
    }

    /// Makes an uploaded `design.json` (read and validated as `heft check`
    /// reads one) the session's current design.
    pub fn load_design(&mut self, bytes: &[u8]) -> Result<Value> {
        let text = std::str::from_utf8(bytes)
            .map_err(|_| Error::invalid("design.json", "expected UTF-8 JSON"))?;
        let design = Design::from_json(text, Path::new("design.json"))?;
        let overlay = Overlay {
            target_outline_mm: None,
            bound_mm: design
                .request
                .target_source
                .as_ref()
                .and_then(|s| s.bound_mm),
            stress: None,
        };
        let preview_svg = crate::preview::render_with(&design, &overlay);
        let reply = json!({
            "summary": summary(&design),
            "report": crate::report::render(&design, None),
            "preview_svg": preview_svg,
            "design": design,
        });
        self.current = Some(Current {
            design,
            preview_svg,
        });
        Ok(reply)
    }

    fn current(&self) -> Result<&Current> {
        self.current.as_ref().ok_or_else(|| {
            Error::invalid(
                "session",
                "has no design yet: POST /api/sessions/{id}/design first",
            )
        })
    }

    /// Runs the manufacturability checks on the current design.
    pub fn check(&self, b: &CheckBody) -> Result<Value> {
        let cur = self.current()?;
        let spec = CheckSpec {
            margin_mm: b.margin_mm,
            max_mass_g: b.max_mass_g,
            min_web_mm: b.min_web_mm,
            kerf_mm: b.kerf_mm,
            bed: match (&b.printer, b.bed_mm) {
                (Some(name), _) => crate::app::export::BedChoice::Printer(
                    crate::printer::Printers::builtin().get(name)?.clone(),
                ),
                (None, Some(bed)) => crate::app::export::BedChoice::Size(bed),
                (None, None) => crate::app::export::BedChoice::Default,
            },
            bound: None,
            ..CheckSpec::default()
        };
        spec.validate()?;
        let checked = crate::app::check(&cur.design, &spec)?;
        Ok(json!({
            "passed": checked.passed(),
            "failed": checked.failed(),
            "options": checked.options,
            "checks": checked.reports,
            "table": crate::fabricate::checks::table(&checked.reports),
        }))
    }

    /// A file of the current design: `design.json`, `preview.svg`, a
    /// format's file (`dxf`, `svg`, `stl`, `3mf`, `pdf`) or `zip` (every
    /// format with `design.json` and `preview.svg`): its name, MIME type and
    /// bytes.
    pub fn file(&self, what: &str, kerf_mm: f64) -> Result<(String, &'static str, Vec<u8>)> {
        let cur = self.current()?;
        let options = heft_formats::ExportOptions {
            kerf_mm: crate::parse::in_range(
                "kerf_mm",
                kerf_mm,
                0.0,
                heft_formats::kerf::MAX_KERF_MM,
            )?,
            ..heft_formats::ExportOptions::default()
        };
        match what {
            "design.json" => Ok((
                "design.json".into(),
                "application/json",
                cur.design.to_json()?.into_bytes(),
            )),
            "preview.svg" => Ok((
                "preview.svg".into(),
                "image/svg+xml",
                cur.preview_svg.clone().into_bytes(),
            )),
            "zip" => {
                let formats = crate::fabricate::parse_formats("all")?;
                let mut files = crate::app::render_checked(&cur.design, &formats, &options)?
                    .into_iter()
                    .map(|(n, b)| (n.to_string(), b))
                    .collect::<Vec<_>>();
                files.push(("design.json".into(), cur.design.to_json()?.into_bytes()));
                files.push(("preview.svg".into(), cur.preview_svg.clone().into_bytes()));
                let bytes = zip_of(&files)?;
                Ok(("heft-design.zip".into(), "application/zip", bytes))
            }
            format => {
                let formats = crate::fabricate::parse_formats(format)?;
                let mut files = crate::app::render_checked(&cur.design, &formats, &options)?;
                let (name, bytes) = files
                    .pop()
                    .ok_or_else(|| Error::Internal(format!("{format} rendered no file")))?;
                Ok((name.to_string(), mime_of(name), bytes))
            }
        }
    }
}

/// The uploaded perception model `id` among `uploads`.
fn perception_upload<'a>(
    uploads: &'a [PerceptionUpload],
    id: &str,
) -> Result<&'a PerceptionUpload> {
    uploads
        .iter()
        .find(|u| u.id == id)
        .ok_or_else(|| Error::UnknownName {
            kind: "perception model upload",
            name: id.into(),
            known: uploads
                .iter()
                .map(|u| u.id.clone())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// The perception model chosen, loaded (for a new design session).
fn perception_model(
    state: &State,
    uploads: &[PerceptionUpload],
    choice: &ModelChoice,
) -> Result<Model> {
    match choice {
        ModelChoice::Prior => Ok(Model::default_model()),
        ModelChoice::TrueSize => Ok(Model::true_size_prior()),
        ModelChoice::File(name) => Model::load(&state.model_file(name)?),
        ModelChoice::Upload(id) => {
            let up = perception_upload(uploads, id)?;
            Model::from_file(up.file.clone(), Path::new(&up.name))
        }
    }
}

/// The MIME type of a file heft writes, by its extension.
fn mime_of(name: &str) -> &'static str {
    match name.rsplit('.').next() {
        Some("svg") => "image/svg+xml",
        Some("pdf") => "application/pdf",
        Some("dxf") => "application/dxf",
        Some("stl") => "model/stl",
        Some("3mf") => "model/3mf",
        Some("step") => "model/step",
        Some("json") => "application/json",
        _ => "application/octet-stream",
    }
}

/// A zip archive of `files` (deflated, fixed time stamps: the same design
/// gives the same bytes).
fn zip_of(files: &[(String, Vec<u8>)]) -> Result<Vec<u8>> {
    use std::io::Write as _;
    let fail = |e: String| Error::Internal(format!("zip: {e}"));
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    for (name, bytes) in files {
        zip.start_file(name.as_str(), opts)
            .map_err(|e| fail(e.to_string()))?;
        zip.write_all(bytes).map_err(|e| fail(e.to_string()))?;
    }
    Ok(zip.finish().map_err(|e| fail(e.to_string()))?.into_inner())
}

/// The numbers the page shows: target, prediction, mass, cost `E` (absent
/// for a design without costs), counts,
/// whether the target is reached.
fn summary(d: &Design) -> Value {
    let size = |s: ShapeSize| json!({"length_mm": s.length_mm, "width_mm": s.width_mm});
    json!({
        "target_mm": d.target().map(size),
        "predicted_mm": size(d.result.predicted),
        "mass_g": d.mass_properties.mass_g,
        "cost": d.result.costs.as_ref().map(|c| c.refined.total),
        "balls": d.cut.balls.len(),
        "carvings": d.cut.holes.len(),
        "reachable": d.is_reachable(),
        "material": d.controller.material.name,
        "weight": d.controller.weight.name,
    })
}

/// A handle guess as the page reads it: `{"part", "why"}` or `{"point_mm",
/// "axis", "normal", "why"}`.
fn guess_json(g: crate::import::handle_guess::HandleGuess) -> Value {
    use crate::import::handle_guess::GuessedHandle;
    match g.handle {
        GuessedHandle::Part(part) => json!({"part": part, "why": g.why}),
        GuessedHandle::Frame {
            point_mm,
            axis,
            normal,
        } => json!({"point_mm": point_mm, "axis": axis, "normal": normal, "why": g.why}),
    }
}
