//! The calibration kit (Fujinawa et al. 2017, Sec. 4.1.1): sample
//! controllers spanning the space of `(I_x, I_y, M_y)` as widely as the
//! limits allow, for a perceptual study whose data `heft fit` turns into a
//! model.
//!
//! Candidates are feasible layouts drawn at random: a handle (default
//! 30 × 100 mm) under a rectangular plate of random length and width within
//! the size limit (default 360 × 290 mm overall), every grid cell carved to
//! its largest square, and a random number of mirrored ball pairs at random
//! cells (keeping the web rules), within the mass limit (default 124 g, the
//! paper's). The kit is then chosen from them by a greedy maximin
//! (farthest-point) design in the standardized logarithms of
//! `(I_x, I_y, M_y)`: each next controller is the candidate farthest from all
//! chosen so far.
//!
//! An asymmetric kit ([`KitOptions::asymmetric`]) adds half as many
//! controllers again whose centre of mass is off the handle axis: the same
//! plates on a grid of unpaired cells, 1 to 8 balls in cells right of the
//! axis, chosen by the same maximin among themselves. The symmetric
//! controllers feel no offset and say nothing of how one is felt; the offset
//! output's one fitted scale needs a few off-axis controllers, and half the
//! kit spans their features as the kit spans the shape's.
//!
//! # Units
//! mm, g, g·mm², g·mm.

use crate::assemble::{bare, Makeup};
use crate::design::cells::CellStates;
use crate::design::grid::{Grid, GridOptions};
use crate::design::pipeline::DesignOptions;
use crate::design::webs::{WebRules, DEFAULT_MIN_WEB_MM};
use crate::document::Design;
use crate::error::{Error, Field, Result};
use crate::geometry::{AreaMoments, Ring};
use crate::mass::MassProperties;
use crate::material::{Material, Weight};
use crate::outline::{Handle, Outline, Symmetry};
use crate::perception::Model;
use crate::rng::Rng;
use std::path::Path;

/// Default number of controllers (the paper's 16).
pub const DEFAULT_COUNT: usize = 16;
/// Default largest overall length (handle included), mm.
pub const DEFAULT_MAX_LENGTH_MM: f64 = 360.0;
/// Default largest width, mm.
pub const DEFAULT_MAX_WIDTH_MM: f64 = 290.0;
/// Default mass limit, g.
pub const DEFAULT_MAX_MASS_G: f64 = 124.0;
/// Default candidates drawn.
pub const DEFAULT_CANDIDATES: usize = 1500;
/// Smallest plate length beyond the handle and smallest width, mm.
const MIN_PLATE_MM: (f64, f64) = (60.0, 60.0);
/// Largest handle width or length a kit takes, mm.
pub const MAX_KIT_HANDLE_MM: f64 = 300.0;
/// Most ball pairs in a candidate.
const MAX_BALL_PAIRS: usize = 8;

/// Options of the kit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KitOptions {
    /// Controllers; default 16.
    pub count: usize,
    /// Largest overall length, handle included, mm; default 360.
    pub max_length_mm: f64,
    /// Largest width, mm; default 290.
    pub max_width_mm: f64,
    /// Mass limit, g; default 124.
    pub max_mass_g: f64,
    /// The handle; default 30 × 100 mm.
    pub handle: Handle,
    /// Candidates drawn; default 1500.
    pub candidates: usize,
    /// Seed; default 1.
    pub seed: u64,
    /// Add `count / 2` controllers whose centre of mass is off the handle
    /// axis, for the offset output; default false.
    pub asymmetric: bool,
}

impl Default for KitOptions {
    fn default() -> Self {
        KitOptions {
            count: DEFAULT_COUNT,
            max_length_mm: DEFAULT_MAX_LENGTH_MM,
            max_width_mm: DEFAULT_MAX_WIDTH_MM,
            max_mass_g: DEFAULT_MAX_MASS_G,
            handle: Handle {
                width_mm: 30.0,
                length_mm: 100.0,
            },
            candidates: DEFAULT_CANDIDATES,
            seed: 1,
            asymmetric: false,
        }
    }
}

/// One sample controller.
#[derive(Debug, Clone)]
pub struct KitController {
    /// Id, `C01`…
    pub id: String,
    /// The plate's size `[length, width]`: from the handle's centre to the
    /// tip, and across, mm.
    pub plate_mm: [f64; 2],
    /// Its design: a bare controller, not optimized and with no target.
    pub design: Design,
}

/// A random layout of a [`KitPlate`] within the limits.
struct Candidate {
    balls: Vec<bool>,
    beta: Vec<f64>,
    props: MassProperties,
}

/// A handle under a rectangular plate reaching `length_mm` from the handle centre.
pub(crate) fn plate_outline(handle: Handle, length_mm: f64, width_mm: f64) -> Ring {
    crate::geometry::polygon::handle_plate_ring(
        handle.width_mm,
        handle.length_mm,
        length_mm,
        width_mm,
    )
}

fn validate(o: &KitOptions) -> Result<()> {
    if !(1..=200).contains(&o.count) {
        return Err(Error::invalid(
            Field::Count,
            format!("{}: expected 1 to 200", o.count),
        ));
    }
    for (what, v) in [("width", o.handle.width_mm), ("length", o.handle.length_mm)] {
        if !(v.is_finite() && v > 0.0 && v <= MAX_KIT_HANDLE_MM) {
            return Err(Error::invalid(
                Field::HandleSize,
                format!("{what} {v} mm: expected more than 0 and at most {MAX_KIT_HANDLE_MM} mm"),
            ));
        }
    }
    if o.handle.width_mm > o.max_width_mm {
        return Err(Error::invalid(
            Field::HandleSize,
            format!(
                "width {} mm is wider than the plates may be ({} mm)",
                o.handle.width_mm, o.max_width_mm
            ),
        ));
    }
    let min_len = o.handle.length_mm + MIN_PLATE_MM.0;
    if !(o.max_length_mm.is_finite() && o.max_length_mm >= min_len && o.max_length_mm <= 2000.0) {
        return Err(Error::invalid(
            Field::MaxSize,
            format!(
                "length {} mm: expected {min_len} to 2000 mm",
                o.max_length_mm
            ),
        ));
    }
    if !(o.max_width_mm.is_finite()
        && o.max_width_mm >= MIN_PLATE_MM.1.max(o.handle.width_mm)
        && o.max_width_mm <= 2000.0)
    {
        return Err(Error::invalid(
            Field::MaxSize,
            format!(
                "width {} mm: expected {} to 2000 mm",
                o.max_width_mm, MIN_PLATE_MM.1
            ),
        ));
    }
    crate::limits::check(Field::MaxMass, o.max_mass_g, crate::limits::MAX_MASS_G)?;
    if o.candidates < o.count || o.candidates > 100_000 {
        return Err(Error::invalid(
            "candidates",
            format!("{}: expected {} to 100000", o.candidates, o.count),
        ));
    }
    Ok(())
}

/// Designs the kit: random plates and layouts within the limits, the
/// `count` of them spread widest in log features ([`maximin`]).
pub fn make_kit(
    o: &KitOptions,
    material: &Material,
    weight: &Weight,
    model: &Model,
) -> Result<Vec<KitController>> {
    validate(o)?;
    let mut rng = Rng::new(o.seed);
    let top_max = o.max_length_mm - o.handle.length_mm / 2.0;
    let top_min = o.handle.length_mm / 2.0 + MIN_PLATE_MM.0;
    let min_width = MIN_PLATE_MM.1.max(o.handle.width_mm + 20.0);
    check_lightest(o, material, weight, top_min, min_width)?;
    let draw = |symmetry: Symmetry, rng: &mut Rng| -> Result<Vec<(Candidate, KitPlate)>> {
        let mut cands: Vec<(Candidate, KitPlate)> = Vec::new();
        let mut tries = 0;
        while cands.len() < o.candidates && tries < 20 * o.candidates {
            tries += 1;
            let length = rng.range(top_min, top_max);
            let width = rng.range(min_width, o.max_width_mm);
            let plate = KitPlate::new(o, material, weight, length, width, symmetry)?;
            if let Some(c) = plate.random_layout(o, material, rng) {
                cands.push((c, plate));
            }
        }
        Ok(cands)
    };
    let mut kit = choose(
        o,
        draw(Symmetry::Mirror, &mut rng)?,
        o.count,
        0,
        material,
        weight,
        model,
    )?;
    if o.asymmetric {
        let more = choose(
            o,
            draw(Symmetry::None, &mut rng)?,
            o.count / 2,
            kit.len(),
            material,
            weight,
            model,
        )?;
        kit.extend(more);
    }
    Ok(kit)
}

/// The `count` candidates spread widest ([`maximin`]) as bare designs,
/// numbered on from `first`.
fn choose(
    o: &KitOptions,
    cands: Vec<(Candidate, KitPlate)>,
    count: usize,
    first: usize,
    material: &Material,
    weight: &Weight,
    model: &Model,
) -> Result<Vec<KitController>> {
    if cands.len() < count {
        return Err(Error::Infeasible(format!(
            "only {} feasible layouts within {} g and {} x {} mm; raise the mass limit or the size",
            cands.len(),
            o.max_mass_g,
            o.max_length_mm,
            o.max_width_mm
        )));
    }
    let chosen = maximin(&cands.iter().map(|c| c.0.props).collect::<Vec<_>>(), count);
    let mut kit = Vec::with_capacity(count);
    for (k, &i) in chosen.iter().enumerate() {
        let (c, plate) = &cands[i];
        let id = format!("C{:02}", first + k + 1);
        let mut outline = plate.outline.clone();
        outline.name = format!(
            "kit {id}: {:.0} x {:.0} mm plate",
            plate.size_mm[0], plate.size_mm[1]
        );
        let makeup = Makeup {
            target_offset_mm: None,
            outline: &outline,
            material,
            weight,
            model,
            model_source: "kit".into(),
            target: None,
            target_source: None,
            options: DesignOptions {
                max_mass_g: o.max_mass_g,
                grid: plate.grid.options,
                ..DesignOptions::default()
            },
        };
        kit.push(KitController {
            id,
            plate_mm: plate.size_mm,
            design: bare(&makeup, &plate.grid, &c.balls, &c.beta)?,
        });
    }
    Ok(kit)
}

/// The lightest plate there can be: the smallest, every cell carved, no
/// balls. Over the limit, no candidate can be within it.
fn check_lightest(
    o: &KitOptions,
    material: &Material,
    weight: &Weight,
    top_min: f64,
    min_width: f64,
) -> Result<()> {
    let plate = KitPlate::new(o, material, weight, top_min, min_width, Symmetry::Mirror)?;
    let floor_g = plate
        .states
        .carved_max
        .iter()
        .fold(
            MassProperties::plate(&AreaMoments::of_ring(&plate.outline.ring), material),
            |acc, c| acc - *c,
        )
        .mass_g;
    if floor_g > o.max_mass_g {
        return Err(Error::Infeasible(format!(
            "the lightest kit plate ({:.0} x {min_width:.0} mm in {}, every cell carved, no balls) weighs {floor_g:.1} g, over the {} g limit; raise the mass limit",
            top_min + o.handle.length_mm / 2.0,
            material.name,
            o.max_mass_g
        )));
    }
    Ok(())
}

/// The plate of a candidate: its size (length from the handle's centre,
/// width; mm), outline, grid and cell states.
struct KitPlate {
    size_mm: [f64; 2],
    outline: Outline,
    grid: Grid,
    states: CellStates,
}

impl KitPlate {
    /// The rectangle above the handle reaching `length` mm from its centre,
    /// `width` mm wide.
    fn new(
        o: &KitOptions,
        material: &Material,
        weight: &Weight,
        length: f64,
        width: f64,
        symmetry: Symmetry,
    ) -> Result<KitPlate> {
        let outline = Outline::new(
            "kit".into(),
            plate_outline(o.handle, length, width),
            o.handle,
            Path::new("kit"),
        )?;
        let grid = Grid::build(
            &outline,
            GridOptions {
                symmetry,
                ..GridOptions::default()
            },
        )?;
        let states = CellStates::new(
            &grid,
            material,
            weight,
            crate::design::pipeline::DEFAULT_MAX_CARVE_RATIO,
        );
        Ok(KitPlate {
            size_mm: [length, width],
            outline,
            grid,
            states,
        })
    }

    /// Up to [`MAX_BALL_PAIRS`] balls at random where the webs allow them,
    /// every other pair carved to its cap; `None` when the plate has no
    /// pairs, or the layout is over the mass limit or not ahead of the
    /// handle.
    fn random_layout(
        &self,
        o: &KitOptions,
        material: &Material,
        rng: &mut Rng,
    ) -> Option<Candidate> {
        let grid = &self.grid;
        if grid.pairs.is_empty() {
            return None;
        }
        let webs = WebRules::new(
            grid,
            self.states.socket_diameter_mm,
            DEFAULT_MIN_WEB_MM,
            crate::design::pipeline::DEFAULT_MAX_CARVE_RATIO,
        );
        let n = grid.pairs.len();
        let mut balls = vec![false; n];
        // Off the axis: 1 to MAX_BALL_PAIRS balls in cells right of it.
        let asymmetric = grid.options.symmetry == Symmetry::None;
        let right: Vec<usize> = if asymmetric {
            (0..n)
                .filter(|&p| grid.centers[grid.pairs[p][0]][0] > 0.0)
                .collect()
        } else {
            vec![]
        };
        if asymmetric && right.is_empty() {
            return None;
        }
        let least = usize::from(asymmetric);
        for _ in 0..least + rng.below(MAX_BALL_PAIRS + 1 - least) {
            let p = if asymmetric {
                right[rng.below(right.len())]
            } else {
                rng.below(n)
            };
            if webs.ball_allowed(p, &balls) {
                balls[p] = true;
            }
        }
        let beta: Vec<f64> = webs
            .carve_caps(&balls)
            .iter()
            .zip(&balls)
            .map(|(&c, &b)| if b { 0.0 } else { c })
            .collect();
        let props = self.states.layout_properties(
            MassProperties::plate(&AreaMoments::of_ring(&self.outline.ring), material),
            grid,
            material,
            &balls,
            &beta,
        );
        let off_axis = !asymmetric || props.mx_g_mm > 0.0;
        (props.mass_g <= o.max_mass_g && props.my_g_mm > 0.0 && off_axis).then_some(Candidate {
            balls,
            beta,
            props,
        })
    }
}

/// `(ln I_x, ln I_y, ln M_y)` of each, standardized over all of them.
fn standardized_log_features(props: &[MassProperties]) -> Vec<[f64; 3]> {
    let f: Vec<[f64; 3]> = props
        .iter()
        .map(|p| [p.ix_g_mm2.ln(), p.iy_g_mm2.ln(), p.my_g_mm.ln()])
        .collect();
    let s = crate::perception::standardize::Standardizer::fit(&f);
    f.iter().map(|r| s.apply(*r)).collect()
}

/// Greedy maximin selection of `count` of `props` in standardized log features.
pub fn maximin(props: &[MassProperties], count: usize) -> Vec<usize> {
    let z = standardized_log_features(props);
    let d2 = |a: &[f64; 3], b: &[f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
    // Start at the candidate farthest from the centre (the origin after standardizing).
    let first = (0..z.len())
        .max_by(|&a, &b| d2(&z[a], &[0.0; 3]).total_cmp(&d2(&z[b], &[0.0; 3])))
        .unwrap_or(0);
    let mut chosen = vec![first];
    let mut nearest: Vec<f64> = z.iter().map(|p| d2(p, &z[first])).collect();
    while chosen.len() < count.min(z.len()) {
        let Some(next) = (0..z.len()).max_by(|&a, &b| nearest[a].total_cmp(&nearest[b])) else {
            break;
        };
        chosen.push(next);
        for (i, p) in z.iter().enumerate() {
            nearest[i] = nearest[i].min(d2(p, &z[next]));
        }
    }
    chosen
}

/// The smallest distance between any two chosen controllers, in standardized
/// log features (a measure of how well the kit spreads).
pub fn min_spacing(props: &[MassProperties]) -> f64 {
    let z = standardized_log_features(props);
    let mut best = f64::INFINITY;
    for i in 0..z.len() {
        for j in i + 1..z.len() {
            best = best.min(
                (0..3)
                    .map(|k| (z[i][k] - z[j][k]).powi(2))
                    .sum::<f64>()
                    .sqrt(),
            );
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Catalog;

    #[test]
    fn kit_is_feasible_spread_and_checkable() {
        let cat = Catalog::builtin();
        let (m, w) = (
            cat.material("mdf-5.5").unwrap(),
            cat.weight("lead-9").unwrap(),
        );
        let o = KitOptions {
            candidates: 400,
            ..KitOptions::default()
        };
        let kit = make_kit(&o, m, w, &Model::true_size_prior()).unwrap();
        assert_eq!(kit.len(), 16);
        for c in &kit {
            let d = &c.design;
            assert!(
                d.mass_properties.mass_g <= 124.0 + 1e-9,
                "{} g",
                d.mass_properties.mass_g
            );
            let bb = crate::geometry::polygon::bbox(&d.controller.outline).unwrap();
            assert!(bb[3] - bb[1] <= 360.0 + 1e-9 && bb[2] - bb[0] <= 290.0 + 1e-9);
            // Kit controllers pass every manufacturability check.
            let part = crate::fabricate::build_part(d);
            let mut opts = crate::fabricate::checks::CheckOptions::for_design(d);
            opts.max_mass_g = 124.0;
            let reports = crate::fabricate::checks::run_all(d, &part, opts);
            assert!(
                crate::fabricate::checks::all_passed(&reports),
                "{}",
                crate::fabricate::checks::table(&reports)
            );
        }
        // The maximin kit spreads wider than the first 16 candidates would.
        let props: Vec<MassProperties> = kit.iter().map(|c| c.design.mass_properties).collect();
        let spread = |p: &[MassProperties]| {
            let ix: Vec<f64> = p.iter().map(|q| q.ix_g_mm2.ln()).collect();
            ix.iter().cloned().fold(f64::MIN, f64::max)
                - ix.iter().cloned().fold(f64::MAX, f64::min)
        };
        assert!(spread(&props) > 1.0, "ln Ix spans only {}", spread(&props));
        // Deterministic for a seed.
        let again = make_kit(&o, m, w, &Model::true_size_prior()).unwrap();
        assert_eq!(
            again[5].design.mass_properties,
            kit[5].design.mass_properties
        );
    }

    #[test]
    fn maximin_picks_the_extremes_first() {
        let p = |ix: f64| MassProperties {
            mass_g: 1.0,
            ix_g_mm2: ix,
            iy_g_mm2: 1e5,
            my_g_mm: 1e4,
            mx_g_mm: 0.0,
            ixy_g_mm2: 0.0,
        };
        let props: Vec<MassProperties> =
            [1e6, 1.1e6, 5e6, 1e7, 2e6].iter().map(|&v| p(v)).collect();
        let chosen = maximin(&props, 2);
        assert!(chosen.contains(&0) && chosen.contains(&3), "{chosen:?}");
    }
}
