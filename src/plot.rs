//! A model's perceived length and width over two of the three features
//! with the third held fixed (Fujinawa et al. 2017, Fig. 7), as an SVG of
//! two heat maps, with controllers drawn as points. A model with an offset
//! output ([`crate::perception::offset`]) gets a third map: the felt
//! distance `d` of the centre of mass along the axis, the offset's one part
//! that depends on the three features (`offset = d · M_x / M_y`).
//!
//! # Units
//! Features in g·mm² (`I_x`, `I_y`) and g·mm (`M_y`); sizes in mm.

use crate::error::{Error, Field, Result};
use crate::perception::Model;
use plotters::prelude::*;

/// A feature of the mass properties about the handle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// `I_x`, g·mm².
    Ix,
    /// `I_y`, g·mm².
    Iy,
    /// `M_y`, g·mm.
    My,
}

impl Feature {
    fn index(self) -> usize {
        self as usize
    }
    fn label(self) -> &'static str {
        ["Ix [g mm^2]", "Iy [g mm^2]", "My [g mm]"][self.index()]
    }
}

/// Grid cells per axis of a heat map.
const CELLS: usize = 48;

fn colour(t: f64) -> RGBColor {
    // A perceptually ordered ramp: dark blue, teal, green, yellow.
    let stops = [
        (0.0, (68, 1, 84)),
        (0.33, (49, 104, 142)),
        (0.66, (53, 183, 121)),
        (1.0, (253, 231, 37)),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = stops
        .iter()
        .rposition(|s| s.0 <= t)
        .unwrap_or(0)
        .min(stops.len() - 2);
    let (a, b) = (stops[k], stops[k + 1]);
    let u = (t - a.0) / (b.0 - a.0);
    #[expect(
        clippy::cast_possible_truncation,
        reason = "a value between two u8 channels, clamped to 0..=255"
    )]
    let mix = |x: u8, y: u8| {
        (f64::from(x) + u * (f64::from(y) - f64::from(x)))
            .round()
            .clamp(0.0, 255.0) as u8
    };
    RGBColor(
        mix(a.1 .0, b.1 .0),
        mix(a.1 .1, b.1 .1),
        mix(a.1 .2, b.1 .2),
    )
}

/// The heat maps' ranges, the third feature's value and the perceived
/// length, width and (with an offset output) centre of mass's distance at
/// each cell's centre (`#maps × CELLS × CELLS`, row by `x`).
struct Grids {
    xr: (f64, f64),
    yr: (f64, f64),
    fixed: f64,
    grids: Vec<Vec<f64>>,
}

/// Evaluates the model over the plot's cells.
fn grids(
    model: &Model,
    points: &[(String, [f64; 3])],
    x: Feature,
    y: Feature,
    fixed: Option<f64>,
) -> Result<Grids> {
    let third = 3 - x.index() - y.index();
    if let Some(f) = fixed {
        if !(f.is_finite() && f > 0.0) {
            return Err(Error::invalid(
                Field::PlotFixed,
                format!(
                    "{}: expected a positive value of the third feature",
                    crate::parse::show(f)
                ),
            ));
        }
    }
    // Ranges: the controllers padded by 10 %, else the prior's reference plates.
    let source: Vec<[f64; 3]> = if points.is_empty() {
        crate::perception::prior::samples()?
            .iter()
            .map(|s| s.mass.features())
            .collect()
    } else {
        points.iter().map(|p| p.1).collect()
    };
    let range = |k: usize| {
        let lo = source.iter().map(|f| f[k]).fold(f64::INFINITY, f64::min);
        let hi = source
            .iter()
            .map(|f| f[k])
            .fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.1 * (hi - lo).max(hi.abs() * 0.05);
        ((lo - pad).max(hi * 1e-3), hi + pad)
    };
    let mut v: Vec<f64> = source.iter().map(|f| f[third]).collect();
    v.sort_by(f64::total_cmp);
    let fixed = fixed.unwrap_or(v[v.len() / 2]);
    let (xr, yr) = (range(x.index()), range(y.index()));
    let maps = if model.offset.is_some() { 3 } else { 2 };
    let mut grids = vec![vec![0.0; CELLS * CELLS]; maps];
    for i in 0..CELLS {
        for j in 0..CELLS {
            let mut f = [0.0; 3];
            f[x.index()] = xr.0 + (xr.1 - xr.0) * (i as f64 + 0.5) / CELLS as f64;
            f[y.index()] = yr.0 + (yr.1 - yr.0) * (j as f64 + 0.5) / CELLS as f64;
            f[third] = fixed;
            let p = model.predict(f)?;
            grids[0][i * CELLS + j] = p.length_mm;
            grids[1][i * CELLS + j] = p.width_mm;
            if let Some(o) = &model.offset {
                grids[2][i * CELLS + j] = o.distance.eval(f).0;
            }
        }
    }
    Ok(Grids {
        xr,
        yr,
        fixed,
        grids,
    })
}

/// Renders the plot as SVG text: `points` are named controllers'
/// features `(I_x, I_y, M_y)`, which set the ranges (padded by 10 %; none:
/// the prior's reference plates); `fixed` is the third feature's value
/// (default: the median of those).
pub fn render(
    model: &Model,
    points: &[(String, [f64; 3])],
    x: Feature,
    y: Feature,
    fixed: Option<f64>,
) -> Result<String> {
    if x == y {
        return Err(Error::invalid(
            Field::PlotY,
            "must differ from the feature across",
        ));
    }
    let third = 3 - x.index() - y.index();
    let Grids {
        xr,
        yr,
        fixed,
        grids,
    } = grids(model, points, x, y, fixed)?;
    let mut svg = String::new();
    {
        let width = 550 * u32::try_from(grids.len()).unwrap_or(2);
        let root = SVGBackend::with_string(&mut svg, (width, 520)).into_drawing_area();
        let draw = |e: &dyn std::fmt::Display| Error::Internal(format!("plot: {e}"));
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let panels = root.split_evenly((1, grids.len()));
        for (k, (area, name)) in panels
            .iter()
            .zip([
                "perceived length L",
                "perceived width W",
                "CoM distance d = offset My/Mx",
            ])
            .enumerate()
        {
            let g = &grids[k];
            let (lo, hi) = g
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let caption = format!(
                "{name}: {lo:.0} (dark) to {hi:.0} mm (light), {} = {fixed:.3e}",
                ["Ix", "Iy", "My"][third]
            );
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 14))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(|e| draw(&e))?;
            chart
                .configure_mesh()
                .x_desc(x.label())
                .y_desc(y.label())
                .x_labels(5)
                .y_labels(5)
                .x_label_formatter(&|v| format!("{v:.2e}"))
                .y_label_formatter(&|v| format!("{v:.2e}"))
                .draw()
                .map_err(|e| draw(&e))?;
            let (dx, dy) = ((xr.1 - xr.0) / CELLS as f64, (yr.1 - yr.0) / CELLS as f64);
            chart
                .draw_series((0..CELLS * CELLS).map(|c| {
                    let (i, j) = (c / CELLS, c % CELLS);
                    let (x0, y0) = (xr.0 + dx * i as f64, yr.0 + dy * j as f64);
                    let t = if hi > lo {
                        (g[c] - lo) / (hi - lo)
                    } else {
                        0.5
                    };
                    Rectangle::new([(x0, y0), (x0 + dx, y0 + dy)], colour(t).filled())
                }))
                .map_err(|e| draw(&e))?;
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|(_, f)| Circle::new((f[x.index()], f[y.index()]), 4, BLACK.filled())),
                )
                .map_err(|e| draw(&e))?;
        }
        root.present().map_err(|e| draw(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_feature_twice_is_the_users_mistake() {
        let model = Model::true_size_prior();
        let e = render(&model, &[], Feature::Ix, Feature::Ix, None).unwrap_err();
        assert!(
            matches!(
                &e,
                Error::InvalidInput {
                    field: Field::PlotY,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.is_user_error());
    }

    #[test]
    fn two_heat_maps_are_drawn_and_a_third_for_the_offset() {
        let mut model = Model::true_size_prior();
        assert!(model.offset.is_some());
        let svg = render(&model, &[], Feature::Ix, Feature::My, None).unwrap();
        assert!(svg.contains("perceived length L") && svg.contains("perceived width W"));
        assert!(svg.contains("CoM distance d"));
        assert!(svg.contains("width=\"1650\""), "{}", &svg[..200]);
        model.offset = None;
        let svg = render(&model, &[], Feature::Ix, Feature::My, None).unwrap();
        assert!(!svg.contains("CoM distance"));
        assert!(svg.contains("width=\"1100\""));
    }
}
