//! The live study that `heft serve --study` drives: the experimenter starts
//! a participant on the console, one page (the headset's, or a desktop's in
//! pilot mode) claims the participant's session and is led through the
//! steps of the protocol (Fujinawa et al. 2017, Sec. 4.1.3 and 6.2.3):
//! the reference controller at the start and after each break, the trials
//! in the participant's planned order with their time limit, a break every
//! `break_every` trials. Each answer is on disk ([`super::record`]) before
//! the next step is given; the runner's own state (claims, clocks, breaks)
//! is in memory, so after a restart a participant resumes at the first
//! unanswered trial, with the reference again.
//!
//! Every time is the server's: a trial's clock starts when its step is
//! first given to the page, and an answer later than the trial's time plus
//! the grace is recorded as timed out. A pause voids the trial shown (it is
//! shown afresh on resume).

use super::folder::{Study, StudyKind};
use super::plan::PlannedTrial;
use super::record::{self, Answer, Answers, Event, Line, Mode, Record, Status};
pub use super::steps::{
    Control, Overview, ParticipantOverview, Response, Step, StudyError, TrialStep,
};
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::sync::Mutex;
use std::time::Instant;

#[derive(Debug)]
struct Live {
    token: Option<String>,
    mode: Mode,
    last_seen: Option<Instant>,
    plan: Vec<PlannedTrial>,
    shown: Option<(usize, Instant)>,
    paused: bool,
    breaks_taken: usize,
    break_started: Option<Instant>,
    reference_block: Option<usize>,
    ended: bool,
}

impl Live {
    /// Whether its page asked within the last `timeout_s`.
    fn is_live(&self, now: Instant, timeout_s: f64) -> bool {
        self.last_seen
            .is_some_and(|t| now.saturating_duration_since(t).as_secs_f64() < timeout_s)
    }
}

#[derive(Debug)]
struct Inner {
    record: Record,
    answers: Answers,
    current: Option<String>,
    live: HashMap<String, Live>,
    data_file_error: Option<String>,
}

/// The live study.
#[derive(Debug)]
pub struct Runner {
    study: Study,
    inner: Mutex<Inner>,
    ids: crate::rng::Ids,
}

fn conflict(m: String) -> StudyError {
    StudyError::Conflict(m)
}

impl Runner {
    /// Opens the record of `study` and rewrites its data file from it.
    pub fn open(study: Study) -> Result<Self> {
        let (record, lines) = Record::open(&study.dir)?;
        let answers = record::replay(&lines);
        record::write_data(&study, &answers)?;
        Ok(Runner {
            study,
            inner: Mutex::new(Inner {
                record,
                answers,
                current: None,
                live: HashMap::new(),
                data_file_error: None,
            }),
            ids: crate::rng::Ids::default(),
        })
    }

    /// The study.
    pub fn study(&self) -> &Study {
        &self.study
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The participant's live state, made on first use: the breaks of the
    /// trials already answered (a restart's) count as taken.
    fn live<'a>(&self, inner: &'a mut Inner, participant: &str) -> &'a mut Live {
        let block = self.block(inner, participant);
        inner
            .live
            .entry(participant.to_string())
            .or_insert_with(|| Live {
                token: None,
                mode: Mode::Pilot,
                last_seen: None,
                plan: self.study.plan(participant),
                shown: None,
                paused: false,
                breaks_taken: block,
                break_started: None,
                reference_block: None,
                ended: false,
            })
    }

    /// A page claims the session of the participant started on the
    /// console, with the token it was given before (a reload) or none;
    /// answers the token and the step. Another page's live claim refuses it.
    pub fn claim(
        &self,
        token: Option<&str>,
        mode: Mode,
        now: Instant,
    ) -> std::result::Result<(Option<String>, Step), StudyError> {
        let mut inner = self.lock();
        let Some(p) = inner.current.clone() else {
            return Ok((None, Step::Waiting));
        };
        let timeout = self.study.file.options.claim_timeout_s;
        let fresh = self.ids.next();
        let live = self.live(&mut inner, &p);
        let held =
            live.token.as_deref().is_some_and(|t| Some(t) != token) && live.is_live(now, timeout);
        if held {
            return Err(conflict(format!(
                "participant {p}'s session is taken by another page (a second headset?); it is released {timeout} s after that page stops asking, or when the console ends the session"
            )));
        }
        let token = match (&live.token, token) {
            (Some(t), Some(given)) if t == given => t.clone(),
            _ => fresh,
        };
        live.token = Some(token.clone());
        live.mode = mode;
        live.last_seen = Some(now);
        let step = self.step_of(&mut inner, &p, now);
        Ok((Some(token), step))
    }

    /// The participant whose session `token` holds, refreshing the claim.
    fn holder(
        &self,
        inner: &mut Inner,
        token: &str,
        now: Instant,
    ) -> std::result::Result<String, StudyError> {
        let found = inner
            .live
            .iter_mut()
            .find(|(_, l)| l.token.as_deref() == Some(token));
        match found {
            Some((p, l)) => {
                l.last_seen = Some(now);
                Ok(p.clone())
            }
            None => Err(conflict(
                "this page holds no participant's session (it was ended or taken over): reload the page".into(),
            )),
        }
    }

    /// The step of the page holding `token`.
    pub fn step(&self, token: &str, now: Instant) -> std::result::Result<Step, StudyError> {
        let mut inner = self.lock();
        let p = self.holder(&mut inner, token, now)?;
        Ok(self.step_of(&mut inner, &p, now))
    }

    /// The page confirms the reference controller was wielded.
    pub fn reference_done(
        &self,
        token: &str,
        now: Instant,
    ) -> std::result::Result<Step, StudyError> {
        let mut inner = self.lock();
        let p = self.holder(&mut inner, token, now)?;
        if let Step::Reference { .. } = self.step_of(&mut inner, &p, now) {
            let block = self.block(&inner, &p);
            self.live(&mut inner, &p).reference_block = Some(block);
        }
        Ok(self.step_of(&mut inner, &p, now))
    }

    fn answered(&self, inner: &Inner, p: &str) -> usize {
        inner.answers.get(p).map_or(0, |m| m.len())
    }

    /// The block of `break_every` trials the participant is in (0 without breaks).
    fn block(&self, inner: &Inner, p: &str) -> usize {
        self.answered(inner, p)
            .checked_div(self.study.file.options.break_every)
            .unwrap_or(0)
    }

    fn step_of(&self, inner: &mut Inner, p: &str, now: Instant) -> Step {
        let o = &self.study.file.options;
        let participant = p.to_string();
        let done = self.answered(inner, p);
        let block = self.block(inner, p);
        let answered: Vec<usize> = inner
            .answers
            .get(p)
            .map(|m| m.keys().copied().collect())
            .unwrap_or_default();
        let live = self.live(inner, p);
        if live.ended {
            return Step::Ended { participant };
        }
        if live.paused {
            return Step::Paused { participant };
        }
        let Some(next) = live
            .plan
            .iter()
            .find(|t| answered.binary_search(&t.trial).is_err())
            .copied()
        else {
            return Step::Done { participant };
        };
        if block > live.breaks_taken {
            let started = *live.break_started.get_or_insert(now);
            let elapsed = now.saturating_duration_since(started).as_secs_f64();
            if elapsed < o.break_s {
                return Step::Break {
                    participant,
                    remaining_s: o.break_s - elapsed,
                };
            }
            live.breaks_taken = block;
            live.break_started = None;
        }
        // Done for this block or a later one (a redo lowers the block).
        if o.reference && live.reference_block.is_none_or(|b| b < block) {
            return Step::Reference {
                participant,
                reference_mm: self.study.file.reference_mm,
            };
        }
        let shown_at = match live.shown {
            Some((t, at)) if t == next.trial => at,
            _ => {
                live.shown = Some((next.trial, now));
                now
            }
        };
        let elapsed = now.saturating_duration_since(shown_at).as_secs_f64();
        let f = &self.study.file;
        let (initial_mm, shape_mm, choices) = match f.kind {
            StudyKind::Calibration => (next.start.map(|s| s.size_mm(o)), None, Vec::new()),
            StudyKind::UserStudy => (
                None,
                Some(f.designs[next.item].target_mm),
                f.designs.iter().map(|d| d.id.clone()).collect(),
            ),
        };
        Step::Trial(TrialStep {
            participant,
            trial: next.trial,
            of: live.plan.len(),
            answered: done,
            item: self.study.item_id(next.item).to_string(),
            start: next.start,
            initial_mm,
            shape_mm,
            choices,
            ask_offset: f.kind == StudyKind::Calibration && f.samples[next.item].is_off_axis(),
            repetition: next.repetition,
            time_limit_s: o.trial_time_s,
            remaining_s: (o.trial_time_s - elapsed).max(0.0),
        })
    }

    /// Records the page's answer to the current trial, on disk before the
    /// next step is answered. An answer to a trial already answered (a
    /// retry after a lost reply) is not recorded twice.
    pub fn respond(
        &self,
        token: &str,
        r: &Response,
        now: Instant,
    ) -> std::result::Result<Step, StudyError> {
        let mut inner = self.lock();
        let p = self.holder(&mut inner, token, now)?;
        if inner
            .answers
            .get(&p)
            .is_some_and(|m| m.contains_key(&r.trial))
        {
            return Ok(self.step_of(&mut inner, &p, now));
        }
        let Step::Trial(t) = self.step_of(&mut inner, &p, now) else {
            return Err(conflict(format!(
                "trial {} is not being shown now",
                r.trial
            )));
        };
        if t.trial != r.trial {
            return Err(conflict(format!(
                "trial {} is not the current trial ({} is)",
                r.trial, t.trial
            )));
        }
        self.check_answer(&r.answer, t.ask_offset)?;
        let o = &self.study.file.options;
        let late =
            self.elapsed_s(&mut inner, &p, t.trial, now) > o.trial_time_s + o.timeout_grace_s;
        let status = if r.timed_out || late {
            Status::TimedOut
        } else {
            Status::Ok
        };
        self.answer(&mut inner, &p, t, r.answer.clone(), status, now)?;
        Ok(self.step_of(&mut inner, &p, now))
    }

    /// Records `answer` to trial `t` of `p` (its time, the page's mode)
    /// and clears the trial's clock.
    fn answer(
        &self,
        inner: &mut Inner,
        p: &str,
        t: TrialStep,
        answer: Answer,
        status: Status,
        now: Instant,
    ) -> std::result::Result<(), StudyError> {
        let time_s = self.elapsed_s(inner, p, t.trial, now);
        let mode = self.live(inner, p).mode;
        let line = Line::now(Event::Answer {
            participant: p.to_string(),
            trial: t.trial,
            item: t.item,
            start: t.start,
            repetition: t.repetition,
            answer,
            time_s,
            status,
            mode,
        });
        self.keep(inner, &line)?;
        self.live(inner, p).shown = None;
        Ok(())
    }

    /// Seconds since trial `trial` of `p` was first shown (0 if it is not).
    fn elapsed_s(&self, inner: &mut Inner, p: &str, trial: usize, now: Instant) -> f64 {
        match self.live(inner, p).shown {
            Some((t, at)) if t == trial => now.saturating_duration_since(at).as_secs_f64(),
            _ => 0.0,
        }
    }

    fn check_answer(&self, a: &Answer, ask_offset: bool) -> Result<()> {
        let f = &self.study.file;
        match (f.kind, a) {
            (
                StudyKind::Calibration,
                Answer::Size {
                    length_mm,
                    width_mm,
                    offset_mm,
                },
            ) => {
                check_offset(*offset_mm, ask_offset)?;
                let [lo, hi] = f.options.size_range_mm;
                for (v, name) in [(length_mm, "length_mm"), (width_mm, "width_mm")] {
                    if !(v.is_finite() && *v >= lo * 0.999 && *v <= hi * 1.001) {
                        return Err(Error::invalid(
                            name,
                            format!("{v}: expected {lo} to {hi} mm, the evaluation model's range"),
                        ));
                    }
                }
                Ok(())
            }
            (StudyKind::UserStudy, Answer::Choice { chosen }) => {
                if f.designs.iter().any(|d| &d.id == chosen) {
                    Ok(())
                } else {
                    Err(Error::invalid(
                        "chosen",
                        format!(
                            "'{chosen}' is none of the test controllers ({})",
                            f.designs
                                .iter()
                                .map(|d| d.id.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ))
                }
            }
            (StudyKind::Calibration, _) => Err(Error::invalid(
                "answer",
                "a calibration trial is answered with length_mm and width_mm",
            )),
            (StudyKind::UserStudy, _) => Err(Error::invalid(
                "answer",
                "a user-study trial is answered with chosen, a test controller's id",
            )),
        }
    }

    /// Appends a line (the answer is kept once it is there), applies it and
    /// rewrites the data file. A data file that cannot be rewritten is
    /// derived again after the next line or at the next start: the console
    /// is told until then ([`Overview::data_file_error`]).
    fn keep(&self, inner: &mut Inner, line: &Line) -> std::result::Result<(), StudyError> {
        let seq = inner
            .record
            .append(line)
            .map_err(|e| StudyError::Storage(error_chain(&e)))?;
        record::apply(&mut inner.answers, line, seq);
        inner.data_file_error = record::write_data(&self.study, &inner.answers)
            .err()
            .map(|e| {
                format!(
                    "every answer is in {}, but {} is behind: {}",
                    inner.record.path().display(),
                    record::data_file(&self.study),
                    error_chain(&e)
                )
            });
        Ok(())
    }

    /// A console action on the current participant (or, for `Start`, the
    /// participant it names).
    pub fn control(&self, c: &Control, now: Instant) -> std::result::Result<Overview, StudyError> {
        let mut inner = self.lock();
        if let Control::Start(p) = c {
            if !super::folder::is_valid_id(p) {
                return Err(Error::invalid(
                    "participant",
                    format!("'{p}': expected 1 to 32 letters, digits, - or _"),
                )
                .into());
            }
            inner.current = Some(p.clone());
            let live = self.live(&mut inner, p);
            live.ended = false;
            drop(inner);
            return Ok(self.overview(now));
        }
        let Some(p) = inner.current.clone() else {
            return Err(conflict(
                "no participant is started: start one first".into(),
            ));
        };
        match c {
            Control::Start(_) => {}
            Control::Pause => {
                let live = self.live(&mut inner, &p);
                live.paused = true;
                live.shown = None;
            }
            Control::Resume => {
                let block = self.block(&inner, &p);
                let live = self.live(&mut inner, &p);
                live.paused = false;
                if block > live.breaks_taken {
                    live.breaks_taken = block;
                    live.break_started = None;
                }
            }
            Control::Skip => {
                let Step::Trial(t) = self.step_of(&mut inner, &p, now) else {
                    return Err(conflict("no trial is being shown to skip".into()));
                };
                self.answer(&mut inner, &p, t, Answer::None, Status::Skipped, now)?;
            }
            Control::Redo(trial) => {
                let trial = match trial {
                    Some(t) => *t,
                    None => inner
                        .answers
                        .get(&p)
                        .and_then(|m| m.iter().max_by_key(|(_, a)| a.seq).map(|(t, _)| *t))
                        .ok_or_else(|| {
                            conflict(format!("participant {p} has answered no trial to redo"))
                        })?,
                };
                if !inner
                    .answers
                    .get(&p)
                    .is_some_and(|m| m.contains_key(&trial))
                {
                    return Err(conflict(format!(
                        "participant {p} has not answered trial {trial}"
                    )));
                }
                let line = Line::now(Event::Redo {
                    participant: p.clone(),
                    trial,
                });
                self.keep(&mut inner, &line)?;
                self.live(&mut inner, &p).shown = None;
            }
            Control::End => {
                let line = Line::now(Event::End {
                    participant: p.clone(),
                });
                self.keep(&mut inner, &line)?;
                let live = self.live(&mut inner, &p);
                live.ended = true;
                live.token = None;
                live.shown = None;
            }
        }
        drop(inner);
        Ok(self.overview(now))
    }

    /// The console's view.
    pub fn overview(&self, now: Instant) -> Overview {
        let mut inner = self.lock();
        let timeout = self.study.file.options.claim_timeout_s;
        let current = inner.current.clone();
        let step = match &current {
            Some(p) => self.step_of(&mut inner, p, now),
            None => Step::Waiting,
        };
        let names: std::collections::BTreeSet<&String> =
            inner.answers.keys().chain(inner.live.keys()).collect();
        let of = self.study.trials_per_participant();
        let participants = names
            .into_iter()
            .map(|p| {
                let a = inner.answers.get(p);
                let count =
                    |s: Status| a.map_or(0, |m| m.values().filter(|x| x.status == s).count());
                let live = inner.live.get(p);
                ParticipantOverview {
                    participant: p.clone(),
                    answered: a.map_or(0, |m| m.len()),
                    timed_out: count(Status::TimedOut),
                    skipped: count(Status::Skipped),
                    of,
                    claimed: live.is_some_and(|l| l.token.is_some() && l.is_live(now, timeout)),
                    mode: live.filter(|l| l.last_seen.is_some()).map(|l| l.mode),
                }
            })
            .collect();
        let mut all: Vec<(&String, &usize, &record::Answered)> = inner
            .answers
            .iter()
            .flat_map(|(p, m)| m.iter().map(move |(t, a)| (p, t, a)))
            .collect();
        all.sort_by_key(|(_, _, a)| std::cmp::Reverse(a.seq));
        let recent = all
            .iter()
            .take(12)
            .map(|(p, t, a)| {
                serde_json::json!({
                    "participant": p, "trial": t, "item": a.item,
                    "answer": a.answer, "status": a.status, "time_s": a.time_s,
                })
            })
            .collect();
        Overview {
            kind: self.study.file.kind,
            current,
            step,
            participants,
            recent,
            data_file: record::data_file(&self.study),
            data_file_error: inner.data_file_error.clone(),
        }
    }
}

/// A calibration answer's felt offset: given exactly when the sample's
/// centre of mass is off the axis, and within the marker's range.
fn check_offset(offset_mm: Option<f64>, ask_offset: bool) -> Result<()> {
    let max = super::options::MAX_OFFSET_MM;
    match (ask_offset, offset_mm) {
        (true, None) => Err(Error::invalid(
            "offset_mm",
            "this sample's centre of mass is off the axis: give where it is felt, mm (+x)",
        )),
        (false, Some(_)) => Err(Error::invalid(
            "offset_mm",
            "this sample's centre of mass is on the axis: give no offset",
        )),
        (_, Some(v)) if !(v.is_finite() && v.abs() <= max) => Err(Error::invalid(
            "offset_mm",
            format!("{v}: expected at most {max} mm either way"),
        )),
        _ => Ok(()),
    }
}

/// An error and its causes, as one line.
fn error_chain(e: &Error) -> String {
    let mut s = e.to_string();
    let mut src = std::error::Error::source(e);
    while let Some(c) = src {
        s.push_str(": ");
        s.push_str(&c.to_string());
        src = c.source();
    }
    s
}
