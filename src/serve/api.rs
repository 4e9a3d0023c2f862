//! The JSON API of `heft serve`: routes a request to the state and answers
//! a reply; every failure is a JSON error with a status (400 a malformed
//! request, 403 another site's page or host, 404 an unknown route, session
//! or asset, 409 a superseded design request, 413 a body over the limit,
//! 415 a body without its type (JSON as `application/json`, a file as
//! `application/octet-stream` or its own type), 422 a request heft
//! understood but cannot meet — a bad file, an unknown name, an
//! unreachable mass limit — and 500 a bug in heft).
//!
//! | method | path | body | answer |
//! |---|---|---|---|
//! | GET | `/api/catalog` | | templates, outlines, materials, weights, roundings, formats, model files |
//! | POST | `/api/sessions` | | `{"session": id}` (201) |
//! | DELETE | `/api/sessions/{id}` | | 204 |
//! | POST | `/api/sessions/{id}/uploads?name=F[&kind=target\|model][&units=mm\|cm\|m]` | the file's bytes | the upload's id, parts, mesh (target) or family (model) |
//! | POST | `/api/sessions/{id}/design` | [`super::body::DesignBody`] | the design, its preview, report and summary |
//! | POST | `/api/sessions/{id}/design.json` | a `design.json` | the same, for that design |
//! | POST | `/api/sessions/{id}/check` | [`super::body::CheckBody`] | the check reports and table |
//! | GET | `/api/sessions/{id}/files/{what}[?kerf_mm=K]` | | `dxf`, `svg`, `stl`, `3mf`, `pdf`, `design.json`, `preview.svg` or `zip` |
//!
//! The study's routes, `/api/study/…`, are [`super::study`]'s.

use super::body::{self, CheckBody, DesignBody};
use super::lanes::{Lane, MAX_WAITING_PER_SESSION};
use super::sessions::{Slot, State};
use crate::error::{Error, Field};
use serde_json::{json, Value};

/// A value of the library's errors, spelled as the API's field of the same
/// value (the paths of [`super::body::DesignBody`] and
/// [`super::body::CheckBody`]).
pub fn field_name(field: &Field) -> &str {
    match field {
        Field::TargetSize => "target.size",
        Field::Target => "target",
        Field::Outline => "outline",
        Field::Bound | Field::Deform | Field::MaxSize => "bound_mm",
        Field::Handle => "target.upload.handle",
        Field::HandleNode => "target.upload.handle_node",
        Field::HandleSize => "target.upload.handle_size",
        Field::Normal => "target.upload.handle.normal",
        Field::Units => "units",
        Field::MaxMass => "max_mass_g",
        Field::Tolerance => "objective.tolerance_mm",
        Field::Fit => "fit",
        Field::Weight => "weight",
        Field::Kerf => "kerf_mm",
        Field::Bed => "bed_mm",
        Field::Printer => "printer",
        Field::MinWeb => "min_web_mm",
        Field::Margin => "margin_mm",
        Field::Formats => "formats",
        Field::Model => "model",
        Field::Symmetry => "symmetry",
        Field::TargetOffset => "target.size.offset_mm",
        Field::WShape
        | Field::WMass
        | Field::MinFeature
        | Field::MaxCarveRatio
        | Field::CellSize
        | Field::MaxIterations
        | Field::Count
        | Field::Participants
        | Field::Repetitions
        | Field::Noise
        | Field::BiasShare
        | Field::Simulate
        | Field::PlotY
        | Field::PlotFixed
        | Field::SwingAlpha
        | Field::SwingOmega
        | Field::MinSafety
        | Field::MaxDeflection
        | Field::MinFrequency
        | Field::Address
        | Field::Other(_) => field.name(),
    }
}

/// The method of a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// GET (and HEAD).
    Get,
    /// POST.
    Post,
    /// DELETE.
    Delete,
    /// Any other.
    Other,
}

/// A request as the router sees it.
#[derive(Debug, Clone, Copy)]
pub struct Request<'a> {
    /// The method.
    pub method: Method,
    /// The path, without the query.
    pub path: &'a str,
    /// The query, without `?`.
    pub query: &'a str,
    /// The body.
    pub body: &'a [u8],
    /// The body's `Content-Type`, if the request gave one.
    pub content_type: Option<&'a str>,
}

/// Largest `seq` a design request may carry: JavaScript's largest exact
/// integer, which the page's counter never reaches.
pub const MAX_SEQ: u64 = (1 << 53) - 1;

/// The reply refusing `req`'s body when it is not of `kind`.
pub(super) fn refused_body(req: &Request, kind: super::guard::BodyKind) -> Option<Reply> {
    let empty = req.body.iter().all(u8::is_ascii_whitespace);
    super::guard::body_refusal(kind, req.content_type, empty).map(|m| Reply::error(415, m))
}

/// An answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Reply {
    /// HTTP status.
    pub status: u16,
    /// MIME type of the body.
    pub content_type: &'static str,
    /// The body.
    pub body: Vec<u8>,
    /// For a download: the file name to save it as.
    pub file_name: Option<String>,
}

impl Reply {
    /// A JSON answer.
    pub fn json(status: u16, v: &Value) -> Self {
        Reply {
            status,
            content_type: "application/json",
            body: v.to_string().into_bytes(),
            file_name: None,
        }
    }

    /// A JSON error `{"error": message}`.
    pub fn error(status: u16, message: impl Into<String>) -> Self {
        Self::json(status, &json!({"error": message.into()}))
    }

    /// The error answer of a heft error: 400 for a malformed value, 422 for
    /// the user's other mistakes, 500 for heft's. A value is named by its
    /// field of the API ([`field_name`]).
    pub fn of_error(e: &Error) -> Self {
        match e {
            Error::InvalidInput { field, message } => {
                Self::error(400, format!("invalid {}: {message}", field_name(field)))
            }
            _ if e.is_user_error() => Self::error(422, e.to_string()),
            _ => Self::error(500, e.to_string()),
        }
    }
}

/// The value of `key` in a query string (percent-decoded), if given.
pub fn query_value(query: &str, key: &str) -> Option<String> {
    query.split('&').find_map(|kv| {
        let (k, v) = kv.split_once('=').unwrap_or((kv, ""));
        (k == key).then(|| percent_decode(v))
    })
}

/// Decodes `%XX` and `+` of a query value; a malformed escape is kept as it is.
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < b.len() => {
                let hex = |c: u8| (c as char).to_digit(16);
                match (hex(b[i + 1]), hex(b[i + 2])) {
                    (Some(h), Some(l)) => {
                        out.push(u8::try_from(h * 16 + l).unwrap_or(b'?'));
                        i += 2;
                    }
                    _ => out.push(b'%'),
                }
            }
            c => out.push(c),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Routes a request.
pub fn handle(state: &State, req: &Request) -> Reply {
    if !req.path.starts_with("/api/") {
        return asset(req);
    }
    let parts: Vec<&str> = req.path.trim_end_matches('/').split('/').skip(2).collect();
    match (req.method, parts.as_slice()) {
        (Method::Get, ["catalog"]) => catalog(state),
        (_, ["study", rest @ ..]) => super::study::handle(state, req, rest),
        (Method::Post, ["sessions"]) => Reply::json(201, &json!({"session": state.open()})),
        (Method::Delete, ["sessions", id]) => {
            if state.close(id) {
                Reply {
                    status: 204,
                    content_type: "application/json",
                    body: vec![],
                    file_name: None,
                }
            } else {
                unknown_session(id)
            }
        }
        (method, ["sessions", id, rest @ ..]) => {
            let Some(slot) = state.slot(id) else {
                return unknown_session(id);
            };
            use super::guard::BodyKind;
            let kind = match rest {
                ["design" | "check"] => Some(BodyKind::Json),
                ["design.json" | "uploads"] => Some(BodyKind::File),
                _ => None,
            };
            if let Some(refusal) = kind
                .filter(|_| method == Method::Post)
                .and_then(|k| refused_body(req, k))
            {
                return refusal;
            }
            // Work that computes is counted in its session while it waits
            // and runs (`lanes`).
            let computes =
                method == Method::Post && matches!(rest, ["design" | "check" | "uploads"]);
            let _queued = if computes {
                let Some(q) = slot.queue() else {
                    return too_many();
                };
                Some(q)
            } else {
                None
            };
            match (method, rest) {
                (Method::Post, ["design"]) => design(state, &slot, req),
                (Method::Post, ["design.json"]) => answer(slot.work().load_design(req.body)),
                (Method::Post, ["check"]) => {
                    let b: CheckBody = if req.body.iter().all(u8::is_ascii_whitespace) {
                        CheckBody::default()
                    } else {
                        match body::parse(req.body, "check") {
                            Ok(b) => b,
                            Err(e) => return Reply::of_error(&e),
                        }
                    };
                    let work = slot.work();
                    let w = &*work;
                    state.lanes.run(Lane::Slow, || answer(w.check(&b)))
                }
                (Method::Post, ["uploads"]) => upload(state, &slot, req),
                (Method::Get, ["files", what]) => file(&slot, req, what),
                _ => not_found(req),
            }
        }
        _ => not_found(req),
    }
}

/// A page or asset, read with GET.
fn asset(req: &Request) -> Reply {
    match (req.method, super::assets::find(req.path)) {
        (Method::Get, Some(a)) => Reply {
            status: 200,
            content_type: a.content_type,
            body: a.bytes.to_vec(),
            file_name: None,
        },
        (Method::Get, None) => Reply::error(404, format!("no page or asset at {}", req.path)),
        _ => Reply::error(405, "pages are read with GET"),
    }
}

/// `POST /api/sessions/ID/design`: a request superseded by a newer one of
/// the session is answered 409 when its turn comes.
fn design(state: &State, slot: &Slot, req: &Request) -> Reply {
    let b: DesignBody = match body::parse(req.body, "design") {
        Ok(b) => b,
        Err(e) => return Reply::of_error(&e),
    };
    if let Some(seq) = b.seq {
        if seq > MAX_SEQ {
            return Reply::error(
                400,
                format!("invalid seq: {seq}, expected a counter from 0 to {MAX_SEQ}"),
            );
        }
        slot.arrived(seq);
    }
    let superseded = || {
        b.seq.filter(|&s| s < slot.latest()).map(|seq| {
            Reply::json(
                409,
                &json!({
                    "error": format!("request {seq} was superseded by request {}", slot.latest()),
                    "stale": true,
                }),
            )
        })
    };
    let mut work = slot.work();
    if let Some(r) = superseded() {
        return r;
    }
    let lane = if b.explain { Lane::Slow } else { Lane::Quick };
    let w = &mut *work;
    state.lanes.run(lane, || {
        // Superseded while it waited for the lane: not computed.
        if let Some(r) = superseded() {
            return r;
        }
        answer(w.design(state, &b))
    })
}

/// 429: a session with [`MAX_WAITING_PER_SESSION`] requests in already.
fn too_many() -> Reply {
    Reply::error(
        429,
        format!("too many requests of this session at once (at most {MAX_WAITING_PER_SESSION} in): wait for an answer"),
    )
}

/// `POST /api/sessions/ID/uploads?name=FILE[&kind=target|model][&units=U]`.
fn upload(state: &State, slot: &Slot, req: &Request) -> Reply {
    let Some(name) = query_value(req.query, "name") else {
        return Reply::error(400, "invalid upload: give ?name=FILE (e.g. sword.obj)");
    };
    let units = query_value(req.query, "units");
    match query_value(req.query, "kind").as_deref() {
        None | Some("target") => {
            let mut work = slot.work();
            let w = &mut *work;
            state.lanes.run(Lane::Slow, || {
                answer(w.upload_target(state, &name, units.as_deref(), req.body.to_vec()))
            })
        }
        Some("model") => answer(slot.work().upload_model(&name, req.body)),
        Some(other) => Reply::error(
            400,
            format!("invalid kind '{other}': expected target or model"),
        ),
    }
}

/// `GET /api/sessions/ID/files/WHAT[?kerf_mm=K]`: a file of the current
/// design.
fn file(slot: &Slot, req: &Request, what: &str) -> Reply {
    let kerf = match query_value(req.query, "kerf_mm") {
        None => 0.0,
        Some(k) => match k.parse::<f64>() {
            Ok(v) => v,
            Err(_) => {
                return Reply::error(
                    400,
                    format!("invalid kerf_mm '{k}': expected a number of mm"),
                )
            }
        },
    };
    match slot.work().file(what, kerf) {
        Ok((name, content_type, bytes)) => Reply {
            status: 200,
            content_type,
            body: bytes,
            file_name: Some(name),
        },
        Err(e) => Reply::of_error(&e),
    }
}

fn answer(r: crate::error::Result<Value>) -> Reply {
    match r {
        Ok(v) => Reply::json(200, &v),
        Err(e) => Reply::of_error(&e),
    }
}

/// A session the server does not hold (closed, dropped, or the server
/// restarted): `session_gone` tells the page to open another and send its
/// state again.
fn unknown_session(id: &str) -> Reply {
    Reply::json(
        404,
        &json!({
            "error": format!("no session '{id}' (it was closed or dropped): POST /api/sessions opens one"),
            "session_gone": true,
        }),
    )
}

fn not_found(req: &Request) -> Reply {
    Reply::error(
        404,
        format!(
            "no endpoint {} {} (see the API table in the README)",
            match req.method {
                Method::Get => "GET",
                Method::Post => "POST",
                Method::Delete => "DELETE",
                Method::Other => "(method)",
            },
            req.path
        ),
    )
}

/// What the page offers: templates and outlines with their sizes,
/// materials, weights, fits, printers, roundings, formats and the model
/// files.
fn catalog(state: &State) -> Reply {
    let listing = match crate::import::templates::listing() {
        Ok(l) => l,
        Err(e) => return Reply::of_error(&e),
    };
    let entry = |t: &crate::import::templates::TemplateInfo| {
        json!({"name": t.name, "length_mm": t.length_mm, "width_mm": t.width_mm,
               "handle": t.handle, "description": t.description})
    };
    let catalog = crate::material::Catalog::builtin();
    Reply::json(
        200,
        &json!({
            "templates": listing.iter().filter(|t| t.kind == "target").map(entry).collect::<Vec<_>>(),
            "outlines": listing.iter().filter(|t| t.kind == "outline").map(entry).collect::<Vec<_>>(),
            "materials": catalog.materials,
            "weights": catalog.weights,
            "fits": ["glue", "press"],
            "printers": crate::printer::Printers::builtin().0,
            "roundings": ["multi-start", "local-search", "threshold"],
            "formats": heft_formats::EXPORTERS.iter().map(|e| json!({"name": e.name(), "file": e.file_name()})).collect::<Vec<_>>(),
            "model_files": state.model_files(),
            "defaults": {
                "outline": crate::app::target::DEFAULT_OUTLINE,
                "material": crate::material::DEFAULT_MATERIAL,
                "weight": crate::material::DEFAULT_WEIGHT,
                "max_mass_g": crate::design::DesignOptions::default().max_mass_g,
            },
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_values_are_decoded() {
        assert_eq!(
            query_value("name=my%20sword.obj&units=cm", "name").as_deref(),
            Some("my sword.obj")
        );
        assert_eq!(query_value("name=a+b", "name").as_deref(), Some("a b"));
        assert_eq!(query_value("name=%zz%", "name").as_deref(), Some("%zz%"));
        assert_eq!(query_value("units=cm", "name"), None);
    }
}
