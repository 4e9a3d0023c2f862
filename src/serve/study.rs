//! The study's routes of `heft serve --study DIR`: the headset page and
//! the console (pages), and their JSON API over [`crate::study::Runner`].
//! Every decision is the runner's; these routes only translate.
//!
//! | method | path | body | answer |
//! |---|---|---|---|
//! | GET | `/api/study` | | the study: kind, options, handle, items, the HTTPS certificate's fingerprint |
//! | POST | `/api/study/claim` | `{"token"?, "mode": "headset"\|"pilot"}` | `{"token", "step"}`; 409 when another page holds the session |
//! | GET | `/api/study/step?token=T` | | `{"step"}` |
//! | POST | `/api/study/reference` | `{"token"}` | `{"step"}` |
//! | POST | `/api/study/respond` | `{"token", "trial", "length_mm"?, "width_mm"?, "offset_mm"?, "chosen"?, "timed_out"?}` | `{"step"}`; 409 not the current trial; 507 not kept on disk |
//! | GET | `/api/study/overview` | | the console's view |
//! | POST | `/api/study/control` | `{"action": "start"\|"pause"\|"resume"\|"skip"\|"redo"\|"end", "participant"?, "trial"?}` | the console's view |

use super::api::{query_value, Method, Reply, Request};
use crate::study::record::{Answer, Mode};
use crate::study::runner::{Control, Response};
use crate::study::{Runner, Step, StudyError};
use serde::Deserialize;
use serde_json::json;
use std::time::Instant;

/// `POST /api/study/claim`'s body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ClaimBody {
    token: Option<String>,
    mode: PageMode,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum PageMode {
    Headset,
    Pilot,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TokenBody {
    token: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RespondBody {
    token: String,
    trial: usize,
    length_mm: Option<f64>,
    width_mm: Option<f64>,
    offset_mm: Option<f64>,
    chosen: Option<String>,
    #[serde(default)]
    timed_out: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControlBody {
    action: String,
    participant: Option<String>,
    trial: Option<usize>,
}

fn of_study_error(e: StudyError) -> Reply {
    let msg = e.to_string();
    match e {
        StudyError::Conflict(_) => Reply::error(409, msg),
        StudyError::Storage(_) => Reply::json(507, &json!({"error": msg, "kept": false})),
        StudyError::Other(e) => Reply::of_error(&e),
    }
}

fn step_reply(r: Result<Step, StudyError>) -> Reply {
    match r {
        Ok(step) => Reply::json(200, &json!({ "step": step })),
        Err(e) => of_study_error(e),
    }
}

fn parse<'a, T: Deserialize<'a>>(req: &'a Request, what: &str) -> Result<T, Reply> {
    if let Some(r) = super::api::refused_body(req, super::guard::BodyKind::Json) {
        return Err(r);
    }
    super::body::parse(req.body, what).map_err(|e| Reply::of_error(&e))
}

/// Routes `/api/study/...` (`rest` after `study`) to the state's runner.
pub fn handle(state: &super::State, req: &Request, rest: &[&str]) -> Reply {
    let Some(runner) = state.study.as_ref() else {
        return Reply::error(404, "no study: this server runs no study folder");
    };
    let now = Instant::now();
    match (req.method, rest) {
        (Method::Get, []) => {
            let s = runner.study();
            Reply::json(
                200,
                &json!({
                    "kind": s.file.kind,
                    "options": s.file.options,
                    "handle": s.file.handle,
                    "reference_mm": s.file.reference_mm,
                    "samples": s.file.samples,
                    "designs": s.file.designs,
                    "data_file": crate::study::record::data_file(s),
                    "tls_sha256": state.tls_fingerprint,
                    "max_offset_mm": crate::study::options::MAX_OFFSET_MM,
                }),
            )
        }
        (Method::Post, ["claim"]) => {
            let b: ClaimBody = match parse(req, "claim") {
                Ok(b) => b,
                Err(r) => return r,
            };
            let mode = match b.mode {
                PageMode::Headset => Mode::Headset,
                PageMode::Pilot => Mode::Pilot,
            };
            match runner.claim(b.token.as_deref(), mode, now) {
                Ok((token, step)) => Reply::json(200, &json!({"token": token, "step": step})),
                Err(e) => of_study_error(e),
            }
        }
        (Method::Get, ["step"]) => match query_value(req.query, "token") {
            Some(t) => step_reply(runner.step(&t, now)),
            None => Reply::error(400, "invalid step: give ?token=T, the claim's token"),
        },
        (Method::Post, ["reference"]) => match parse::<TokenBody>(req, "reference") {
            Ok(b) => step_reply(runner.reference_done(&b.token, now)),
            Err(r) => r,
        },
        (Method::Post, ["respond"]) => respond(runner, req, now),
        (Method::Get, ["overview"]) => Reply::json(200, &json!(runner.overview(now))),
        (Method::Post, ["control"]) => control(runner, req, now),
        _ => Reply::error(
            404,
            format!(
                "no study route {} {}",
                if req.method == Method::Get {
                    "GET"
                } else {
                    "POST"
                },
                req.path
            ),
        ),
    }
}

/// `POST /api/study/respond`.
fn respond(runner: &Runner, req: &Request, now: Instant) -> Reply {
    let b: RespondBody = match parse(req, "respond") {
        Ok(b) => b,
        Err(r) => return r,
    };
    let answer = match (b.length_mm, b.width_mm, b.chosen) {
        (Some(l), Some(w), None) => Answer::Size {
            length_mm: l,
            width_mm: w,
            offset_mm: b.offset_mm,
        },
        (None, None, Some(c)) => Answer::Choice { chosen: c },
        _ => {
            return Reply::error(
                400,
                "invalid respond body: give length_mm and width_mm (a calibration) or chosen (a user study)",
            )
        }
    };
    let r = Response {
        trial: b.trial,
        answer,
        timed_out: b.timed_out,
    };
    step_reply(runner.respond(&b.token, &r, now))
}

/// `POST /api/study/control`.
fn control(runner: &Runner, req: &Request, now: Instant) -> Reply {
    let b: ControlBody = match parse(req, "control") {
        Ok(b) => b,
        Err(r) => return r,
    };
    let c = match b.action.as_str() {
        "start" => match b.participant {
            Some(p) => Control::Start(p),
            None => return Reply::error(400, "invalid control body: start needs participant"),
        },
        "pause" => Control::Pause,
        "resume" => Control::Resume,
        "skip" => Control::Skip,
        "redo" => Control::Redo(b.trial),
        "end" => Control::End,
        other => {
            return Reply::error(
                400,
                format!(
                    "invalid action '{other}': expected start, pause, resume, skip, redo or end"
                ),
            )
        }
    };
    match runner.control(&c, now) {
        Ok(o) => Reply::json(200, &json!(o)),
        Err(e) => of_study_error(e),
    }
}
