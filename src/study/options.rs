//! The options of a study, each with the value of Fujinawa et al. 2017
//! (Sec. 4.1.2, 4.1.3 and 6.2.3) as its default.
//!
//! # Units
//! s, mm, 1/s.

use crate::error::{Error, Field, Result};
use serde::{Deserialize, Serialize};

/// Default time of one trial, s (Sec. 4.1.3: "limited to 30 seconds").
pub const DEFAULT_TRIAL_TIME_S: f64 = 30.0;
/// Default repetitions of each sample and initial size (Sec. 4.1.3: twice).
pub const DEFAULT_REPETITIONS: usize = 2;
/// Default repetitions of each shape of a user study (Sec. 6.2.3: four).
pub const DEFAULT_CHOICE_REPETITIONS: usize = 4;
/// Default trials between breaks (Sec. 4.1.3: every 16).
pub const DEFAULT_BREAK_EVERY: usize = 16;
/// Default length of a break, s (Sec. 4.1.3: 2 minutes).
pub const DEFAULT_BREAK_S: f64 = 120.0;
/// Default range of the evaluation model's length and width, mm (Sec. 4.1.2).
pub const DEFAULT_SIZE_RANGE_MM: [f64; 2] = [30.0, 1500.0];
/// Default thickness of the evaluation model, mm (Sec. 4.1.2).
pub const DEFAULT_PLATE_THICKNESS_MM: f64 = 5.5;
/// Default rate of resizing at a full thumbstick: the size is multiplied
/// by `exp(rate)` per second, so 30 to 1500 mm takes 2.6 s.
pub const DEFAULT_RESIZE_RATE_PER_S: f64 = 1.5;
/// Default factor on the rate while the fine mode (the grip) is held.
pub const DEFAULT_FINE_FACTOR: f64 = 0.15;
/// Default speed of the felt-offset marker at a full thumbstick, mm/s.
pub const DEFAULT_OFFSET_RATE_MM_PER_S: f64 = 120.0;
/// Largest felt offset the marker takes either way, mm.
pub const MAX_OFFSET_MM: f64 = 750.0;
/// Default time a confirm may arrive after the trial's time, s: the page's
/// countdown and the server's clock are a request apart.
pub const DEFAULT_TIMEOUT_GRACE_S: f64 = 1.0;
/// Default time without a request after which a page's claim on a
/// participant lapses and another page may take the session, s.
pub const DEFAULT_CLAIM_TIMEOUT_S: f64 = 15.0;
/// Longest trial or break, s.
pub const MAX_TIME_S: f64 = 3600.0;
/// Most repetitions.
pub const MAX_REPETITIONS: usize = 20;

/// The options of a study (`study.json`'s `options`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyOptions {
    /// Time of one trial, s; default [`DEFAULT_TRIAL_TIME_S`].
    pub trial_time_s: f64,
    /// Repetitions of each sample × initial size of a calibration; default
    /// [`DEFAULT_REPETITIONS`].
    pub repetitions: usize,
    /// Repetitions of each shape of a user study; default
    /// [`DEFAULT_CHOICE_REPETITIONS`].
    pub choice_repetitions: usize,
    /// Trials between breaks (0: no breaks); default [`DEFAULT_BREAK_EVERY`].
    pub break_every: usize,
    /// Length of a break, s; default [`DEFAULT_BREAK_S`].
    pub break_s: f64,
    /// Wield the reference controller (the actual shape of the visual) at
    /// the start and after each break; default true.
    pub reference: bool,
    /// Smallest and largest length and width of the evaluation model, mm;
    /// default [`DEFAULT_SIZE_RANGE_MM`].
    pub size_range_mm: [f64; 2],
    /// Thickness of the evaluation model, mm; default
    /// [`DEFAULT_PLATE_THICKNESS_MM`].
    pub plate_thickness_mm: f64,
    /// Resizing rate at a full thumbstick, 1/s; default
    /// [`DEFAULT_RESIZE_RATE_PER_S`].
    pub resize_rate_per_s: f64,
    /// Factor on the rate in the fine mode; default [`DEFAULT_FINE_FACTOR`].
    pub fine_factor: f64,
    /// Speed of the felt-offset marker at a full thumbstick, mm/s; default
    /// [`DEFAULT_OFFSET_RATE_MM_PER_S`].
    pub offset_rate_mm_per_s: f64,
    /// The handle centre in the grip frame of the tracked controller
    /// fastened to the handle (WebXR's grip space: `x` right, `y` up, `z`
    /// back toward the wrist), mm; measured once per mount; default `[0, 0, 0]`.
    pub mount_offset_mm: [f64; 3],
    /// Seed of the trial orders (each participant's order is drawn from it
    /// and the participant's id); default 1.
    pub seed: u64,
    /// Time a confirm may arrive late, s; default [`DEFAULT_TIMEOUT_GRACE_S`].
    pub timeout_grace_s: f64,
    /// Time after which an idle page's claim lapses, s; default
    /// [`DEFAULT_CLAIM_TIMEOUT_S`].
    pub claim_timeout_s: f64,
}

impl Default for StudyOptions {
    fn default() -> Self {
        StudyOptions {
            trial_time_s: DEFAULT_TRIAL_TIME_S,
            repetitions: DEFAULT_REPETITIONS,
            choice_repetitions: DEFAULT_CHOICE_REPETITIONS,
            break_every: DEFAULT_BREAK_EVERY,
            break_s: DEFAULT_BREAK_S,
            reference: true,
            size_range_mm: DEFAULT_SIZE_RANGE_MM,
            plate_thickness_mm: DEFAULT_PLATE_THICKNESS_MM,
            resize_rate_per_s: DEFAULT_RESIZE_RATE_PER_S,
            fine_factor: DEFAULT_FINE_FACTOR,
            offset_rate_mm_per_s: DEFAULT_OFFSET_RATE_MM_PER_S,
            mount_offset_mm: [0.0; 3],
            seed: 1,
            timeout_grace_s: DEFAULT_TIMEOUT_GRACE_S,
            claim_timeout_s: DEFAULT_CLAIM_TIMEOUT_S,
        }
    }
}

fn bad(field: &str, value: impl std::fmt::Display, expected: &str) -> Error {
    Error::invalid(
        Field::Other(format!("options.{field}")),
        format!("{value}: expected {expected}"),
    )
}

impl StudyOptions {
    /// Checks every option's range, naming the first out of it.
    pub fn validate(&self) -> Result<()> {
        let time = |v: f64, name: &str, lo: f64| {
            if v.is_finite() && v >= lo && v <= MAX_TIME_S {
                Ok(())
            } else {
                Err(bad(name, v, &format!("{lo} to {MAX_TIME_S} s")))
            }
        };
        time(self.trial_time_s, "trial_time_s", 1.0)?;
        time(self.break_s, "break_s", 0.0)?;
        time(self.timeout_grace_s, "timeout_grace_s", 0.0)?;
        time(self.claim_timeout_s, "claim_timeout_s", 1.0)?;
        for (v, name) in [
            (self.repetitions, "repetitions"),
            (self.choice_repetitions, "choice_repetitions"),
        ] {
            if !(1..=MAX_REPETITIONS).contains(&v) {
                return Err(bad(name, v, &format!("1 to {MAX_REPETITIONS}")));
            }
        }
        if self.break_every > 10_000 {
            return Err(bad("break_every", self.break_every, "0 to 10000"));
        }
        let [lo, hi] = self.size_range_mm;
        if !(lo.is_finite() && hi.is_finite() && lo >= 1.0 && hi > lo && hi <= 10_000.0) {
            return Err(bad(
                "size_range_mm",
                format!("[{lo}, {hi}]"),
                "1 <= smallest < largest <= 10000 mm",
            ));
        }
        if !(self.plate_thickness_mm.is_finite()
            && self.plate_thickness_mm > 0.0
            && self.plate_thickness_mm <= 100.0)
        {
            return Err(bad(
                "plate_thickness_mm",
                self.plate_thickness_mm,
                "more than 0 and at most 100 mm",
            ));
        }
        if !(self.resize_rate_per_s.is_finite()
            && self.resize_rate_per_s > 0.0
            && self.resize_rate_per_s <= 20.0)
        {
            return Err(bad(
                "resize_rate_per_s",
                self.resize_rate_per_s,
                "more than 0 and at most 20 per s",
            ));
        }
        if !(self.offset_rate_mm_per_s.is_finite()
            && self.offset_rate_mm_per_s > 0.0
            && self.offset_rate_mm_per_s <= 2000.0)
        {
            return Err(bad(
                "offset_rate_mm_per_s",
                self.offset_rate_mm_per_s,
                "more than 0 and at most 2000 mm/s",
            ));
        }
        if !(self.fine_factor.is_finite() && self.fine_factor > 0.0 && self.fine_factor <= 1.0) {
            return Err(bad(
                "fine_factor",
                self.fine_factor,
                "more than 0 and at most 1",
            ));
        }
        if !self
            .mount_offset_mm
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 1000.0)
        {
            return Err(bad(
                "mount_offset_mm",
                format!("{:?}", self.mount_offset_mm),
                "three values of at most 1000 mm either way",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_the_papers_and_pass() {
        let o = StudyOptions::default();
        o.validate().unwrap();
        assert_eq!(
            (o.trial_time_s, o.repetitions, o.break_every),
            (30.0, 2, 16)
        );
        assert_eq!(o.size_range_mm, [30.0, 1500.0]);
        for (edit, field) in [
            (
                (|o: &mut StudyOptions| o.trial_time_s = 0.5) as fn(&mut StudyOptions),
                "trial_time_s",
            ),
            (|o| o.repetitions = 0, "repetitions"),
            (|o| o.size_range_mm = [50.0, 40.0], "size_range_mm"),
            (|o| o.resize_rate_per_s = f64::NAN, "resize_rate_per_s"),
            (|o| o.mount_offset_mm = [0.0, 2e3, 0.0], "mount_offset_mm"),
        ] {
            let mut o = StudyOptions::default();
            edit(&mut o);
            let e = o.validate().unwrap_err();
            assert!(e.is_user_error() && e.to_string().contains(field), "{e}");
        }
    }
}
