//! What the live study answers and takes: the step a page is to show, a
//! page's response, a console action, the console's overview, and why a
//! request is refused ([`super::runner`] decides them).

use super::folder::StudyKind;
use super::plan::Start;
use super::record::{Answer, Mode};
use crate::error::Error;
use serde::Serialize;

/// Why the runner refused a request.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The request does not fit the study's state: another page holds the
    /// session, the trial is not the current one.
    #[error("{0}")]
    Conflict(String),
    /// The answer could not be kept on disk: the page keeps it and retries.
    #[error("the answer could not be kept on disk ({0}); it is not recorded: free space or fix the folder, then confirm again")]
    Storage(String),
    /// Anything else: a bad value, a bug.
    #[error(transparent)]
    Other(#[from] Error),
}

/// A step the page is to show.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "step", rename_all = "snake_case")]
pub enum Step {
    /// No participant started on the console yet.
    Waiting,
    /// Wield the reference controller, then confirm.
    Reference {
        /// Participant id.
        participant: String,
        /// The reference plate, `[length, width]` mm.
        reference_mm: [f64; 2],
    },
    /// A trial.
    Trial(TrialStep),
    /// A break.
    Break {
        /// Participant id.
        participant: String,
        /// Seconds left.
        remaining_s: f64,
    },
    /// Paused from the console.
    Paused {
        /// Participant id.
        participant: String,
    },
    /// Every trial answered.
    Done {
        /// Participant id.
        participant: String,
    },
    /// Ended from the console.
    Ended {
        /// Participant id.
        participant: String,
    },
}

/// A trial as the page shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialStep {
    /// Participant id.
    pub participant: String,
    /// 1-based trial number.
    pub trial: usize,
    /// Trials in the plan.
    pub of: usize,
    /// Trials answered.
    pub answered: usize,
    /// The sample to hand over (calibration) or the shape shown (user
    /// study): its id.
    pub item: String,
    /// Initial size (calibration).
    pub start: Option<Start>,
    /// The evaluation model's initial `[length, width]` mm (calibration).
    pub initial_mm: Option<[f64; 2]>,
    /// The shape shown, `[length, width]` mm (user study).
    pub shape_mm: Option<[f64; 2]>,
    /// The test controllers to choose from (user study).
    pub choices: Vec<String>,
    /// The sample's centre of mass is off the axis: after the size, the
    /// participant places the felt offset (calibration).
    pub ask_offset: bool,
    /// Repetition.
    pub repetition: usize,
    /// The trial's time, s.
    pub time_limit_s: f64,
    /// Seconds left.
    pub remaining_s: f64,
}

/// What the page sends to answer a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// The trial answered.
    pub trial: usize,
    /// The answer: [`Answer::Size`] or [`Answer::Choice`].
    pub answer: Answer,
    /// The page's countdown ran out before a confirm.
    pub timed_out: bool,
}

/// A console action.
#[derive(Debug, Clone, PartialEq)]
pub enum Control {
    /// Start (or resume) a participant: the pages then serve them.
    Start(String),
    /// Pause the current trial.
    Pause,
    /// Resume after a pause, or end a break early.
    Resume,
    /// Skip the current trial (recorded as skipped).
    Skip,
    /// Void the answer to a trial (default: the last answered) so that it
    /// is given again next.
    Redo(Option<usize>),
    /// End the participant's session.
    End,
}

/// A participant's overview on the console.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParticipantOverview {
    /// Id.
    pub participant: String,
    /// Trials answered (timed out and skipped included).
    pub answered: usize,
    /// Of them, timed out.
    pub timed_out: usize,
    /// Of them, skipped.
    pub skipped: usize,
    /// Trials in the plan.
    pub of: usize,
    /// Whether a page holds the session now.
    pub claimed: bool,
    /// The mode of the page that holds or held it.
    pub mode: Option<Mode>,
}

/// The console's view.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Overview {
    /// Calibration or user study.
    pub kind: StudyKind,
    /// The participant started on the console.
    pub current: Option<String>,
    /// The current participant's step.
    pub step: Step,
    /// Every participant of the record and the live ones.
    pub participants: Vec<ParticipantOverview>,
    /// The latest answers, newest first (at most 12): participant, trial,
    /// item, answer, status.
    pub recent: Vec<serde_json::Value>,
    /// The data file's name in the study folder.
    pub data_file: &'static str,
    /// Why the data file could not be rewritten after the last answer (the
    /// record holds it; the file is derived again after the next one).
    pub data_file_error: Option<String>,
}
