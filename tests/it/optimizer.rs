//! The optimizer against targets known to be reachable: the perceived size of
//! a random fabricable design of the outline. The pipeline must land within
//! 1 mm of it in both length and width, with either model family.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cast_possible_truncation
)] // tests fail loudly

use heft::design::cells::CellStates;
use heft::design::grid::{Grid, GridOptions};
use heft::design::space::{CarvingSpace, DesignSpace};
use heft::design::{run, DesignOptions, DesignRequest};
use heft::geometry::AreaMoments;
use heft::mass::MassProperties;
use heft::material::Catalog;
use heft::outline::{Outline, ShapeSize};
use heft::perception::linear::{Linear, LinearOutput};
use heft::perception::{prior, FeatureUnits, Model, ModelFile, PerceptionModel, MODEL_FORMAT};
use nalgebra::{DMatrix, DVector};
use std::path::Path;

/// xorshift64*: a tiny deterministic generator for test designs.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Mass properties of a random fabricable design of `outline` under `max_mass_g`.
fn random_design(
    outline: &Outline,
    seed: u64,
    balls_wanted: usize,
    max_mass_g: f64,
) -> MassProperties {
    let cat = Catalog::builtin();
    let (mat, lead) = (
        cat.material("mdf-5.5").unwrap(),
        cat.weight("lead-9").unwrap(),
    );
    let grid = Grid::build(outline, GridOptions::default()).unwrap();
    let states = CellStates::new(&grid, mat, lead, 0.81);
    let mut rng = Rng(seed);
    let plate = MassProperties::plate(&AreaMoments::of_ring(&outline.ring), mat);
    let n = grid.pairs.len();
    let mut balls = vec![false; n];
    for _ in 0..balls_wanted {
        balls[(rng.next() * n as f64) as usize % n] = true;
    }
    let mut p = plate;
    for (k, pair) in grid.pairs.iter().enumerate() {
        if balls[k] {
            p = p + CellStates::sum(&states.ball_in_socket, pair);
        } else {
            // Mostly carved near the maximum, some solid, some in between.
            let r = rng.next();
            let beta = if r < 0.05 {
                0.0
            } else if r < 0.15 {
                0.04 + 0.77 * rng.next()
            } else {
                0.81
            };
            for &i in pair {
                p = p - MassProperties::plate(
                    &AreaMoments::square(grid.centers[i], 10.0 * f64::sqrt(beta)),
                    mat,
                );
            }
        }
    }
    assert!(
        p.mass_g <= max_mass_g,
        "test design too heavy: {} g",
        p.mass_g
    );
    p
}

fn design_for(outline: &Outline, model: &Model, target: ShapeSize) -> heft::document::Design {
    let cat = Catalog::builtin();
    let req = DesignRequest {
        target,
        target_offset_mm: None,
        outline,
        material: cat.material("mdf-5.5").unwrap(),
        weight: cat.weight("lead-9").unwrap(),
        model,
        options: DesignOptions::default(),
        carve_caps: None,
    };
    heft::assemble::assemble(&req, "test".into(), None, &run(&req).unwrap()).unwrap()
}

fn assert_reaches(outline: &Outline, model: &Model, truth: MassProperties) {
    let f = model.predict(truth.features()).unwrap();
    let target = ShapeSize {
        length_mm: f.length_mm,
        width_mm: f.width_mm,
    };
    let d = design_for(outline, model, target);
    let (dl, dw) = (
        d.result.predicted.length_mm - target.length_mm,
        d.result.predicted.width_mm - target.width_mm,
    );
    assert!(
        dl.abs() <= 1.0 && dw.abs() <= 1.0,
        "target {target:?}: predicted {:?} (off {dl:+.3}, {dw:+.3} mm)",
        d.result.predicted
    );
    assert!(d.is_reachable());
    assert!(d.mass_properties.mass_g <= 150.0 + 1e-6);
    // The mass term picks a design no heavier than the known one, give or
    // take what a millimetre of error is worth (w_m = 0.02 /g).
    assert!(
        d.mass_properties.mass_g <= truth.mass_g + 5.0,
        "{} g vs known {} g",
        d.mass_properties.mass_g,
        truth.mass_g
    );
    // The target lies within the reported ranges.
    assert!(
        d.result.reachable.as_ref().unwrap().length_mm[0] - 1.0 <= target.length_mm
            && target.length_mm <= d.result.reachable.as_ref().unwrap().length_mm[1] + 1.0
    );
    assert!(
        d.result.reachable.as_ref().unwrap().width_mm[0] - 1.0 <= target.width_mm
            && target.width_mm <= d.result.reachable.as_ref().unwrap().width_mm[1] + 1.0
    );
}

#[test]
fn prior_model_reaches_known_reachable_targets_within_1_mm() {
    let frame = Outline::resolve("paper-frame", None).unwrap();
    let model = Model::true_size_prior();
    for (seed, balls) in [(1u64, 3usize), (7, 6), (42, 1)] {
        assert_reaches(&frame, &model, random_design(&frame, seed, balls, 150.0));
    }
    let sample = Outline::resolve("paper-sample", None).unwrap();
    assert_reaches(&sample, &model, random_design(&sample, 5, 4, 150.0));
}

/// A linear model fitted by least squares to the prior's reference plates.
fn linear_model() -> Model {
    let s = prior::samples().unwrap();
    let x = DMatrix::from_fn(s.len(), 4, |i, j| {
        if j == 0 {
            1.0
        } else {
            s[i].mass.features()[j - 1]
        }
    });
    let fit = |k: usize| {
        let y = DVector::from_fn(s.len(), |i, _| s[i].size_mm[k]);
        let b = x.clone().svd(true, true).solve(&y, 1e-18).unwrap();
        LinearOutput {
            intercept_mm: b[0],
            coef: [b[1], b[2], b[3]],
        }
    };
    let eval = Linear {
        length: fit(0),
        width: fit(1),
    };
    let file = ModelFile {
        format: MODEL_FORMAT.into(),
        version: 1,
        name: "linear-on-prior-plates".into(),
        family: "linear".into(),
        is_prior: true,
        features: FeatureUnits::default(),
        parameters: eval.parameters(),
        provenance: serde_json::json!({"source": "test", "description": "linear least squares on the prior's reference plates"}),
        offset: None,
    };
    Model::from_file(file, Path::new("test")).unwrap()
}

#[test]
fn linear_model_reaches_known_reachable_targets_within_1_mm() {
    let frame = Outline::resolve("paper-frame", None).unwrap();
    let model = linear_model();
    for (seed, balls) in [(3u64, 4usize), (11, 2)] {
        assert_reaches(&frame, &model, random_design(&frame, seed, balls, 150.0));
    }
}

#[test]
fn chain_gradient_of_perceived_size_matches_finite_differences() {
    // d f / d β through the carving space and the power model.
    let frame = Outline::resolve("paper-frame", None).unwrap();
    let cat = Catalog::builtin();
    let mat = cat.material("mdf-5.5").unwrap().clone();
    let grid = Grid::build(&frame, GridOptions::default()).unwrap();
    let plate = MassProperties::plate(&AreaMoments::of_ring(&frame.ring), &mat);
    let pairs: Vec<Vec<[f64; 2]>> = grid
        .pairs
        .iter()
        .map(|p| p.iter().map(|&i| grid.centers[i]).collect())
        .collect();
    let n = pairs.len();
    let space = CarvingSpace {
        base: plate,
        pairs,
        cell_size_mm: 10.0,
        material: mat,
        lower: vec![0.0; n],
        upper: vec![0.81; n],
        rows: vec![],
    };
    let model = Model::true_size_prior();
    let mut rng = Rng(9);
    let x: Vec<f64> = (0..n).map(|_| 0.81 * rng.next()).collect();
    let (p, jac) = space.eval(&x);
    let f = model.predict(p.features()).unwrap();
    for j in [0, n / 3, n - 1] {
        let analytic =
            f.d_length[0] * jac[1][j] + f.d_length[1] * jac[2][j] + f.d_length[2] * jac[3][j];
        let h = 1e-5;
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += h;
        xm[j] -= h;
        let lp = model
            .predict(space.eval(&xp).0.features())
            .unwrap()
            .length_mm;
        let lm = model
            .predict(space.eval(&xm).0.features())
            .unwrap()
            .length_mm;
        let fd = (lp - lm) / (2.0 * h);
        assert!(
            (fd - analytic).abs() <= 1e-5 * fd.abs().max(1e-6),
            "pair {j}: fd {fd} vs {analytic}"
        );
    }
}

#[test]
fn design_file_round_trips() {
    let frame = Outline::resolve("paper-frame", None).unwrap();
    let d = design_for(
        &frame,
        &Model::true_size_prior(),
        ShapeSize {
            length_mm: 260.0,
            width_mm: 190.0,
        },
    );
    let back =
        heft::document::Design::from_json(&d.to_json().unwrap(), Path::new("design.json")).unwrap();
    assert!(back == d, "design.json does not round-trip");
    assert_eq!(back.to_json().unwrap(), d.to_json().unwrap());
    let mut v: serde_json::Value = serde_json::from_str(&d.to_json().unwrap()).unwrap();
    v["version"] = 99.into();
    let e =
        heft::document::Design::from_json(&v.to_string(), Path::new("design.json")).unwrap_err();
    assert!(e.to_string().contains("version"), "{e}");
}
