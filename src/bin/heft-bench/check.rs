//! `heft-bench check`: times the manufacturability checks on synthetic
//! square plates of growing cell counts (every cell carved to a 7.1 mm
//! square, mirrored pairs), to show how the checks scale.

use crate::design::summary;
use clap::Args;
use heft::app::{self, CheckSpec, DesignSpec, TargetSpec};
use heft::document::{Cell, CellState, Design};
use heft::outline::ShapeSize;
use std::time::Instant;

/// Arguments of `heft-bench check`.
#[derive(Debug, Args)]
pub struct BenchCheckArgs {
    /// Cell counts to time, comma-separated (each about, the plate is square).
    #[arg(long, default_value = "1000,4000,16000,64000")]
    pub cells: String,
    /// Timed runs per count (after one warm-up run).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
    pub runs: usize,
}

/// A design of `base`'s request on a square plate holding about `n` carved
/// cells, its cut lists and mass properties derived.
fn plate_of(base: &Design, n: usize) -> Design {
    let mut c = base.controller.clone();
    let size = 10.0;
    let margin = base.request.options.grid.margin_mm;
    let h = c.handle.rect();
    let columns = ((n as f64).sqrt() / 2.0).ceil().max(1.0);
    let half = columns * size + margin;
    let (y0, y1) = (h[1], h[1] + 2.0 * half);
    c.outline = vec![[-half, y0], [half, y0], [half, y1], [-half, y1]];
    c.cells.clear();
    let keep_out = [h[0] - margin, h[1] - margin, h[2] + margin, h[3] + margin];
    let mut y = y0 + margin + size / 2.0;
    while y + size / 2.0 <= y1 - margin {
        let mut x = size / 2.0;
        while x + size / 2.0 <= half - margin {
            let clear = y - size / 2.0 >= keep_out[3] || x - size / 2.0 >= keep_out[2];
            if clear {
                let pair = c.cells.len();
                for cx in [x, -x] {
                    let id = c.cells.len();
                    c.cells.push(Cell {
                        id,
                        pair,
                        center_mm: [cx, y],
                        size_mm: size,
                        state: CellState::Carved,
                        carve_ratio: 0.5,
                    });
                }
            }
            x += size;
        }
        y += size;
    }
    Design::new(c, base.request.clone(), base.result.clone())
}

/// Runs `heft-bench check`.
pub fn run(args: &BenchCheckArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=100).contains(&args.runs),
        "--runs {}: expected 1 to 100",
        args.runs
    );
    let counts = args
        .cells
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<usize>()
                .ok()
                .filter(|n| (1..=heft::design::grid::MAX_CELLS).contains(n))
                .ok_or_else(|| {
                    heft::Error::invalid(
                        "--cells",
                        format!(
                            "'{s}': expected counts from 1 to {}",
                            heft::design::grid::MAX_CELLS
                        ),
                    )
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let base = app::design(&DesignSpec {
        outline: Some("paper-frame".into()),
        ..DesignSpec::new(TargetSpec::Size(ShapeSize {
            length_mm: 300.0,
            width_mm: 160.0,
        }))
    })?
    .design;
    // No bed or mass limit binds a synthetic plate; the cut checks are timed.
    let spec = CheckSpec {
        bed: heft::app::export::BedChoice::Size([1e5, 1e5]),
        max_mass_g: Some(1e6),
        ..CheckSpec::default()
    };
    writeln!(out, "heft-bench check: {} runs per plate", args.runs)?;
    writeln!(
        out,
        "{:>10} {:>10} {:>12} {:>12} {:>8}",
        "cells", "cuts", "median ms", "ms/1k cells", "passed"
    )?;
    for n in counts {
        let d = plate_of(&base, n);
        let checked = app::check(&d, &spec)?;
        let mut times = Vec::new();
        for _ in 0..args.runs {
            let t = Instant::now();
            std::hint::black_box(app::check(&d, &spec)?);
            times.push(t.elapsed());
        }
        let (median, _, _) = summary(times);
        let cells = d.controller.cells.len();
        writeln!(
            out,
            "{:>10} {:>10} {:>12.1} {:>12.2} {:>8}",
            cells,
            d.cut.holes.len(),
            median,
            median / (cells as f64 / 1000.0),
            checked.passed()
        )?;
    }
    Ok(())
}
