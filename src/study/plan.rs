//! A participant's trials in the order they are run: for a calibration
//! every sample × both initial sizes × the repetitions (Fujinawa et al.
//! 2017, Sec. 4.1.3: 16 × 2 × 2 = 64 "in the random order"), for a user
//! study every shape × its repetitions (Sec. 6.2.3: 5 × 4 = 20). The order
//! is a Fisher–Yates shuffle seeded by the study's seed and the
//! participant's id, so that it is drawn once and is the same on every
//! reload, restart or machine.

use super::options::StudyOptions;
use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// The initial size of the evaluation model in a trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// The smallest size, both sides.
    Min,
    /// The largest size, both sides.
    Max,
}

impl Start {
    /// `min` or `max`, as `responses.csv` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Start::Min => "min",
            Start::Max => "max",
        }
    }

    /// The initial length and width, mm, of the study's size range.
    pub fn size_mm(self, o: &StudyOptions) -> [f64; 2] {
        let v = match self {
            Start::Min => o.size_range_mm[0],
            Start::Max => o.size_range_mm[1],
        };
        [v, v]
    }
}

/// One planned trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PlannedTrial {
    /// 1-based number in the participant's order.
    pub trial: usize,
    /// The sample (calibration) or the shape (user study) shown: an index
    /// into the study's list.
    pub item: usize,
    /// The initial size (calibration); none in a user study.
    pub start: Option<Start>,
    /// 1-based repetition of this item (and initial size).
    pub repetition: usize,
}

/// A seed of `participant` under the study seed `seed`: FNV-1a of the id
/// mixed into the seed.
fn participant_seed(seed: u64, participant: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in participant.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    seed ^ h
}

/// Shuffles `v` in place (Fisher–Yates).
fn shuffle<T>(v: &mut [T], rng: &mut Rng) {
    for i in (1..v.len()).rev() {
        v.swap(i, rng.below(i + 1));
    }
}

/// The calibration trials of `participant` over `samples` samples.
pub fn calibration(samples: usize, o: &StudyOptions, participant: &str) -> Vec<PlannedTrial> {
    let mut v = Vec::with_capacity(samples * 2 * o.repetitions);
    for item in 0..samples {
        for start in [Start::Min, Start::Max] {
            for repetition in 1..=o.repetitions {
                v.push((item, Some(start), repetition));
            }
        }
    }
    numbered(v, o.seed, participant)
}

/// The user-study trials of `participant` over `shapes` shapes.
pub fn user_study(shapes: usize, o: &StudyOptions, participant: &str) -> Vec<PlannedTrial> {
    let mut v = Vec::with_capacity(shapes * o.choice_repetitions);
    for item in 0..shapes {
        for repetition in 1..=o.choice_repetitions {
            v.push((item, None, repetition));
        }
    }
    numbered(v, o.seed, participant)
}

fn numbered(
    mut v: Vec<(usize, Option<Start>, usize)>,
    seed: u64,
    participant: &str,
) -> Vec<PlannedTrial> {
    let mut rng = Rng::new(participant_seed(seed, participant));
    shuffle(&mut v, &mut rng);
    v.into_iter()
        .enumerate()
        .map(|(k, (item, start, repetition))| PlannedTrial {
            trial: k + 1,
            item,
            start,
            repetition,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn a_calibration_plan_holds_every_condition_once_in_a_participants_own_order() {
        let o = StudyOptions::default();
        let a = calibration(16, &o, "P01");
        assert_eq!(a.len(), 64);
        let set: HashSet<_> = a.iter().map(|t| (t.item, t.start, t.repetition)).collect();
        assert_eq!(set.len(), 64);
        assert!(a.iter().enumerate().all(|(k, t)| t.trial == k + 1));
        assert_eq!(a, calibration(16, &o, "P01"), "drawn the same every time");
        let b = calibration(16, &o, "P02");
        assert_ne!(
            a.iter().map(|t| t.item).collect::<Vec<_>>(),
            b.iter().map(|t| t.item).collect::<Vec<_>>()
        );
        // Shuffled: not the order of construction.
        assert!(a.windows(2).any(|w| w[0].item > w[1].item));
        let u = user_study(5, &o, "P01");
        assert_eq!(u.len(), 20);
        for s in 0..5 {
            assert_eq!(u.iter().filter(|t| t.item == s).count(), 4);
        }
    }
}
