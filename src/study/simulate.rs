//! Simulated participants — **not people** — so that a study's whole loop
//! is tested and a lab can plan one before inviting anyone. A simulated
//! participant perceives a controller through a perception model (the
//! truth), scaled by a bias per participant and output `exp(N(0, σ_p²))`,
//! a noise per trial `exp(N(0, σ_t²))` and the initial size's pull (`1 ∓ s`
//! from the minimum or maximum), as [`crate::perception::synthetic`] does;
//! then it adjusts the evaluation model as a person at the thumbstick
//! would ([`adjust`]): it pushes the stick toward what it perceives under
//! the page's rate control, takes the fine mode near it, and confirms once
//! both sides are within a tolerance, or times out. In a user study it
//! wields every test controller and picks the one whose perceived size is
//! nearest the shape shown (Euclidean, mm), as [`crate::app::table3`] does.

use super::folder::{Study, StudyKind};
use super::options::StudyOptions;
use super::plan::Start;
use super::record::{Answer, Answered, Answers, Mode, Status};
use crate::error::{Error, Field, Result};
use crate::perception::{Model, PerceptionModel};
use crate::rng::Rng;

/// Default simulated participants.
pub const DEFAULT_PARTICIPANTS: usize = 8;
/// Most simulated participants.
pub const MAX_PARTICIPANTS: usize = 1000;
/// Default relative tolerance within which a simulated participant
/// confirms (of each side).
pub const DEFAULT_TOLERANCE: f64 = 0.02;
/// Default reaction time before the stick moves and before a confirm, s.
pub const DEFAULT_REACTION_S: f64 = 0.4;
/// Frame rate of the simulated adjustment, Hz (a Quest's 72 Hz).
pub const FRAME_HZ: f64 = 72.0;

/// Options of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Participants; default [`DEFAULT_PARTICIPANTS`].
    pub participants: usize,
    /// Seed; default 1.
    pub seed: u64,
    /// σ of the log participant bias; default
    /// [`crate::perception::synthetic::DEFAULT_PARTICIPANT_BIAS`].
    pub participant_bias: f64,
    /// σ of the log trial noise; default
    /// [`crate::perception::synthetic::DEFAULT_TRIAL_NOISE`].
    pub trial_noise: f64,
    /// Initial size's pull; default
    /// [`crate::perception::synthetic::DEFAULT_START_EFFECT`].
    pub start_effect: f64,
    /// Relative tolerance of a confirm; default [`DEFAULT_TOLERANCE`].
    pub tolerance: f64,
    /// Reaction time, s; default [`DEFAULT_REACTION_S`].
    pub reaction_s: f64,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        use crate::perception::synthetic as s;
        SimulationOptions {
            participants: DEFAULT_PARTICIPANTS,
            seed: 1,
            participant_bias: s::DEFAULT_PARTICIPANT_BIAS,
            trial_noise: s::DEFAULT_TRIAL_NOISE,
            start_effect: s::DEFAULT_START_EFFECT,
            tolerance: DEFAULT_TOLERANCE,
            reaction_s: DEFAULT_REACTION_S,
        }
    }
}

impl SimulationOptions {
    fn validate(&self) -> Result<()> {
        if !(1..=MAX_PARTICIPANTS).contains(&self.participants) {
            return Err(Error::invalid(
                Field::Participants,
                format!("{}: expected 1 to {MAX_PARTICIPANTS}", self.participants),
            ));
        }
        for (v, name) in [
            (self.participant_bias, "participant_bias"),
            (self.trial_noise, "trial_noise"),
            (self.start_effect, "start_effect"),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(Error::invalid(
                    Field::Noise,
                    format!("{name} = {v}: expected 0 to 1"),
                ));
            }
        }
        if !(self.tolerance > 0.0 && self.tolerance <= 0.5) {
            return Err(Error::invalid(
                "tolerance",
                format!("{}: expected more than 0 and at most 0.5", self.tolerance),
            ));
        }
        Ok(())
    }
}

/// The outcome of one adjustment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adjusted {
    /// The size confirmed (or reached when the time ran out), mm.
    pub size_mm: [f64; 2],
    /// Time taken, s.
    pub time_s: f64,
    /// The time ran out before a confirm.
    pub timed_out: bool,
}

/// The thumbstick a participant pushes at `size_mm` aiming at `goal_mm`:
/// `([x, y] axes in −1..1, fine mode)`, `x` widening and `y` lengthening
/// (the page's mapping). The push is proportional to the logarithmic error
/// and saturates; the fine mode is held within 15 % of the goal.
pub fn stick(size_mm: [f64; 2], goal_mm: [f64; 2], o: &StudyOptions) -> ([f64; 2], bool) {
    let err = [
        (goal_mm[1] / size_mm[1]).ln(),
        (goal_mm[0] / size_mm[0]).ln(),
    ];
    let fine = err.iter().all(|e| e.abs() < 0.15);
    let rate = o.resize_rate_per_s * if fine { o.fine_factor } else { 1.0 };
    // Close the error in about 0.3 s at this rate.
    let gain = 1.0 / (0.3 * rate);
    (err.map(|e| (gain * e).clamp(-1.0, 1.0)), fine)
}

/// One frame of the page's rate control: each side multiplied by
/// `exp(rate · axis · dt)`, within the size range.
pub fn resize(
    size_mm: [f64; 2],
    axes: [f64; 2],
    fine: bool,
    dt_s: f64,
    o: &StudyOptions,
) -> [f64; 2] {
    let rate = o.resize_rate_per_s * if fine { o.fine_factor } else { 1.0 };
    let [lo, hi] = o.size_range_mm;
    [
        (size_mm[0] * (rate * axes[1] * dt_s).exp()).clamp(lo, hi),
        (size_mm[1] * (rate * axes[0] * dt_s).exp()).clamp(lo, hi),
    ]
}

/// Adjusts the evaluation model from `initial_mm` toward `goal_mm` at
/// [`FRAME_HZ`] under the study's rate control and time limit.
pub fn adjust(
    initial_mm: [f64; 2],
    goal_mm: [f64; 2],
    o: &StudyOptions,
    s: &SimulationOptions,
) -> Adjusted {
    let dt = 1.0 / FRAME_HZ;
    let mut size = initial_mm;
    let mut t = s.reaction_s;
    while t < o.trial_time_s {
        let within = (0..2).all(|k| ((size[k] / goal_mm[k]).ln()).abs() <= s.tolerance);
        if within {
            let time_s = t + s.reaction_s;
            return Adjusted {
                size_mm: size,
                time_s,
                timed_out: time_s > o.trial_time_s,
            };
        }
        let (axes, fine) = stick(size, goal_mm, o);
        size = resize(size, axes, fine, dt, o);
        t += dt;
    }
    Adjusted {
        size_mm: size,
        time_s: o.trial_time_s,
        timed_out: true,
    }
}

/// Places the felt-offset marker from 0 toward `goal_mm` under the
/// page's rate control (the fine mode within 10 mm), confirming within
/// 0.3 mm or a quarter of the tolerance of the goal after a reaction:
/// `(offset_mm, time_s)`.
pub fn adjust_offset(goal_mm: f64, o: &StudyOptions, s: &SimulationOptions) -> (f64, f64) {
    let dt = 1.0 / FRAME_HZ;
    let (mut x, mut t) = (0.0f64, s.reaction_s);
    // Approached from one side only (the bar starts on the axis), so a
    // confirm short of the goal would bias every answer toward the axis:
    // the band is a quarter of the sizes' tolerance, or 0.3 mm.
    let within = (0.25 * s.tolerance * goal_mm.abs()).max(0.3);
    while t < o.trial_time_s {
        let err = goal_mm - x;
        if err.abs() <= within {
            return (x, t + s.reaction_s);
        }
        let rate = o.offset_rate_mm_per_s * if err.abs() < 10.0 { o.fine_factor } else { 1.0 };
        let axis = (err / (0.3 * rate)).clamp(-1.0, 1.0);
        x += rate * axis * dt;
        t += dt;
    }
    (x, o.trial_time_s)
}

/// A simulated participant.
#[derive(Debug, Clone)]
pub struct SimulatedParticipant {
    /// Its id, `S01`….
    pub id: String,
    bias: [f64; 2],
    offset_bias: f64,
    rng: Rng,
    /// The offsets' own stream: the sizes drawn are those without offsets.
    offset_rng: Rng,
}

impl SimulatedParticipant {
    /// Participant `k` (0-based) of a simulation seeded by `s.seed`.
    pub fn new(k: usize, s: &SimulationOptions) -> Self {
        let mut rng = Rng::new(s.seed.wrapping_mul(0x9E37_79B9).wrapping_add(k as u64));
        let bias = [
            (s.participant_bias * rng.normal()).exp(),
            (s.participant_bias * rng.normal()).exp(),
        ];
        let mut offset_rng = Rng::new(s.seed.wrapping_mul(0x6f66_6673).wrapping_add(k as u64));
        let offset_bias = (s.participant_bias * offset_rng.normal()).exp();
        SimulatedParticipant {
            id: format!("S{:02}", k + 1),
            bias,
            offset_bias,
            rng,
            offset_rng,
        }
    }

    /// What it aims at for a controller of `features` started at `start`:
    /// the truth's perceived size, biased and noisy, within the range.
    pub fn goal_mm(
        &mut self,
        truth: &dyn PerceptionModel,
        features: [f64; 3],
        start: Option<Start>,
        o: &StudyOptions,
        s: &SimulationOptions,
    ) -> Result<[f64; 2]> {
        let p = truth.predict(features)?;
        let sign = match start {
            Some(Start::Min) => -1.0,
            Some(Start::Max) => 1.0,
            None => 0.0,
        };
        let [lo, hi] = o.size_range_mm;
        let mut out = [p.length_mm, p.width_mm];
        for k in 0..2 {
            out[k] = (out[k]
                * self.bias[k]
                * (1.0 + sign * s.start_effect)
                * (s.trial_noise * self.rng.normal()).exp())
            .clamp(lo, hi);
        }
        Ok(out)
    }
}

impl SimulatedParticipant {
    /// Where it feels the centre of mass of `sample` beside the axis, for a
    /// sample off the axis: the truth's offset output, biased and noisy as
    /// [`crate::perception::synthetic`] does it, plus its absolute noise.
    pub fn goal_offset_mm(
        &mut self,
        truth: &Model,
        sample: &super::folder::Sample,
        s: &SimulationOptions,
    ) -> Result<Option<f64>> {
        if !sample.is_off_axis() {
            return Ok(None);
        }
        let p = crate::mass::MassProperties {
            ix_g_mm2: sample.ix_g_mm2,
            iy_g_mm2: sample.iy_g_mm2,
            my_g_mm: sample.my_g_mm,
            mx_g_mm: sample.mx_g_mm.unwrap_or(0.0),
            ..Default::default()
        };
        truth.require_offset("a simulated participant's felt offset")?;
        let felt = truth.required_offset(&p)?.offset_mm;
        let noisy = felt * self.offset_bias * (s.trial_noise * self.offset_rng.normal()).exp()
            + crate::perception::synthetic::DEFAULT_OFFSET_NOISE_MM * self.offset_rng.normal();
        let max = super::options::MAX_OFFSET_MM;
        Ok(Some(noisy.clamp(-max, max)))
    }
}

/// What a simulated participant aimed at in a calibration trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Participant id.
    pub participant: String,
    /// Trial number.
    pub trial: usize,
    /// The size aimed at, `[length, width]` mm.
    pub size_mm: [f64; 2],
    /// The offset aimed at, mm, for a sample off the axis.
    pub offset_mm: Option<f64>,
}

/// The result of a simulated study.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The simulated answers (mode simulated), as the record would hold them.
    pub answers: Answers,
    /// Each trial's goal `(participant, trial, [length, width] mm)` (a
    /// calibration): what the simulated participant aimed at.
    pub goals: Vec<Goal>,
    /// Mean time of a trial, s.
    pub mean_time_s: f64,
    /// Trials that timed out.
    pub timed_out: usize,
}

/// Runs `study`'s plan with simulated participants perceiving through `truth`.
pub fn simulate(study: &Study, truth: &Model, s: &SimulationOptions) -> Result<Simulation> {
    s.validate()?;
    let o = &study.file.options;
    let mut answers = Answers::new();
    let mut goals = Vec::new();
    let (mut time, mut n, mut timed_out) = (0.0, 0usize, 0usize);
    let mut seq = 0;
    for k in 0..s.participants {
        let mut who = SimulatedParticipant::new(k, s);
        let trials = study.plan(&who.id);
        let mine = answers.entry(who.id.clone()).or_default();
        for t in trials {
            let (answer, adjusted) = match study.file.kind {
                StudyKind::Calibration => {
                    let sample = &study.file.samples[t.item];
                    let goal =
                        who.goal_mm(truth.eval.as_ref(), sample.features(), t.start, o, s)?;
                    let goal_offset = who.goal_offset_mm(truth, sample, s)?;
                    goals.push(Goal {
                        participant: who.id.clone(),
                        trial: t.trial,
                        size_mm: goal,
                        offset_mm: goal_offset,
                    });
                    let initial = t.start.map_or(o.size_range_mm, |st| st.size_mm(o));
                    let mut a = adjust(initial, goal, o, s);
                    // The offset is placed once the size is confirmed.
                    let offset_mm = goal_offset.map(|g| {
                        let (x, t_s) = adjust_offset(g, o, s);
                        a.time_s = (a.time_s + t_s).min(o.trial_time_s);
                        a.timed_out |= a.time_s >= o.trial_time_s;
                        x
                    });
                    (
                        Answer::Size {
                            length_mm: a.size_mm[0],
                            width_mm: a.size_mm[1],
                            offset_mm,
                        },
                        a,
                    )
                }
                StudyKind::UserStudy => {
                    let shown = study.file.designs[t.item].target_mm;
                    let mut best = (0, f64::INFINITY);
                    for (c, d) in study.file.designs.iter().enumerate() {
                        let felt = who.goal_mm(truth.eval.as_ref(), d.features, None, o, s)?;
                        let dist = (felt[0] - shown[0]).powi(2) + (felt[1] - shown[1]).powi(2);
                        if dist < best.1 {
                            best = (c, dist);
                        }
                    }
                    let time_s = s.reaction_s * (2.0 + study.file.designs.len() as f64);
                    (
                        Answer::Choice {
                            chosen: study.file.designs[best.0].id.clone(),
                        },
                        Adjusted {
                            size_mm: shown,
                            time_s,
                            timed_out: time_s > o.trial_time_s,
                        },
                    )
                }
            };
            time += adjusted.time_s;
            n += 1;
            timed_out += usize::from(adjusted.timed_out);
            mine.insert(
                t.trial,
                Answered {
                    item: study.item_id(t.item).to_string(),
                    start: t.start,
                    repetition: t.repetition,
                    answer,
                    time_s: adjusted.time_s,
                    status: if adjusted.timed_out {
                        Status::TimedOut
                    } else {
                        Status::Ok
                    },
                    mode: Mode::Simulated,
                    seq,
                },
            );
            seq += 1;
        }
    }
    Ok(Simulation {
        answers,
        goals,
        mean_time_s: if n == 0 { 0.0 } else { time / n as f64 },
        timed_out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_adjustment_reaches_its_goal_from_either_end_within_the_papers_time() {
        let o = StudyOptions::default();
        let s = SimulationOptions::default();
        for (start, goal) in [
            ([30.0, 30.0], [400.0, 180.0]),
            ([1500.0, 1500.0], [250.0, 90.0]),
        ] {
            let a = adjust(start, goal, &o, &s);
            assert!(!a.timed_out, "{a:?}");
            for k in 0..2 {
                assert!((a.size_mm[k] / goal[k]).ln().abs() <= s.tolerance, "{a:?}");
            }
            assert!(a.time_s > 1.0 && a.time_s < 10.0, "{a:?}");
        }
        // A trial too short to get there times out at the size reached.
        let short = StudyOptions {
            trial_time_s: 1.0,
            ..o
        };
        let a = adjust([30.0, 30.0], [1400.0, 1400.0], &short, &s);
        assert!(a.timed_out && a.size_mm[0] < 1400.0, "{a:?}");
    }
}

/// What a fit to a simulated calibration recovers.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Recovery {
    /// Trials fitted (status ok).
    pub trials: usize,
    /// Leave-one-controller-out errors of each family that can be fitted.
    pub families: Vec<crate::perception::fit::CvErrors>,
    /// The truth's family.
    pub family: String,
    /// RMS over the samples of the fitted model's prediction minus the
    /// truth's, `[length, width]` mm (the truth's family fitted to all).
    pub rms_vs_truth_mm: [f64; 2],
    /// The same relative to the truth's mean prediction, percent.
    pub rms_vs_truth_percent: [f64; 2],
    /// The fitted parameters.
    pub fitted: serde_json::Value,
    /// The truth's parameters.
    pub truth: serde_json::Value,
    /// An asymmetric kit's: the fitted offset output's scale over the
    /// truth's (its exponents are the prior's, held).
    pub offset_scale_vs_truth: Option<f64>,
}

/// The answers of a calibration as a data set for fitting (status ok).
pub fn dataset(study: &Study, answers: &Answers) -> crate::perception::data::Dataset {
    let mut trials = Vec::new();
    let mut excluded = 0;
    for (p, m) in answers {
        for a in m.values() {
            let (
                Answer::Size {
                    length_mm,
                    width_mm,
                    offset_mm,
                },
                Status::Ok,
            ) = (&a.answer, a.status)
            else {
                excluded += 1;
                continue;
            };
            let Some(s) = study.file.samples.iter().find(|s| s.id == a.item) else {
                continue;
            };
            trials.push(crate::perception::data::Trial {
                line: 0,
                participant: p.clone(),
                controller: a.item.clone(),
                features: s.features(),
                size_mm: [*length_mm, *width_mm],
                offset: s.mx_g_mm.map(|mx| crate::perception::data::OffsetResponse {
                    mx_g_mm: if s.is_off_axis() { mx } else { 0.0 },
                    offset_mm: offset_mm.unwrap_or(0.0),
                }),
            });
        }
    }
    crate::perception::data::Dataset {
        trials,
        source: study.dir.join("simulated"),
        sha256: String::new(),
        synthetic: true,
        excluded,
    }
}

/// Fits a simulated calibration's answers and compares the fit with the truth.
pub fn recovery(study: &Study, answers: &Answers, truth: &Model) -> Result<Recovery> {
    use crate::perception::fit::{cross_validate, fitter, FITTERS};
    let d = dataset(study, answers);
    let mut families = Vec::new();
    for f in FITTERS {
        match cross_validate(f, &d) {
            Ok(cv) => families.push(cv),
            Err(e) if e.is_user_error() => {}
            Err(e) => return Err(e),
        }
    }
    let f = fitter(&truth.file.family)?;
    let x: Vec<[f64; 3]> = d.trials.iter().map(|t| t.features).collect();
    let y: Vec<[f64; 2]> = d.trials.iter().map(|t| t.size_mm).collect();
    let fitted = (f.fit)(&x, &y)?;
    let (mut se, mut mean) = ([0.0; 2], [0.0; 2]);
    for s in &study.file.samples {
        let a = fitted.predict(s.features())?;
        let b = truth.eval.predict(s.features())?;
        se[0] += (a.length_mm - b.length_mm).powi(2);
        se[1] += (a.width_mm - b.width_mm).powi(2);
        mean[0] += b.length_mm;
        mean[1] += b.width_mm;
    }
    let n = study.file.samples.len() as f64;
    let rms = se.map(|v| (v / n).sqrt());
    let ln_scale =
        |f: &crate::perception::offset::OffsetFile| f.parameters["ln_intercept"].as_f64();
    let offset_scale_vs_truth = match (
        &truth.file.offset,
        study.file.samples.iter().any(|s| s.is_off_axis()),
    ) {
        (Some(t), true) => {
            use crate::perception::offset_fit::{fit_to, PRIOR_SCALE};
            fit_to(&d, PRIOR_SCALE)?.and_then(|f| Some((ln_scale(&f.file)? - ln_scale(t)?).exp()))
        }
        _ => None,
    };
    Ok(Recovery {
        offset_scale_vs_truth,
        trials: d.trials.len(),
        families,
        family: f.name.into(),
        rms_vs_truth_percent: [
            100.0 * rms[0] / (mean[0] / n),
            100.0 * rms[1] / (mean[1] / n),
        ],
        rms_vs_truth_mm: rms,
        fitted: fitted.parameters(),
        truth: truth.eval.parameters(),
    })
}

/// A simulation's summary as text: a calibration's recovery or a user
/// study's confusion matrix.
pub fn render(
    study: &Study,
    truth: &Model,
    s: &SimulationOptions,
    sim: &Simulation,
) -> Result<String> {
    use std::fmt::Write as _;
    let mut out = String::new();
    let trials: usize = sim.answers.values().map(|m| m.len()).sum();
    let _ = writeln!(
        out,
        "SIMULATED participants (not people): {} x {} trials, truth {} ({}), participant bias σ {} and trial noise σ {} (log), seed {}",
        s.participants,
        trials / s.participants.max(1),
        truth.file.name,
        truth.file.family,
        s.participant_bias,
        s.trial_noise,
        s.seed
    );
    let _ = writeln!(
        out,
        "mean trial time {:.1} s of {} s; {} timed out",
        sim.mean_time_s, study.file.options.trial_time_s, sim.timed_out
    );
    match study.file.kind {
        StudyKind::Calibration => {
            let r = recovery(study, &sim.answers, truth)?;
            let _ = writeln!(
                out,
                "leave-one-controller-out errors of a fit ({} trials):",
                r.trials
            );
            for f in &r.families {
                let _ = writeln!(
                    out,
                    "  {:<10} RMSE L {:6.1} mm, W {:6.1} mm",
                    f.family, f.loo_rmse_length_mm, f.loo_rmse_width_mm
                );
            }
            let _ = writeln!(
                out,
                "the truth's family ({}) fitted to all: its predictions on the samples differ from the truth's by RMS {:.1} mm ({:.1} %) in L and {:.1} mm ({:.1} %) in W",
                r.family, r.rms_vs_truth_mm[0], r.rms_vs_truth_percent[0], r.rms_vs_truth_mm[1], r.rms_vs_truth_percent[1]
            );
            if let Some(k) = r.offset_scale_vs_truth {
                let _ = writeln!(
                    out,
                    "the offset output fitted to the felt offsets: {k:.3} x the truth's scale"
                );
            }
            let _ = writeln!(out, "  fitted parameters: {}", r.fitted);
            let _ = writeln!(out, "  true parameters:   {}", r.truth);
        }
        StudyKind::UserStudy => {
            let c = super::report::confusion(study, &sim.answers);
            out.push_str(&super::report::render(&c));
        }
    }
    Ok(out)
}
