//! A study's record: `log.jsonl`, one JSON object a line, appended and
//! synced to disk before the page is told a response is kept, never
//! rewritten. Every answer, skip, redo and end of a session is a line; the
//! answers of a participant are the replay of the lines ([`Answers`]): the
//! latest answer to a trial stands unless a later redo voids it, so a
//! reload, a restart or a redo leaves each trial answered once. A line cut
//! short by a crash while it was written (no newline at the end) is cut off
//! when the record is opened; any other bad line is an error naming it.
//!
//! The data files (`responses.csv` of a calibration, `choices.csv` of a
//! user study) are derived from the answers and rewritten whole
//! (atomically) after every line.

use super::folder::Study;
use super::plan::Start;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The record's file name in a study folder.
pub const LOG_FILE: &str = "log.jsonl";
/// Version of the record's lines written; every version up to it is read.
pub const LOG_VERSION: u32 = 1;
/// Largest record heft reads, bytes.
pub const MAX_LOG_BYTES: u64 = 256 << 20;

/// How an answer was given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// In a headset (an immersive WebXR session).
    Headset,
    /// On a desktop browser with mouse and keyboard: a pilot, not data
    /// from the protocol.
    Pilot,
    /// By a simulated participant: not people.
    Simulated,
}

impl Mode {
    /// Its name in the data files.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Headset => "headset",
            Mode::Pilot => "pilot",
            Mode::Simulated => "simulated",
        }
    }
}

/// Whether an answer came in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Confirmed within the trial's time.
    Ok,
    /// The trial's time ran out first: the size or pick at that moment is
    /// kept, marked.
    TimedOut,
    /// Skipped from the console: no answer.
    Skipped,
}

impl Status {
    /// Its name in the data files.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::TimedOut => "timed_out",
            Status::Skipped => "skipped",
        }
    }
}

/// What a participant answered in a trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "answer", rename_all = "snake_case")]
pub enum Answer {
    /// A calibration trial: the evaluation model's size when confirmed, mm.
    Size {
        /// Length, mm (from the handle's centre to the plate's far edge).
        length_mm: f64,
        /// Width, mm.
        width_mm: f64,
        /// Where the centre of mass is felt beside the handle axis, mm (`+x`),
        /// for a sample whose centre of mass is off the axis.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        offset_mm: Option<f64>,
    },
    /// A user-study trial: the test controller picked.
    Choice {
        /// Its id (`T1`…).
        chosen: String,
    },
    /// No answer (skipped).
    None,
}

/// One line of the record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// A trial answered (or skipped, with [`Answer::None`]).
    Answer {
        /// Participant id.
        participant: String,
        /// Trial number in the participant's plan.
        trial: usize,
        /// The item shown: a sample's or a test design's id.
        item: String,
        /// The initial size (calibration).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        start: Option<Start>,
        /// The repetition.
        repetition: usize,
        /// The answer.
        #[serde(flatten)]
        answer: Answer,
        /// Time from the trial's display to the answer, s.
        time_s: f64,
        /// In time, timed out or skipped.
        status: Status,
        /// Headset, pilot or simulated.
        mode: Mode,
    },
    /// A trial's answer voided, to be given again.
    Redo {
        /// Participant id.
        participant: String,
        /// Trial number.
        trial: usize,
    },
    /// A participant's session ended from the console.
    End {
        /// Participant id.
        participant: String,
    },
}

/// A line: its version, its time and its event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Line {
    /// [`LOG_VERSION`].
    pub v: u32,
    /// Wall-clock time, ms since 1970.
    pub unix_ms: u64,
    /// What happened.
    #[serde(flatten)]
    pub event: Event,
}

impl Line {
    /// A line of `event` now.
    pub fn now(event: Event) -> Self {
        Line {
            v: LOG_VERSION,
            unix_ms: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| u64::try_from(d.as_millis()).unwrap_or(u64::MAX))
                .unwrap_or(0),
            event,
        }
    }
}

/// An answered trial as the replay keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct Answered {
    /// The item's id.
    pub item: String,
    /// The initial size.
    pub start: Option<Start>,
    /// The repetition.
    pub repetition: usize,
    /// The answer.
    pub answer: Answer,
    /// Seconds taken.
    pub time_s: f64,
    /// Status.
    pub status: Status,
    /// Mode.
    pub mode: Mode,
    /// Its place in the record (0-based line), for "the last answered".
    pub seq: usize,
}

/// Participant → trial → its standing answer.
pub type Answers = BTreeMap<String, BTreeMap<usize, Answered>>;

/// Applies one line to the answers.
pub fn apply(answers: &mut Answers, line: &Line, seq: usize) {
    match &line.event {
        Event::Answer {
            participant,
            trial,
            item,
            start,
            repetition,
            answer,
            time_s,
            status,
            mode,
        } => {
            answers.entry(participant.clone()).or_default().insert(
                *trial,
                Answered {
                    item: item.clone(),
                    start: *start,
                    repetition: *repetition,
                    answer: answer.clone(),
                    time_s: *time_s,
                    status: *status,
                    mode: *mode,
                    seq,
                },
            );
        }
        Event::Redo { participant, trial } => {
            if let Some(m) = answers.get_mut(participant) {
                m.remove(trial);
            }
        }
        Event::End { .. } => {}
    }
}

/// The open record of a study: appended to, never rewritten.
#[derive(Debug)]
pub struct Record {
    path: PathBuf,
    file: std::fs::File,
    len: u64,
    lines: usize,
}

/// A failure to keep a line: the disk is full, the folder read-only.
fn storage(path: &Path, e: std::io::Error) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        source: e,
    }
}

impl Record {
    /// Opens (or creates) `dir/log.jsonl` and replays it; a last line cut
    /// short by a crash is cut off (it was never acknowledged).
    pub fn open(dir: &Path) -> Result<(Self, Vec<Line>)> {
        let path = dir.join(LOG_FILE);
        if std::fs::metadata(&path).is_ok_and(|m| !m.is_file()) {
            return Err(Error::bad_file(
                &path,
                "is not a regular file (the study's record is one)",
            ));
        }
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .open(&path)
            .map_err(|e| storage(&path, e))?;
        let size = file.metadata().map_err(|e| storage(&path, e))?.len();
        if size > MAX_LOG_BYTES {
            return Err(Error::bad_file(
                &path,
                format!("is {size} bytes, more than the {MAX_LOG_BYTES} heft reads"),
            ));
        }
        let mut text = String::new();
        file.read_to_string(&mut text)
            .map_err(|e| Error::bad_file(&path, format!("cannot read: {e}")))?;
        let kept = text.rfind('\n').map_or(0, |i| i + 1);
        if kept < text.len() {
            file.set_len(kept as u64).map_err(|e| storage(&path, e))?;
            file.sync_all().map_err(|e| storage(&path, e))?;
        }
        let lines = parse_lines(&text[..kept], &path)?;
        let n = lines.len();
        Ok((
            Record {
                path,
                file,
                len: kept as u64,
                lines: n,
            },
            lines,
        ))
    }

    /// Appends `line` and syncs it to disk; on failure the file is cut
    /// back to what it was (no half line stays) and the error says why.
    pub fn append(&mut self, line: &Line) -> Result<usize> {
        let mut text = serde_json::to_string(line)
            .map_err(|e| Error::Internal(format!("a record line does not serialize: {e}")))?;
        text.push('\n');
        let written = self
            .file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.sync_data());
        if let Err(e) = written {
            let _ = self.file.set_len(self.len);
            let _ = self.file.seek(std::io::SeekFrom::End(0));
            return Err(storage(&self.path, e));
        }
        self.len += text.len() as u64;
        self.lines += 1;
        Ok(self.lines - 1)
    }

    /// The record's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// The lines of a record's complete text (`path` names it in errors).
fn parse_lines(text: &str, path: &Path) -> Result<Vec<Line>> {
    let mut lines = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        if raw.trim().is_empty() {
            continue;
        }
        let line: Line = serde_json::from_str(raw)
            .map_err(|e| Error::bad_file(path, format!("line {}: {e}", k + 1)))?;
        if line.v == 0 || line.v > LOG_VERSION {
            return Err(Error::bad_file(
                path,
                format!(
                    "line {}: version {}: this heft reads record versions 1 to {LOG_VERSION}",
                    k + 1,
                    line.v
                ),
            ));
        }
        lines.push(line);
    }
    Ok(lines)
}

/// The lines of the record in `dir`, read without changing it (none when
/// there is no record yet; a torn last line left out).
pub fn read(dir: &Path) -> Result<Vec<Line>> {
    let path = dir.join(LOG_FILE);
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = crate::io::read_user_file(&path, MAX_LOG_BYTES)?;
    let kept = text.rfind('\n').map_or(0, |i| i + 1);
    parse_lines(&text[..kept], &path)
}

/// Replays lines into answers.
pub fn replay(lines: &[Line]) -> Answers {
    let mut a = Answers::new();
    for (k, l) in lines.iter().enumerate() {
        apply(&mut a, l, k);
    }
    a
}

/// `source` of a data row.
fn source_of(mode: Mode) -> &'static str {
    match mode {
        Mode::Simulated => "synthetic: heft study simulate",
        Mode::Headset | Mode::Pilot => "heft study",
    }
}

/// The data file of `study` from `answers`: `responses.csv` (a
/// calibration: the columns `heft fit` reads, the sample's mass properties
/// inline, then trial, time, status and mode) or `choices.csv` (a user
/// study). Rows by participant, then trial.
pub fn data_csv(study: &Study, answers: &Answers) -> String {
    use std::fmt::Write as _;
    let f = &study.file;
    let mut s = String::new();
    match f.kind {
        super::folder::StudyKind::Calibration => {
            let mx = f.samples.iter().any(|x| x.mx_g_mm.is_some());
            // An asymmetric kit: every response has an offset, 0 for a
            // sample on the axis (nothing to feel beside it).
            s.push_str("participant,controller,start,repetition,trial,length_mm,width_mm,ix_g_mm2,iy_g_mm2,my_g_mm,");
            if mx {
                s.push_str("mx_g_mm,offset_mm,");
            }
            s.push_str("time_s,status,mode,source\n");
            for (p, trials) in answers {
                for (t, a) in trials {
                    let Some(sample) = f.samples.iter().find(|x| x.id == a.item) else {
                        continue;
                    };
                    let (l, w, off) = match &a.answer {
                        Answer::Size {
                            length_mm,
                            width_mm,
                            offset_mm,
                        } => (
                            format!("{length_mm:.1}"),
                            format!("{width_mm:.1}"),
                            format!("{:.1}", offset_mm.unwrap_or(0.0)),
                        ),
                        _ => (String::new(), String::new(), String::new()),
                    };
                    let _ = write!(
                        s,
                        "{p},{},{},{},{t},{l},{w},{:.6e},{:.6e},{:.6e},",
                        a.item,
                        a.start.map_or("", Start::name),
                        a.repetition,
                        sample.ix_g_mm2,
                        sample.iy_g_mm2,
                        sample.my_g_mm
                    );
                    if mx {
                        let _ = write!(s, "{:.6e},{off},", sample.mx_g_mm.unwrap_or(0.0));
                    }
                    let _ = writeln!(
                        s,
                        "{:.2},{},{},{}",
                        a.time_s,
                        a.status.name(),
                        a.mode.name(),
                        source_of(a.mode)
                    );
                }
            }
        }
        super::folder::StudyKind::UserStudy => {
            s.push_str("participant,trial,shown,target_length_mm,target_width_mm,repetition,chosen,time_s,status,mode,source\n");
            for (p, trials) in answers {
                for (t, a) in trials {
                    let Some(d) = f.designs.iter().find(|x| x.id == a.item) else {
                        continue;
                    };
                    let chosen = match &a.answer {
                        Answer::Choice { chosen } => chosen.as_str(),
                        _ => "",
                    };
                    let _ = writeln!(
                        s,
                        "{p},{t},{},{:.1},{:.1},{},{chosen},{:.2},{},{},{}",
                        a.item,
                        d.target_mm[0],
                        d.target_mm[1],
                        a.repetition,
                        a.time_s,
                        a.status.name(),
                        a.mode.name(),
                        source_of(a.mode)
                    );
                }
            }
        }
    }
    s
}

/// The data file's name of `study`.
pub fn data_file(study: &Study) -> &'static str {
    match study.file.kind {
        super::folder::StudyKind::Calibration => "responses.csv",
        super::folder::StudyKind::UserStudy => "choices.csv",
    }
}

/// Rewrites the study's data file atomically from `answers`.
pub fn write_data(study: &Study, answers: &Answers) -> Result<()> {
    let text = data_csv(study, answers);
    crate::io::write_atomic(&study.dir.join(data_file(study)), |w| {
        w.write_all(text.as_bytes())
    })
}
