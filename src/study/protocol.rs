//! The texts of a new study folder: `protocol.md` (the protocol heft runs,
//! with its numbers and their source in Fujinawa et al. 2017, Sec. 4.1.3
//! and 6.2.3, and the set-up step by step), `consent.md` (a consent
//! template for the lab to adapt) and an empty data file.

use super::folder::{Study, StudyFile, StudyKind, STUDY_FILE};
use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `protocol.md` of a study.
pub fn protocol(f: &StudyFile) -> String {
    let o = &f.options;
    let mut s = String::new();
    let _ = writeln!(s, "# Protocol\n");
    match f.kind {
        StudyKind::Calibration => {
            let n = f.samples.len();
            let trials = n * 2 * o.repetitions;
            let _ = writeln!(s, "The perception experiment of Fujinawa et al. 2017, Sec. 4.1.3, as `heft serve --study` runs it.\n");
            let _ = writeln!(s, "- {n} sample controllers ({}), each with both initial sizes of the evaluation model ({:.0} x {:.0} mm and {:.0} x {:.0} mm) and {} repetitions: {trials} trials per participant, in a random order drawn from the study's seed ({}) and the participant's id.", f.samples.iter().map(|x| x.id.as_str()).collect::<Vec<_>>().join(", "), o.size_range_mm[0], o.size_range_mm[0], o.size_range_mm[1], o.size_range_mm[1], o.repetitions, o.seed);
            let _ = writeln!(s, "- The evaluation model: a magenta plate {} mm thick on the virtual handle's tip; its length (from the handle's centre to its far edge) and width each within {:.0} to {:.0} mm.", o.plate_thickness_mm, o.size_range_mm[0], o.size_range_mm[1]);
            let _ = writeln!(s, "- The participant resizes it with the thumbstick of the controller in the non-dominant hand (up/down: length, left/right: width; the grip held: fine, {} x the rate) and confirms with its trigger.", o.fine_factor);
        }
        StudyKind::UserStudy => {
            let n = f.designs.len();
            let _ = writeln!(s, "The user study of Fujinawa et al. 2017, Sec. 6.2.3, as `heft serve --study` runs it.\n");
            let _ = writeln!(s, "- {n} test controllers:");
            for d in &f.designs {
                let _ = writeln!(s, "  - {}: designed for {:.0} x {:.0} mm (predicted {:.0} x {:.0} mm), {:.1} g, from {}", d.id, d.target_mm[0], d.target_mm[1], d.predicted_mm[0], d.predicted_mm[1], d.mass_g, d.folder);
            }
            let _ = writeln!(s, "- Each shape shown {} times: {} trials per participant, in a random order drawn from the study's seed ({}) and the participant's id.", o.choice_repetitions, n * o.choice_repetitions, o.seed);
            let _ = writeln!(s, "- The shape is shown on the controller in hand. The participant picks up the test controllers in any order, wielding each in various directions, and picks the one that matches best: the controller's number with the thumbstick (left/right), confirmed with the trigger.");
            let _ = writeln!(s, "- Arrange the test controllers on the table in a random order so the participant cannot tell them apart by place (Sec. 6.2.3).");
        }
    }
    let _ = writeln!(s, "- Each trial is limited to {} s (a countdown is shown); an answer after it is recorded as timed out, with the size or pick at that moment.", o.trial_time_s);
    if o.break_every > 0 {
        let _ = writeln!(
            s,
            "- A break of {} s every {} trials.",
            o.break_s, o.break_every
        );
    }
    if o.reference {
        let _ = writeln!(s, "- At the start and after each break the participant wields the reference controller, a plain plate of {:.0} x {:.0} mm with the same handle, whose real shape is what they see.", f.reference_mm[0], f.reference_mm[1]);
    }
    let _ = writeln!(s, "\n## Set-up\n");
    for step in [
        "Cut the controllers (and the reference plate); wrap each handle in the same tape so the material cannot be felt.",
        "Fasten one tracked controller of the headset to the handle of the controller being wielded (a strap or hook-and-loop tape around the handle, the tracked controller's grip along the handle). Measure once per mount where the handle's centre is in the tracked controller's grip frame (x right, y up, z toward the wrist, mm) and write it into study.json's options.mount_offset_mm.",
        "Start the server: `heft serve --study STUDY`. It prints the console's and the headset page's addresses.",
        "Open the console on a laptop; start the participant there (an id such as P01).",
        "On the headset open the headset page: through a USB port forward (`adb reverse tcp:8717 tcp:8717`, then http://localhost:8717/study in the headset's browser) or over the network (see the README: the page needs a secure context).",
        "The participant sits, holds the other controller in the non-dominant hand, and presses Enter VR. The console shows which controller to hand over next, the trial, the time left and the answers as they arrive.",
    ] {
        let _ = writeln!(s, "1. {step}");
    }
    let _ = writeln!(s, "\n## Data\n\n`log.jsonl` is the record: every answer, skip, redo and end, appended and synced before the next trial shows. `{}` is derived from it after every answer.", match f.kind { StudyKind::Calibration => "responses.csv", StudyKind::UserStudy => "choices.csv" });
    if f.kind == StudyKind::Calibration {
        let _ = writeln!(s, "Fit a model with `heft fit STUDY/responses.csv --compare` (only answers with status ok are fitted; pilot rows are marked pilot in the mode column).");
    } else {
        let _ = writeln!(s, "`heft study report STUDY` writes the confusion matrix (Table 3 of the paper), the hit rates and the agreement against chance.");
    }
    s
}

/// `consent.md`: a template.
pub fn consent() -> String {
    "# Consent (template: adapt it to your institution's rules)\n\n\
     You are invited to take part in a study of how the weight distribution of a hand-held object is felt.\n\n\
     - You will wear a VR headset and wield light controllers (about 20 to 200 g) by their handle, then adjust or pick what you see until it matches what you feel.\n\
     - A session takes about an hour, with a break every few minutes. You may stop at any time without giving a reason.\n\
     - What is recorded: your answers, their timing and a participant id; not your name, image or voice.\n\
     - Tell the experimenter at once if you feel unwell in VR (dizziness, nausea); the session is paused.\n\n\
     Participant id: ______    Date: ______    Signature: ______\n"
        .to_string()
}

/// Writes a new study folder at `dir`: `study.json`, `protocol.md`,
/// `consent.md` and an empty data file. A folder that already holds a
/// `study.json` is refused (its data would be mixed).
pub fn create(dir: &Path, f: &StudyFile) -> Result<Vec<PathBuf>> {
    if dir.join(STUDY_FILE).exists() {
        return Err(Error::bad_file(
            dir,
            format!("already holds a study ({STUDY_FILE}); give a new folder"),
        ));
    }
    let study = Study {
        dir: dir.to_path_buf(),
        file: f.clone(),
    };
    let header = super::record::data_csv(&study, &Default::default());
    crate::io::write_all(
        dir,
        &[
            (STUDY_FILE, f.to_json()?.into_bytes()),
            ("protocol.md", protocol(f).into_bytes()),
            ("consent.md", consent().into_bytes()),
            (super::record::data_file(&study), header.into_bytes()),
        ],
    )
}
