//! The study: a folder made from a kit, the live runner through a whole
//! participant (claims, the trial clock, breaks, the console's actions, a
//! restart), the record's replay and its torn last line, the simulation,
//! the user study's report, and the study's routes of the server.

use crate::common::temp_dir;
use heft::study::folder::{new_calibration, HandleSize, StudyFile, TestDesign};
use heft::study::record::{self, Answer, Mode, Status};
use heft::study::runner::{Control, Response};
use heft::study::{report, simulate, Runner, Step, Study, StudyError, StudyKind, StudyOptions};
use std::path::Path;
use std::time::{Duration, Instant};

const CONTROLLERS: &str = "id,length_mm,width_mm,balls,mass_g,ix_g_mm2,iy_g_mm2,my_g_mm\n\
C01,306.8,285.9,4,116.4554,4.478374e6,8.644780e5,1.966422e4\n\
C02,297.9,89.7,10,94.7200,3.254473e6,5.707461e4,1.528811e4\n\
C03,260.2,133.1,4,65.3550,1.474749e6,9.182303e4,8.313037e3\n\
C04,244.8,209.4,5,88.5879,2.254120e6,3.584377e5,1.227632e4\n";

fn kit(name: &str) -> std::path::PathBuf {
    let dir = temp_dir(name);
    std::fs::write(dir.join("controllers.csv"), CONTROLLERS).unwrap();
    dir
}

fn study(name: &str, options: StudyOptions) -> Study {
    let k = kit(&format!("{name}-kit"));
    let file = new_calibration(&k, options).unwrap();
    let dir = temp_dir(name);
    let _ = std::fs::remove_dir_all(&dir);
    heft::study::protocol::create(&dir, &file).unwrap();
    Study::open(&dir).unwrap()
}

fn trial(step: &Step) -> &heft::study::runner::TrialStep {
    match step {
        Step::Trial(t) => t,
        other => panic!("expected a trial, got {other:?}"),
    }
}

fn size(l: f64, w: f64) -> Answer {
    Answer::Size {
        length_mm: l,
        width_mm: w,
        offset_mm: None,
    }
}

fn respond(r: &Runner, token: &str, t: usize, at: Instant) -> Result<Step, StudyError> {
    r.respond(
        token,
        &Response {
            trial: t,
            answer: size(200.0, 100.0),
            timed_out: false,
        },
        at,
    )
}

fn rows(dir: &Path) -> Vec<csv::StringRecord> {
    let mut rdr = csv::Reader::from_path(dir.join("responses.csv")).unwrap();
    rdr.records().map(|r| r.unwrap()).collect()
}

#[test]
fn a_study_folder_is_made_from_a_kit_and_never_overwritten() {
    let s = study("study-new", StudyOptions::default());
    assert_eq!(s.file.kind, StudyKind::Calibration);
    assert_eq!(s.items(), 4);
    assert_eq!(s.file.samples[1].mass_g, Some(94.72));
    assert_eq!(
        s.file.handle,
        HandleSize {
            width_mm: 30.0,
            length_mm: 100.0
        }
    );
    for f in ["study.json", "protocol.md", "consent.md", "responses.csv"] {
        assert!(s.dir.join(f).is_file(), "{f}");
    }
    let protocol = std::fs::read_to_string(s.dir.join("protocol.md")).unwrap();
    assert!(protocol.contains("16 trials per participant") && protocol.contains("Sec. 4.1.3"));
    // A second study into the same folder is refused: its data would mix.
    let e = heft::study::protocol::create(&s.dir, &s.file).unwrap_err();
    assert!(
        e.is_user_error() && e.to_string().contains("already holds a study"),
        "{e}"
    );
    // A folder that is no kit, a kit table without mass properties.
    let e = new_calibration(&temp_dir("study-no-kit"), StudyOptions::default()).unwrap_err();
    assert!(e.to_string().contains("has no controllers.csv"), "{e}");
    let bad = temp_dir("study-bad-kit");
    std::fs::write(bad.join("controllers.csv"), "id,mass_g\nC01,20\n").unwrap();
    let e = new_calibration(&bad, StudyOptions::default()).unwrap_err();
    assert!(
        e.is_user_error() && e.to_string().contains("ix_g_mm2"),
        "{e}"
    );
    // A folder that is not a study; a study.json of another format or a newer version.
    let e = Study::open(&temp_dir("study-not-one")).unwrap_err();
    assert!(e.to_string().contains("is not a study folder"), "{e}");
    let newer = temp_dir("study-newer");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s.dir.join("study.json")).unwrap()).unwrap();
    v["version"] = 99.into();
    std::fs::write(newer.join("study.json"), v.to_string()).unwrap();
    let e = Study::open(&newer).unwrap_err();
    assert!(e.to_string().contains("reads study versions 1 to 1"), "{e}");
    v["version"] = 1.into();
    v["options"]["trial_time_s"] = 0.into();
    std::fs::write(newer.join("study.json"), v.to_string()).unwrap();
    let e = Study::open(&newer).unwrap_err();
    assert!(e.to_string().contains("options.trial_time_s"), "{e}");
}

#[test]
fn a_study_folder_of_the_first_version_is_read_with_its_record() {
    // Written by heft 0.1.0: study.json version 1, record version 1.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/study/v1");
    let s = Study::open(&dir).unwrap();
    assert_eq!(s.items(), 4);
    let (_, lines) = record::Record::open(&dir).unwrap();
    let a = record::replay(&lines);
    assert_eq!(a["P01"].len(), 3);
    assert_eq!(a["P01"][&2].status, Status::TimedOut);
    assert!(!a["P01"].contains_key(&3), "trial 3 was redone");
    let csv = record::data_csv(&s, &a);
    assert_eq!(csv.lines().count(), 4, "{csv}");
}

#[test]
fn a_participant_is_led_through_the_protocol_and_each_trial_is_kept_once() {
    let o = StudyOptions {
        repetitions: 1,
        break_every: 3,
        break_s: 60.0,
        ..StudyOptions::default()
    };
    let s = study("study-run", o.clone());
    let dir = s.dir.clone();
    let r = Runner::open(s).unwrap();
    let t0 = Instant::now();
    let at = |s: f64| t0 + Duration::from_secs_f64(s);
    // No participant started: the page waits.
    assert_eq!(
        r.claim(None, Mode::Headset, at(0.0)).unwrap(),
        (None, Step::Waiting)
    );
    r.control(&Control::Start("P01".into()), at(0.0)).unwrap();
    let (token, step) = r.claim(None, Mode::Headset, at(0.0)).unwrap();
    let token = token.unwrap();
    assert!(matches!(step, Step::Reference { .. }), "{step:?}");
    // A second page is refused while the first asks; a reload with the token is not.
    let e = r.claim(None, Mode::Headset, at(1.0)).unwrap_err();
    assert!(
        matches!(e, StudyError::Conflict(ref m) if m.contains("taken")),
        "{e}"
    );
    let (again, _) = r.claim(Some(&token), Mode::Headset, at(1.0)).unwrap();
    assert_eq!(again.as_deref(), Some(token.as_str()));
    let step = r.reference_done(&token, at(2.0)).unwrap();
    let first = trial(&step).clone();
    assert_eq!((first.trial, first.of, first.remaining_s), (1, 8, 30.0));
    assert_eq!(
        first.initial_mm,
        Some(first.start.unwrap().size_mm(&o)),
        "{first:?}"
    );
    // The clock is the server's: 10 s later 20 s are left.
    assert_eq!(trial(&r.step(&token, at(12.0)).unwrap()).remaining_s, 20.0);
    // Not the current trial; an answer out of the model's range.
    assert!(matches!(
        respond(&r, &token, 2, at(12.0)),
        Err(StudyError::Conflict(_))
    ));
    let bad = r.respond(
        &token,
        &Response {
            trial: 1,
            answer: size(10.0, 100.0),
            timed_out: false,
        },
        at(12.0),
    );
    assert!(
        matches!(bad, Err(StudyError::Other(ref e)) if e.to_string().contains("length_mm")),
        "{bad:?}"
    );
    let step = respond(&r, &token, 1, at(12.0)).unwrap();
    assert_eq!(trial(&step).trial, 2);
    // A retry of an answer already kept is not recorded twice.
    respond(&r, &token, 1, at(12.5)).unwrap();
    assert_eq!(rows(&dir).len(), 1);
    // Trial 2 answered after its 30 s and the grace: timed out.
    let step = respond(&r, &token, 2, at(12.5 + 31.5)).unwrap();
    assert_eq!(trial(&step).trial, 3);
    // The console pauses: the trial is voided and shown afresh on resume.
    r.control(&Control::Pause, at(50.0)).unwrap();
    assert!(matches!(
        r.step(&token, at(51.0)).unwrap(),
        Step::Paused { .. }
    ));
    r.control(&Control::Resume, at(70.0)).unwrap();
    let t3 = r.step(&token, at(70.0)).unwrap();
    assert_eq!(trial(&t3).remaining_s, 30.0);
    // The console skips trial 3: a break follows (every 3 trials).
    r.control(&Control::Skip, at(71.0)).unwrap();
    match r.step(&token, at(72.0)).unwrap() {
        // The break began when the skip's answer was given, at 71 s.
        Step::Break { remaining_s, .. } => assert_eq!(remaining_s, 59.0),
        other => panic!("{other:?}"),
    }
    // After the break, the reference again, then trial 4.
    assert!(matches!(
        r.step(&token, at(133.0)).unwrap(),
        Step::Reference { .. }
    ));
    let step = r.reference_done(&token, at(134.0)).unwrap();
    assert_eq!(trial(&step).trial, 4);
    // A redo voids the last answer (trial 3's skip): it is shown next.
    let o2 = r.control(&Control::Redo(None), at(135.0)).unwrap();
    assert_eq!(trial(&o2.step).trial, 3);
    respond(&r, &token, 3, at(136.0)).unwrap();
    let got = rows(&dir);
    let status: Vec<(&str, &str)> = got.iter().map(|r| (&r[4], &r[11])).collect();
    assert_eq!(status, [("1", "ok"), ("2", "timed_out"), ("3", "ok")]);
    // Another page takes over once the first stops asking for 15 s.
    let (other, _) = r.claim(None, Mode::Pilot, at(160.0)).unwrap();
    assert!(matches!(
        r.step(&token, at(160.0)),
        Err(StudyError::Conflict(_))
    ));
    let other = other.unwrap();
    // A restart: the record replayed, the participant resumes at trial 4
    // after the reference; nothing is lost or repeated.
    drop(r);
    let r = Runner::open(Study::open(&dir).unwrap()).unwrap();
    r.control(&Control::Start("P01".into()), at(0.0)).unwrap();
    let (token, step) = r.claim(Some(&other), Mode::Headset, at(0.0)).unwrap();
    let token = token.unwrap();
    assert!(matches!(step, Step::Reference { .. }));
    let step = r.reference_done(&token, at(1.0)).unwrap();
    assert_eq!(trial(&step).trial, 4);
    let mut now = 2.0;
    let mut step = step;
    while let Step::Trial(t) = &step {
        step = respond(&r, &token, t.trial, at(now)).unwrap();
        now += 1.0;
        if let Step::Break { .. } = step {
            r.control(&Control::Resume, at(now)).unwrap();
            step = r.reference_done(&token, at(now)).unwrap();
        }
    }
    assert!(matches!(step, Step::Done { .. }), "{step:?}");
    let got = rows(&dir);
    let mut trials: Vec<usize> = got.iter().map(|r| r[4].parse().unwrap()).collect();
    trials.sort_unstable();
    assert_eq!(trials, (1..=8).collect::<Vec<_>>());
    let overview = r.overview(at(now));
    assert_eq!(overview.participants[0].answered, 8);
    assert_eq!(overview.participants[0].timed_out, 1);
    // The console ends the session: the page is told, its token released.
    r.control(&Control::End, at(now)).unwrap();
    assert!(matches!(
        r.step(&token, at(now)),
        Err(StudyError::Conflict(_))
    ));
    // heft's fit reads the data file as written: the timed-out trial left out.
    let d = heft::perception::data::load_responses(&dir.join("responses.csv"), None).unwrap();
    assert_eq!((d.trials.len(), d.excluded), (7, 1));
}

#[test]
fn a_record_cut_short_by_a_crash_is_cut_off_and_a_bad_line_is_named() {
    let s = study("study-torn", StudyOptions::default());
    let r = Runner::open(s.clone()).unwrap();
    r.control(&Control::Start("P01".into()), Instant::now())
        .unwrap();
    let (token, _) = r.claim(None, Mode::Pilot, Instant::now()).unwrap();
    let token = token.unwrap();
    r.reference_done(&token, Instant::now()).unwrap();
    respond(&r, &token, 1, Instant::now()).unwrap();
    drop(r);
    let log = s.dir.join("log.jsonl");
    let kept = std::fs::read_to_string(&log).unwrap();
    std::fs::write(
        &log,
        format!("{kept}{{\"v\":1,\"unix_ms\":5,\"event\":\"ans"),
    )
    .unwrap();
    // Read alone (a report): the torn line left out, the file untouched.
    assert_eq!(record::read(&s.dir).unwrap().len(), 1);
    assert!(std::fs::read_to_string(&log).unwrap().ends_with("\"ans"));
    assert!(record::read(&temp_dir("study-no-record"))
        .unwrap()
        .is_empty());
    assert!(!temp_dir("study-no-record").join("log.jsonl").exists());
    let (_, lines) = record::Record::open(&s.dir).unwrap();
    assert_eq!(lines.len(), 1);
    assert_eq!(
        std::fs::read_to_string(&log).unwrap(),
        kept,
        "the torn line is cut off"
    );
    std::fs::write(&log, format!("{kept}not json\n{kept}")).unwrap();
    let e = record::Record::open(&s.dir).unwrap_err();
    assert!(e.is_user_error() && e.to_string().contains("line 2"), "{e}");
}

#[test]
fn a_simulated_calibration_recovers_its_truth_and_a_simulated_user_study_its_table() {
    let s = study(
        "study-sim",
        StudyOptions {
            trial_time_s: 30.0,
            ..StudyOptions::default()
        },
    );
    let truth = heft::perception::Model::default_model();
    let o = simulate::SimulationOptions {
        participants: 12,
        ..simulate::SimulationOptions::default()
    };
    let sim = simulate::simulate(&s, &truth, &o).unwrap();
    assert_eq!(sim.timed_out, 0);
    assert!(
        sim.mean_time_s > 1.0 && sim.mean_time_s < 10.0,
        "{}",
        sim.mean_time_s
    );
    let r = simulate::recovery(&s, &sim.answers, &truth).unwrap();
    assert_eq!(r.trials, 12 * 16);
    assert!(
        r.rms_vs_truth_percent.iter().all(|v| *v < 10.0),
        "{:?}",
        r.rms_vs_truth_percent
    );
    // Without noise or bias, the fit is the truth to the adjustment's tolerance.
    let exact = simulate::SimulationOptions {
        participant_bias: 0.0,
        trial_noise: 0.0,
        start_effect: 0.0,
        tolerance: 0.002,
        ..o.clone()
    };
    let sim = simulate::simulate(&s, &truth, &exact).unwrap();
    let r = simulate::recovery(&s, &sim.answers, &truth).unwrap();
    assert!(
        r.rms_vs_truth_percent.iter().all(|v| *v < 0.5),
        "{:?}",
        r.rms_vs_truth_percent
    );
    // A user study of three test controllers perceived as designed: with
    // no noise every pick is the designed one.
    let mut file: StudyFile = s.file.clone();
    file.kind = StudyKind::UserStudy;
    file.samples.clear();
    for (k, f) in [
        [4.478374e6, 8.644780e5, 1.966422e4],
        [3.254473e6, 5.707461e4, 1.528811e4],
        [1.474749e6, 9.182303e4, 8.313037e3],
    ]
    .iter()
    .enumerate()
    {
        let p = truth.predict(*f).unwrap();
        file.designs.push(TestDesign {
            id: format!("T{}", k + 1),
            folder: format!("d{k}"),
            target_mm: [p.length_mm, p.width_mm],
            predicted_mm: [p.length_mm, p.width_mm],
            mass_g: 50.0,
            features: *f,
        });
    }
    file.validate().unwrap();
    let u = Study {
        dir: temp_dir("study-sim-user"),
        file,
    };
    let sim = simulate::simulate(&u, &truth, &exact).unwrap();
    let c = report::confusion(&u, &sim.answers);
    assert_eq!(c.trials, 12 * 3 * 4);
    assert_eq!(c.hits, c.trials);
    assert!((c.kappa - 1.0).abs() < 1e-12);
    assert!(c.p_chance < 1e-30);
    let svg = report::heat_map_svg(&c);
    assert_eq!(svg.matches("class=\"cell\"").count(), 9);
    // With the noise of people, the designed controller is still the most picked.
    let sim = simulate::simulate(&u, &truth, &o).unwrap();
    let c = report::confusion(&u, &sim.answers);
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                i == j || c.percent[i][i] > c.percent[i][j],
                "{}",
                report::render(&c)
            );
        }
    }
}

#[test]
fn the_study_routes_answer_and_refuse_in_the_apis_terms() {
    use heft::serve::api::{handle, Method, Request};
    use heft::serve::{ServeOptions, State};
    let call = |state: &State, method: Method, url: &str, body: &str| {
        let (path, query) = url.split_once('?').unwrap_or((url, ""));
        let r = handle(
            state,
            &Request {
                method,
                path,
                query,
                body: body.as_bytes(),
                content_type: Some("application/json"),
            },
        );
        let v: serde_json::Value = serde_json::from_slice(&r.body).unwrap_or_default();
        (r.status, v)
    };
    let without = State::new(ServeOptions::default());
    let (status, v) = call(&without, Method::Get, "/api/study", "");
    assert_eq!(status, 404);
    assert!(v["error"].as_str().unwrap().contains("no study"), "{v}");
    let mut state = State::new(ServeOptions::default());
    state.study = Some(Runner::open(study("study-api", StudyOptions::default())).unwrap());
    let (status, v) = call(&state, Method::Get, "/api/study", "");
    assert_eq!((status, v["kind"].as_str()), (200, Some("calibration")));
    let (status, v) = call(
        &state,
        Method::Post,
        "/api/study/claim",
        r#"{"mode":"headset"}"#,
    );
    assert_eq!(
        (status, &v["step"]["step"]),
        (200, &serde_json::json!("waiting"))
    );
    let (status, v) = call(
        &state,
        Method::Post,
        "/api/study/control",
        r#"{"action":"fly"}"#,
    );
    assert_eq!(status, 400, "{v}");
    let (status, _) = call(
        &state,
        Method::Post,
        "/api/study/control",
        r#"{"action":"start","participant":"P 1"}"#,
    );
    assert_eq!(status, 400);
    let (status, _) = call(
        &state,
        Method::Post,
        "/api/study/control",
        r#"{"action":"start","participant":"P01"}"#,
    );
    assert_eq!(status, 200);
    let (_, v) = call(
        &state,
        Method::Post,
        "/api/study/claim",
        r#"{"mode":"headset"}"#,
    );
    let token = v["token"].as_str().unwrap().to_string();
    let (status, v) = call(
        &state,
        Method::Post,
        "/api/study/claim",
        r#"{"mode":"headset"}"#,
    );
    assert_eq!(status, 409, "{v}");
    let (status, _) = call(&state, Method::Post, "/api/study/claim", r#"{"mode":"vr"}"#);
    assert_eq!(status, 400);
    let (status, _) = call(
        &state,
        Method::Get,
        &format!("/api/study/step?token={token}"),
        "",
    );
    assert_eq!(status, 200);
    let (status, _) = call(&state, Method::Get, "/api/study/step", "");
    assert_eq!(status, 400);
    let body = format!(r#"{{"token":"{token}"}}"#);
    let (_, v) = call(&state, Method::Post, "/api/study/reference", &body);
    let t = v["step"]["trial"].as_u64().unwrap();
    let body = format!(r#"{{"token":"{token}","trial":{t},"chosen":"T1"}}"#);
    let (status, v) = call(&state, Method::Post, "/api/study/respond", &body);
    assert_eq!(status, 400, "a calibration is answered with sizes: {v}");
    let body = format!(r#"{{"token":"{token}","trial":{t},"length_mm":300,"width_mm":150}}"#);
    let (status, v) = call(&state, Method::Post, "/api/study/respond", &body);
    assert_eq!((status, v["step"]["trial"].is_u64()), (200, true), "{v}");
    let (_, v) = call(&state, Method::Get, "/api/study/overview", "");
    assert_eq!(v["participants"][0]["answered"], 1);
    assert_eq!(v["recent"][0]["status"], "ok");
}

#[test]
fn a_status_other_than_ok_timed_out_or_skipped_is_named() {
    let dir = kit("study-status");
    let head = "participant,controller,length_mm,width_mm,status\n";
    std::fs::write(
        dir.join("responses.csv"),
        format!("{head}P1,C01,300,150,ok\nP1,C02,310,120,skipped\nP1,C03,280,130,timed_out\n"),
    )
    .unwrap();
    let d = heft::perception::data::load_responses(&dir.join("responses.csv"), None).unwrap();
    assert_eq!((d.trials.len(), d.excluded), (1, 2));
    std::fs::write(
        dir.join("responses.csv"),
        format!("{head}P1,C01,300,150,late\n"),
    )
    .unwrap();
    let e = heft::perception::data::load_responses(&dir.join("responses.csv"), None).unwrap_err();
    assert!(
        e.to_string().contains("line 2, column status: 'late'"),
        "{e}"
    );
    std::fs::write(
        dir.join("responses.csv"),
        format!("{head}P1,C01,300,150,skipped\n"),
    )
    .unwrap();
    let e = heft::perception::data::load_responses(&dir.join("responses.csv"), None).unwrap_err();
    assert!(
        e.to_string()
            .contains("no trials with status ok (1 timed out or skipped)"),
        "{e}"
    );
}

#[test]
fn the_servers_certificate_is_made_once_and_kept_until_a_name_is_new() {
    use heft::serve::tls::{fingerprint, Identity};
    let dir = temp_dir("study-tls").join("tls");
    let a = Identity::load_or_create(&dir, &[]).unwrap();
    assert_eq!(a.fingerprint_sha256, fingerprint(&a.cert_der));
    assert_eq!(a.fingerprint_sha256.len(), 32 * 3 - 1);
    assert!(a.names.contains(&"localhost".to_string()));
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&dir).unwrap().permissions().mode();
        assert_eq!(
            mode & 0o077,
            0,
            "the key's folder is its user's only: {mode:o}"
        );
    }
    let b = Identity::load_or_create(&dir, &["127.0.0.1".into()]).unwrap();
    assert_eq!(
        a.fingerprint_sha256, b.fingerprint_sha256,
        "kept: the headset's exception holds"
    );
    b.server_config().unwrap();
    let c = Identity::load_or_create(&dir, &["heft.lan".into()]).unwrap();
    assert_ne!(
        a.fingerprint_sha256, c.fingerprint_sha256,
        "a new name needs a new certificate"
    );
    assert!(c.names.contains(&"heft.lan".to_string()));
    // A damaged key is replaced, not served.
    std::fs::write(dir.join(heft::serve::tls::KEY_FILE), b"not a key").unwrap();
    let d = Identity::load_or_create(&dir, &["heft.lan".into()]).unwrap();
    assert_ne!(c.fingerprint_sha256, d.fingerprint_sha256);
    d.server_config().unwrap();
}

#[test]
fn a_sample_off_the_axis_is_answered_with_its_felt_offset_and_fitted() {
    let dir = temp_dir("study-asym-kit");
    std::fs::write(
        dir.join("controllers.csv"),
        "id,mass_g,ix_g_mm2,iy_g_mm2,my_g_mm,mx_g_mm\n\
C01,116.4,4.478374e6,8.644780e5,1.966422e4,0\n\
C02,94.7,3.254473e6,5.707461e4,1.528811e4,1.1e3\n\
C03,65.4,1.474749e6,9.182303e4,8.313037e3,2.4e3\n\
C04,88.6,2.254120e6,3.584377e5,1.227632e4,-8.0e2\n",
    )
    .unwrap();
    let o = StudyOptions {
        repetitions: 1,
        break_every: 0,
        reference: false,
        ..StudyOptions::default()
    };
    let file = new_calibration(&dir, o).unwrap();
    assert!(!file.samples[0].is_off_axis() && file.samples[1].is_off_axis());
    let sdir = temp_dir("study-asym");
    let _ = std::fs::remove_dir_all(&sdir);
    heft::study::protocol::create(&sdir, &file).unwrap();
    let s = Study::open(&sdir).unwrap();
    let r = Runner::open(s.clone()).unwrap();
    let t0 = Instant::now();
    r.control(&Control::Start("P01".into()), t0).unwrap();
    let (token, mut step) = r.claim(None, Mode::Headset, t0).unwrap();
    let token = token.unwrap();
    let mut offsets = 0;
    while let Step::Trial(t) = &step {
        let answer = |offset_mm| Response {
            trial: t.trial,
            answer: Answer::Size {
                length_mm: 300.0,
                width_mm: 120.0,
                offset_mm,
            },
            timed_out: false,
        };
        let (wrong, right) = if t.ask_offset {
            offsets += 1;
            (None, Some(12.5))
        } else {
            (Some(3.0), None)
        };
        let e = r.respond(&token, &answer(wrong), t0).unwrap_err();
        assert!(e.to_string().contains("offset_mm"), "{e}");
        step = r.respond(&token, &answer(right), t0).unwrap();
    }
    assert_eq!(offsets, 6, "3 samples off the axis × 2 initial sizes");
    let d = heft::perception::data::load_responses(&sdir.join("responses.csv"), None).unwrap();
    let felt: Vec<f64> = d
        .trials
        .iter()
        .map(|t| t.offset.unwrap().offset_mm)
        .collect();
    assert_eq!(felt.iter().filter(|v| **v == 12.5).count(), 6);
    assert_eq!(felt.iter().filter(|v| **v == 0.0).count(), 2);
    // Simulated participants feel the truth's offsets; a fit recovers its scale.
    let truth = heft::perception::Model::default_model();
    let sim = simulate::simulate(
        &s,
        &truth,
        &simulate::SimulationOptions {
            participants: 20,
            ..simulate::SimulationOptions::default()
        },
    )
    .unwrap();
    assert!(sim.goals.iter().filter(|g| g.offset_mm.is_some()).count() == 20 * 6);
    let r = simulate::recovery(&s, &sim.answers, &truth).unwrap();
    let k = r.offset_scale_vs_truth.unwrap();
    assert!(
        (k - 1.0).abs() < 0.1,
        "the fitted offset scale is {k:.3} x the truth's"
    );
}

#[test]
fn a_data_file_that_cannot_be_rewritten_keeps_the_answer_and_tells_the_console() {
    let s = study("study-data-file", StudyOptions::default());
    let dir = s.dir.clone();
    let r = Runner::open(s).unwrap();
    let t0 = Instant::now();
    r.control(&Control::Start("P01".into()), t0).unwrap();
    let (token, _) = r.claim(None, Mode::Headset, t0).unwrap();
    let token = token.unwrap();
    let step = r.reference_done(&token, t0).unwrap();
    // responses.csv replaced by a folder: it cannot be renamed over.
    std::fs::remove_file(dir.join("responses.csv")).unwrap();
    std::fs::create_dir(dir.join("responses.csv")).unwrap();
    let step = respond(&r, &token, trial(&step).trial, t0).unwrap();
    let o = r.overview(t0);
    assert_eq!(
        o.participants[0].answered, 1,
        "the answer is kept in the record"
    );
    let why = o.data_file_error.unwrap();
    assert!(
        why.contains("log.jsonl") && why.contains("responses.csv"),
        "{why}"
    );
    // Once it can be written again, the next answer brings it up to date.
    std::fs::remove_dir(dir.join("responses.csv")).unwrap();
    respond(&r, &token, trial(&step).trial, t0).unwrap();
    assert_eq!(r.overview(t0).data_file_error, None);
    assert_eq!(rows(&dir).len(), 2);
}
