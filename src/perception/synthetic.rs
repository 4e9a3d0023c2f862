//! Synthetic perceptual data for tests and demos — **not people**. A known
//! ground-truth model (by default the embedded prior) gives each
//! controller's perceived size; each participant scales it by a bias
//! `exp(N(0, σ_p²))` per output, each trial by noise `exp(N(0, σ_t²))` and by
//! the starting size of the method of adjustment (`1 ∓ s` for starts at the
//! minimum and the maximum); responses stay within the VR model's 30–1500 mm.
//! The protocol of the paper: two starting sizes, two repetitions.
//! Every row is labelled `synthetic` in its `source` column. Controllers
//! with a lateral static moment (an asymmetric kit) also get a perceived
//! offset of their centre of mass from a truth's offset output, scaled by
//! the same kind of participant bias and trial noise plus an absolute
//! [`DEFAULT_OFFSET_NOISE_MM`].

use super::PerceptionModel;
use crate::error::Result;
use crate::rng::Rng;
use std::io::Write;

/// Default participant bias, standard deviation of its logarithm.
pub const DEFAULT_PARTICIPANT_BIAS: f64 = 0.08;
/// Default trial noise, standard deviation of its logarithm.
pub const DEFAULT_TRIAL_NOISE: f64 = 0.10;
/// Default starting-size effect.
pub const DEFAULT_START_EFFECT: f64 = 0.03;
/// Default absolute noise of a reported offset, standard deviation, mm: a
/// participant places the felt centre of mass to a few millimetres.
pub const DEFAULT_OFFSET_NOISE_MM: f64 = 2.0;
/// Smallest and largest size the VR evaluation model takes, mm (paper 4.1.2).
pub const RESPONSE_RANGE_MM: (f64, f64) = (30.0, 1500.0);

/// Options of the simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticOptions {
    /// Participants; default 10.
    pub participants: usize,
    /// Repetitions per controller and start; default 2.
    pub repetitions: usize,
    /// Seed; default 1.
    pub seed: u64,
    /// σ of the log participant bias; default 0.08.
    pub participant_bias: f64,
    /// σ of the log trial noise; default 0.10.
    pub trial_noise: f64,
    /// Starting-size effect; default 0.03.
    pub start_effect: f64,
}

impl Default for SyntheticOptions {
    fn default() -> Self {
        SyntheticOptions {
            participants: 10,
            repetitions: 2,
            seed: 1,
            participant_bias: DEFAULT_PARTICIPANT_BIAS,
            trial_noise: DEFAULT_TRIAL_NOISE,
            start_effect: DEFAULT_START_EFFECT,
        }
    }
}

/// One simulated trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Participant id, `S01`…
    pub participant: String,
    /// Controller id.
    pub controller: String,
    /// `min` or `max`.
    pub start: &'static str,
    /// 1-based repetition.
    pub repetition: usize,
    /// Reported size, mm.
    pub size_mm: [f64; 2],
    /// Reported lateral offset of the centre of mass, mm, for a controller
    /// of an asymmetric kit.
    pub offset_mm: Option<f64>,
}

/// What an asymmetric kit's simulation needs: each controller's lateral
/// static moment (g·mm, in the order of the controllers) and the offset
/// output of the truth.
#[derive(Debug, Clone, Copy)]
pub struct OffsetTruth<'a> {
    /// `M_x` of each controller, g·mm.
    pub mx_g_mm: &'a [f64],
    /// The truth's offset output.
    pub model: &'a super::offset::ComRatio,
}

/// Simulates the responses to `controllers` (`(id, features)`), with the
/// perceived offsets of `offsets` when given.
pub fn simulate(
    controllers: &[(String, [f64; 3])],
    truth: &dyn PerceptionModel,
    offsets: Option<OffsetTruth>,
    o: &SyntheticOptions,
) -> Result<Vec<Row>> {
    let mut rng = Rng::new(o.seed);
    // The offset's own stream: the sizes drawn are those without offsets.
    let mut offset_rng = Rng::new(o.seed ^ 0x6f66_6673_6574);
    let mut rows = Vec::with_capacity(o.participants * controllers.len() * 2 * o.repetitions);
    for p in 0..o.participants {
        let bias = [
            (o.participant_bias * rng.normal()).exp(),
            (o.participant_bias * rng.normal()).exp(),
        ];
        let offset_bias = (o.participant_bias * offset_rng.normal()).exp();
        for repetition in 1..=o.repetitions {
            for (start, sign) in [("min", -1.0), ("max", 1.0)] {
                for (c, (id, f)) in controllers.iter().enumerate() {
                    let t = truth.predict(*f)?;
                    let offset_mm = match offsets {
                        Some(OffsetTruth { mx_g_mm, model }) => {
                            let p = crate::mass::MassProperties {
                                ix_g_mm2: f[0],
                                iy_g_mm2: f[1],
                                my_g_mm: f[2],
                                mx_g_mm: mx_g_mm[c],
                                ..Default::default()
                            };
                            let felt = model.predict(&p)?.offset_mm;
                            Some(
                                felt * offset_bias * (o.trial_noise * offset_rng.normal()).exp()
                                    + DEFAULT_OFFSET_NOISE_MM * offset_rng.normal(),
                            )
                        }
                        None => None,
                    };
                    let size_mm = [t.length_mm, t.width_mm]
                        .iter()
                        .enumerate()
                        .map(|(k, v)| {
                            let noisy = v
                                * bias[k]
                                * (1.0 + sign * o.start_effect)
                                * (o.trial_noise * rng.normal()).exp();
                            noisy.clamp(RESPONSE_RANGE_MM.0, RESPONSE_RANGE_MM.1)
                        })
                        .collect::<Vec<_>>();
                    rows.push(Row {
                        participant: format!("S{:02}", p + 1),
                        controller: id.clone(),
                        start,
                        repetition,
                        size_mm: [size_mm[0], size_mm[1]],
                        offset_mm,
                    });
                }
            }
        }
    }
    Ok(rows)
}

/// Writes rows as `responses.csv`, every row labelled synthetic.
pub fn write_csv(
    rows: &[Row],
    o: &SyntheticOptions,
    truth_name: &str,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    let offsets = rows.iter().any(|r| r.offset_mm.is_some());
    writeln!(
        w,
        "participant,controller,start,repetition,length_mm,width_mm,{}source",
        if offsets { "offset_mm," } else { "" }
    )?;
    for r in rows {
        let offset = match (offsets, r.offset_mm) {
            (true, Some(v)) => format!("{v:.1},"),
            (true, None) => "0.0,".to_string(),
            (false, _) => String::new(),
        };
        writeln!(
            w,
            "{},{},{},{},{:.1},{:.1},{offset}synthetic seed={} truth={}",
            r.participant,
            r.controller,
            r.start,
            r.repetition,
            r.size_mm[0],
            r.size_mm[1],
            o.seed,
            truth_name
        )?;
    }
    Ok(())
}
