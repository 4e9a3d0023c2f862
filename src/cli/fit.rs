//! `heft fit`: fits a shape perception model to perceptual data, or
//! compares every family by leave-one-controller-out cross-validation (the
//! paper's Table 1).

use clap::Args;
use heft::perception::data::load_responses;
use heft::perception::fit::{cross_validate, fit_model_file, fitter, FITTERS};
use std::path::PathBuf;

/// Arguments of `heft fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// responses.csv: one row per trial.
    pub responses: PathBuf,
    /// controllers.csv to join features from (default: beside responses.csv).
    #[arg(long, value_name = "FILE")]
    pub controllers: Option<PathBuf>,
    /// Family: linear, quadratic, power or gpr.
    #[arg(long, default_value = "linear")]
    pub family: String,
    /// Where to write the model JSON (default: print it).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// The model's name.
    #[arg(long)]
    pub name: Option<String>,
    /// Compare every family by leave-one-controller-out cross-validation.
    #[arg(long)]
    pub compare: bool,
    /// With --compare: print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `heft fit`.
pub fn run(args: &FitArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let data = load_responses(&args.responses, args.controllers.as_deref())?;
    let label = if data.synthetic {
        " (SYNTHETIC data)"
    } else {
        ""
    };
    if data.excluded > 0 {
        eprintln!(
            "note: {} trials of {} left out: their status is timed_out or skipped",
            data.excluded,
            args.responses.display()
        );
    }
    if args.compare {
        return compare(&data, label, args.json, out);
    }
    let f = fitter(&args.family)?;
    let name = args
        .name
        .clone()
        .unwrap_or_else(|| format!("{}-fit", f.name));
    let model = fit_model_file(f, &data, &name)?;
    let text = serde_json::to_string_pretty(&model)? + "\n";
    let cv = &model.provenance["cross_validation"];
    let offset = model.offset.as_ref().map(|o| &o.provenance);
    if let Some(why) = offset.and_then(|o| o["fallback"].as_str()) {
        eprintln!("note: the offset output is the prior's, scaled: {why}");
    }
    match &args.out {
        Some(p) => {
            heft::io::write_atomic(p, |w| w.write_all(text.as_bytes()))?;
            writeln!(
                out,
                "heft fit: {} on {} trials{label}; leave-one-controller-out RMSE L {:.1} mm, W {:.1} mm",
                f.name, data.trials.len(), cv["loo_rmse_length_mm"].as_f64().unwrap_or(f64::NAN), cv["loo_rmse_width_mm"].as_f64().unwrap_or(f64::NAN)
            )?;
            if let Some(o) = offset {
                writeln!(
                    out,
                    "  offset     {} law, leave-one-controller-out RMSE {:.1} mm ({} controllers off the axis)",
                    o["method"].as_str().unwrap_or("?"),
                    o["loo_rmse_offset_mm"].as_f64().unwrap_or(f64::NAN),
                    o["controllers_off_axis"]
                )?;
            }
            writeln!(out, "  wrote      {}", p.display())?;
        }
        None => write!(out, "{text}")?,
    }
    Ok(())
}

/// `heft fit --compare`: every family's leave-one-controller-out errors.
fn compare(
    data: &heft::perception::data::Dataset,
    label: &str,
    json: bool,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for f in FITTERS {
        match cross_validate(f, data) {
            Ok(cv) => rows.push(cv),
            Err(e) if e.is_user_error() => notes.push(format!("{}: {e}", f.name)),
            Err(e) => return Err(e.into()),
        }
    }
    if rows.is_empty() {
        return Err(heft::Error::invalid(
            "--compare",
            format!(
                "no family can be cross-validated on {} controller(s), leaving one out at a time: {}",
                data.controllers().len(),
                notes.join("; ")
            ),
        )
        .into());
    }
    if json {
        let v = serde_json::json!({"families": rows, "skipped": notes, "synthetic": data.synthetic, "trials": data.trials.len(),
            "participants": data.participants(), "controllers": data.controllers().len()});
        writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
        return Ok(());
    }
    writeln!(out, "Prediction errors, leave-one-controller-out ({} trials, {} participants, {} controllers){label}", data.trials.len(), data.participants(), data.controllers().len())?;
    write!(out, "{:<22}", "")?;
    for r in &rows {
        write!(out, "{:>12}", r.family)?;
    }
    writeln!(out)?;
    for (name, get) in [
        (
            "RMSE in L [mm]",
            (|r: &heft::perception::fit::CvErrors| r.loo_rmse_length_mm)
                as fn(&heft::perception::fit::CvErrors) -> f64,
        ),
        ("RMSE in W [mm]", |r| r.loo_rmse_width_mm),
        ("MAE in L [mm]", |r| r.loo_mae_length_mm),
        ("MAE in W [mm]", |r| r.loo_mae_width_mm),
    ] {
        write!(out, "{name:<22}")?;
        for r in &rows {
            write!(out, "{:>12.1}", get(r))?;
        }
        writeln!(out)?;
    }
    if rows.iter().any(|r| r.loo_rmse_offset_mm.is_some()) {
        write!(out, "{:<22}", "RMSE in offset [mm]")?;
        for r in &rows {
            write!(out, "{:>12.1}", r.loo_rmse_offset_mm.unwrap_or(f64::NAN))?;
        }
        writeln!(out)?;
        write!(out, "{:<22}", "  offset's law")?;
        for r in &rows {
            write!(out, "{:>12}", r.offset_method.unwrap_or("-"))?;
        }
        writeln!(out)?;
    }
    for n in notes {
        writeln!(out, "skipped {n}")?;
    }
    Ok(())
}
