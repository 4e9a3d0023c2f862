//! The mass properties an outline's designs can have: vertices of the image
//! of the convex relaxation of its design space (the polytope of
//! `crate::design::stages::reach`: per mirrored pair a mixture of carved,
//! ball and solid, within the web rules' ball conflicts and the mass limit)
//! in the feature space `(I_x, I_y, M_y)`.
//!
//! The image is a polytope of the feature space (the mass properties are
//! affine in the relaxation's variables). Its support point along a
//! direction `c` maximizes `c · (I_x, I_y, M_y)`, a linear program over the
//! relaxation solved by minimum cuts (`crate::design::packing`). The
//! directions are a Fibonacci lattice on the sphere (González 2010,
//! "Measurement of areas on a sphere using Fibonacci and latitude–longitude
//! lattices", Math. Geosci. 42) in the features scaled by their ranges, so
//! that the hull of the vertices found is an inner approximation of the
//! image evenly good in every direction: each vertex is a design of the
//! relaxation, so every point of the hull is one too.
//!
//! # Units
//! g, g·mm², g·mm.

use super::layout::Prepared;
use super::packing::PackingLp;
use super::request::DesignRequest;
use super::space::DesignSpace;
use crate::error::{Error, Result};
use crate::mass::MassProperties;

/// Default number of directions of [`feature_vertices`].
pub const DEFAULT_DIRECTIONS: usize = 192;

/// The support points of the relaxation of `req`'s outline (grid, material,
/// weight, mass limit of `req.options`; the target and model are not used)
/// along `directions` directions of the scaled feature space, the six axis
/// directions first; repeated points are kept once.
///
/// # Shapes
/// At most `6 + directions` points.
pub fn feature_vertices(req: &DesignRequest, directions: usize) -> Result<Vec<MassProperties>> {
    let prepared = Prepared::new(req)?;
    let input = prepared.input(req);
    let space = input.relaxation();
    let mass: Vec<f64> = space.columns.iter().map(|c| c.mass_g).collect();
    let mut lp =
        PackingLp::new(space.lower(), space.upper(), space.rows(), &mass).ok_or_else(|| {
            Error::Internal("the relaxation of a design space is not a packing".into())
        })?;
    let limit = input.max_mass_g - space.base.mass_g;
    let mut support = |c: [f64; 3]| -> Result<MassProperties> {
        let cost: Vec<f64> = space
            .columns
            .iter()
            .map(|col| -(0..3).map(|k| c[k] * col.features()[k]).sum::<f64>())
            .collect();
        let solved = lp
            .solve(&cost, limit)
            .map_err(|e| Error::Internal(format!("support LP of the feature hull: {e}")))?;
        let x = space.toward_base_within(solved.x, input.max_mass_g);
        Ok(space.eval(&x).0)
    };
    let mut out: Vec<MassProperties> = Vec::with_capacity(6 + directions);
    for k in 0..3 {
        for s in [1.0, -1.0] {
            let mut c = [0.0; 3];
            c[k] = s;
            out.push(support(c)?);
        }
    }
    // Ranges of the features over the axis vertices: the scale of each.
    let scale: [f64; 3] = std::array::from_fn(|k| {
        let hi = out[2 * k].features()[k];
        let lo = out[2 * k + 1].features()[k];
        (hi - lo).max(1e-9 * hi.abs().max(1.0))
    });
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    for i in 0..directions {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / directions as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = golden * i as f64;
        let unit = [r * phi.cos(), r * phi.sin(), z];
        out.push(support(std::array::from_fn(|k| unit[k] / scale[k]))?);
    }
    let mut kept: Vec<MassProperties> = Vec::with_capacity(out.len());
    for p in out {
        if !kept.iter().any(|q| q.max_rel_diff(&p) < 1e-12) {
            kept.push(p);
        }
    }
    Ok(kept)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::testing::PaperFrame;

    #[test]
    fn the_vertices_are_designs_within_the_limit_that_span_each_feature() {
        let fx = PaperFrame::new();
        let req = fx.request(300.0, 160.0);
        let v = feature_vertices(&req, 24).unwrap();
        assert!(v.len() > 6, "{}", v.len());
        let limit = req.options.max_mass_g;
        for p in &v {
            assert!(p.mass_g <= limit + 1e-9, "{p:?}");
        }
        // The all-carved design is in the relaxation: every feature's range
        // holds its value.
        let base = Prepared::new(&req).unwrap().input(&req).all_carved();
        for k in 0..3 {
            let lo = v
                .iter()
                .map(|p| p.features()[k])
                .fold(f64::INFINITY, f64::min);
            let hi = v.iter().map(|p| p.features()[k]).fold(0.0, f64::max);
            assert!(lo <= base.features()[k] + 1e-6 && base.features()[k] <= hi + 1e-6);
            assert!(hi > 1.5 * lo, "feature {k}: {lo}..{hi}");
        }
    }
}
