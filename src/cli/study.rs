//! `heft study`: a study folder made from a kit or from designs
//! ([`heft::study::folder`]), simulated ([`heft::study::simulate`]) and
//! reported ([`heft::study::report`]). The flags in, the files and the
//! text out; `heft serve --study DIR` runs it with people.

use clap::{Args, Subcommand};
use heft::study::folder::{new_calibration, new_user_study};
use heft::study::options::{self, StudyOptions};
use heft::study::simulate::{self, SimulationOptions};
use heft::study::{record, report, Study, StudyKind};
use std::path::PathBuf;

/// Arguments of `heft study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: StudyCommand,
}

/// `heft study` subcommands.
#[derive(Debug, Subcommand)]
pub enum StudyCommand {
    /// Make a study folder: a calibration from a kit, or a user study from designs.
    New(NewArgs),
    /// Run a study's plan with simulated participants (not people): what a fit would recover, the Table 3 it would give.
    Simulate(SimulateArgs),
    /// Report a study's data: a user study's confusion matrix (Table 3), a calibration's progress.
    Report(ReportArgs),
}

/// Arguments of `heft study new`.
#[derive(Debug, Args)]
pub struct NewArgs {
    /// The study folder to make.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A kit folder (`heft kit --out`): a calibration of its sample controllers.
    #[arg(long, value_name = "DIR", conflicts_with = "designs")]
    pub kit: Option<PathBuf>,
    /// Design folders (`heft design --out`), 2 or more: a user study of their test controllers, numbered T1… in this order.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    pub designs: Vec<PathBuf>,
    /// Time of one trial, s.
    #[arg(long, default_value_t = options::DEFAULT_TRIAL_TIME_S, allow_negative_numbers = true)]
    pub trial_time: f64,
    /// Repetitions of each sample and initial size (calibration).
    #[arg(long, default_value_t = options::DEFAULT_REPETITIONS)]
    pub repetitions: usize,
    /// Repetitions of each shape (user study).
    #[arg(long, default_value_t = options::DEFAULT_CHOICE_REPETITIONS)]
    pub choice_repetitions: usize,
    /// Trials between breaks (0: none).
    #[arg(long, default_value_t = options::DEFAULT_BREAK_EVERY)]
    pub break_every: usize,
    /// Length of a break, s.
    #[arg(long, default_value_t = options::DEFAULT_BREAK_S, allow_negative_numbers = true)]
    pub break_time: f64,
    /// No reference controller at the start and after breaks.
    #[arg(long)]
    pub no_reference: bool,
    /// Seed of the participants' trial orders.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Arguments of `heft study simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The study folder.
    pub study: PathBuf,
    /// Simulated participants.
    #[arg(long, default_value_t = simulate::DEFAULT_PARTICIPANTS)]
    pub participants: usize,
    /// Seed of the simulated participants.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The truth the participants perceive through: a built-in model name or a model file.
    #[arg(long, value_name = "MODEL")]
    pub model: Option<PathBuf>,
    /// Write the simulated data file (labelled synthetic) and each trial's goal (goals.csv) into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Arguments of `heft study report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The study folder.
    pub study: PathBuf,
    /// Folder for the report's files (default: STUDY/report).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

fn study_options(a: &NewArgs) -> heft::Result<StudyOptions> {
    let o = StudyOptions {
        trial_time_s: a.trial_time,
        repetitions: a.repetitions,
        choice_repetitions: a.choice_repetitions,
        break_every: a.break_every,
        break_s: a.break_time,
        reference: !a.no_reference,
        seed: a.seed,
        ..StudyOptions::default()
    };
    o.validate().map_err(|e| match e {
        heft::Error::InvalidInput { field, message } => {
            let flag = match field.name() {
                "options.trial_time_s" => "--trial-time",
                "options.repetitions" => "--repetitions",
                "options.choice_repetitions" => "--choice-repetitions",
                "options.break_every" => "--break-every",
                "options.break_s" => "--break-time",
                other => return heft::Error::invalid(other, message),
            };
            heft::Error::invalid(flag, message)
        }
        e => e,
    })?;
    Ok(o)
}

/// Runs `heft study`.
pub fn run(args: &StudyArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    match &args.command {
        StudyCommand::New(a) => new(a, out),
        StudyCommand::Simulate(a) => simulate_study(a, out),
        StudyCommand::Report(a) => report_study(a, out),
    }
}

/// `heft study new`.
fn new(a: &NewArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let o = study_options(a)?;
    let file = match (&a.kit, a.designs.is_empty()) {
        (Some(kit), true) => new_calibration(kit, o)?,
        (None, false) => new_user_study(&a.designs, o)?,
        _ => {
            return Err(heft::Error::invalid(
                "--kit",
                "give --kit DIR (a calibration) or --designs DIR... (a user study)",
            )
            .into())
        }
    };
    let written = heft::study::protocol::create(&a.out, &file)?;
    let study = Study {
        dir: a.out.clone(),
        file,
    };
    let trials = study.trials_per_participant();
    writeln!(
        out,
        "{} study of {} {} ({trials} trials per participant) in {}",
        match study.file.kind {
            StudyKind::Calibration => "calibration",
            StudyKind::UserStudy => "user",
        },
        study.items(),
        match study.file.kind {
            StudyKind::Calibration => "sample controllers",
            StudyKind::UserStudy => "test controllers",
        },
        a.out.display()
    )?;
    for p in written {
        writeln!(out, "  wrote {}", p.display())?;
    }
    writeln!(out, "run it: heft serve --study {}", a.out.display())?;
    Ok(())
}

/// `heft study simulate`.
fn simulate_study(a: &SimulateArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let study = Study::open(&a.study)?;
    let truth = match &a.model {
        Some(m) => heft::perception::Model::resolve(m)?.0,
        None => heft::perception::Model::default_model(),
    };
    let s = SimulationOptions {
        participants: a.participants,
        seed: a.seed,
        ..SimulationOptions::default()
    };
    let sim = simulate::simulate(&study, &truth, &s)?;
    write!(out, "{}", simulate::render(&study, &truth, &s, &sim)?)?;
    if let Some(dir) = &a.out {
        let mut goals =
            String::from("participant,trial,goal_length_mm,goal_width_mm,goal_offset_mm\n");
        for g in &sim.goals {
            goals.push_str(&format!(
                "{},{},{:.2},{:.2},{}\n",
                g.participant,
                g.trial,
                g.size_mm[0],
                g.size_mm[1],
                g.offset_mm.map_or(String::new(), |v| format!("{v:.2}"))
            ));
        }
        let data = record::data_csv(&study, &sim.answers);
        let written = heft::io::write_all(
            dir,
            &[
                (record::data_file(&study), data.into_bytes()),
                ("goals.csv", goals.into_bytes()),
            ],
        )?;
        for p in written {
            writeln!(out, "wrote {}", p.display())?;
        }
    }
    Ok(())
}

/// `heft study report`.
fn report_study(a: &ReportArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let study = Study::open(&a.study)?;
    let lines = record::read(&study.dir)?;
    let answers = record::replay(&lines);
    let dir = a.out.clone().unwrap_or_else(|| study.dir.join("report"));
    match study.file.kind {
        StudyKind::UserStudy => {
            let c = report::confusion(&study, &answers);
            let text = report::render(&c);
            write!(out, "{text}")?;
            let written = heft::io::write_all(
                &dir,
                &[
                    ("confusion.csv", report::confusion_csv(&c).into_bytes()),
                    ("confusion.svg", report::heat_map_svg(&c).into_bytes()),
                    ("report.txt", text.into_bytes()),
                    (
                        "confusion.json",
                        serde_json::to_string_pretty(&c)?.into_bytes(),
                    ),
                ],
            )?;
            for p in written {
                writeln!(out, "wrote {}", p.display())?;
            }
        }
        StudyKind::Calibration => {
            let n = study.trials_per_participant();
            writeln!(out, "calibration: {} participants", answers.len())?;
            for (p, m) in &answers {
                let ok = m
                    .values()
                    .filter(|x| x.status == record::Status::Ok)
                    .count();
                writeln!(
                    out,
                    "  {p}: {} of {n} trials answered, {ok} in time",
                    m.len()
                )?;
            }
            writeln!(
                out,
                "fit: heft fit {} --compare",
                study.dir.join("responses.csv").display()
            )?;
        }
    }
    Ok(())
}
