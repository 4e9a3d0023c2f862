//! The user study's result (Fujinawa et al. 2017, Sec. 6.2.4, Table 3):
//! the confusion matrix of the shape shown (row) against the test
//! controller picked (column), in counts and percent of the row; the hit
//! rate of each shape (its designed controller picked); and the agreement
//! against chance: Cohen's kappa `κ = (p_o − p_e)/(1 − p_e)` (Cohen 1960)
//! of shown against picked, and the one-sided binomial probability of at
//! least as many hits if every pick were a guess among `n` controllers
//! (`P[X ≥ hits]`, `X ~ B(trials, 1/n)`). Only answers given in time count;
//! timed-out and skipped trials are reported beside.

use super::folder::Study;
use super::record::{Answer, Answers, Status};
use serde::Serialize;
use std::fmt::Write as _;

/// The confusion matrix and its statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Confusion {
    /// The test controllers' ids, rows and columns in this order.
    pub ids: Vec<String>,
    /// Their target shapes, `[length, width]` mm.
    pub shapes_mm: Vec<[f64; 2]>,
    /// Counts: `#shapes × #controllers`, row the shape shown.
    pub counts: Vec<Vec<usize>>,
    /// Percent of each row (0 for a row without answers).
    pub percent: Vec<Vec<f64>>,
    /// Hit rate of each shape, percent.
    pub hit_rate_percent: Vec<f64>,
    /// Answers counted.
    pub trials: usize,
    /// Hits among them.
    pub hits: usize,
    /// Trials that timed out or were skipped, not counted.
    pub excluded: usize,
    /// Participants counted.
    pub participants: usize,
    /// Cohen's kappa of shown against picked.
    pub kappa: f64,
    /// `P[X ≥ hits]` for picks by chance.
    pub p_chance: f64,
}

/// The confusion matrix of a user study's answers.
pub fn confusion(study: &Study, answers: &Answers) -> Confusion {
    let ids: Vec<String> = study.file.designs.iter().map(|d| d.id.clone()).collect();
    let n = ids.len();
    let at = |id: &str| ids.iter().position(|x| x == id);
    let mut counts = vec![vec![0usize; n]; n];
    let (mut trials, mut excluded, mut participants) = (0, 0, 0);
    for m in answers.values() {
        let mut any = false;
        for a in m.values() {
            match (&a.answer, a.status, at(&a.item)) {
                (Answer::Choice { chosen }, Status::Ok, Some(r)) => {
                    if let Some(c) = at(chosen) {
                        counts[r][c] += 1;
                        trials += 1;
                        any = true;
                    }
                }
                _ => excluded += 1,
            }
        }
        participants += usize::from(any);
    }
    let percent: Vec<Vec<f64>> = counts
        .iter()
        .map(|row| {
            let s: usize = row.iter().sum();
            row.iter()
                .map(|&c| {
                    if s == 0 {
                        0.0
                    } else {
                        100.0 * c as f64 / s as f64
                    }
                })
                .collect()
        })
        .collect();
    let hit_rate_percent = (0..n).map(|i| percent[i][i]).collect();
    let hits: usize = (0..n).map(|i| counts[i][i]).sum();
    let t = trials as f64;
    let kappa = if trials == 0 {
        0.0
    } else {
        let po = hits as f64 / t;
        let pe: f64 = (0..n)
            .map(|i| {
                let row: usize = counts[i].iter().sum();
                let col: usize = counts.iter().map(|r| r[i]).sum();
                row as f64 * col as f64 / (t * t)
            })
            .sum();
        if pe >= 1.0 {
            0.0
        } else {
            (po - pe) / (1.0 - pe)
        }
    };
    Confusion {
        shapes_mm: study.file.designs.iter().map(|d| d.target_mm).collect(),
        ids,
        percent,
        hit_rate_percent,
        p_chance: binomial_tail(trials, hits, 1.0 / n as f64),
        counts,
        trials,
        hits,
        excluded,
        participants,
        kappa,
    }
}

/// `P[X ≥ k]` for `X ~ B(n, p)`, summed in log space.
pub fn binomial_tail(n: usize, k: usize, p: f64) -> f64 {
    if k == 0 {
        return 1.0;
    }
    if k > n {
        return 0.0;
    }
    let ln_fact = |m: usize| (1..=m).map(|i| (i as f64).ln()).sum::<f64>();
    let (lp, lq) = (p.ln(), (1.0 - p).ln());
    let fn_ = ln_fact(n);
    (k..=n)
        .map(|i| (fn_ - ln_fact(i) - ln_fact(n - i) + i as f64 * lp + (n - i) as f64 * lq).exp())
        .sum::<f64>()
        .min(1.0)
}

/// The matrix as CSV: `shown,target_length_mm,target_width_mm,T1,…,trials,hit_rate_percent`.
pub fn confusion_csv(c: &Confusion) -> String {
    let mut s = String::from("shown,target_length_mm,target_width_mm");
    for id in &c.ids {
        let _ = write!(s, ",{id}_percent");
    }
    s.push_str(",trials,hit_rate_percent\n");
    for (i, id) in c.ids.iter().enumerate() {
        let _ = write!(s, "{id},{:.1},{:.1}", c.shapes_mm[i][0], c.shapes_mm[i][1]);
        for v in &c.percent[i] {
            let _ = write!(s, ",{v:.1}");
        }
        let _ = writeln!(
            s,
            ",{},{:.1}",
            c.counts[i].iter().sum::<usize>(),
            c.hit_rate_percent[i]
        );
    }
    s
}

/// The matrix as text, with its statistics.
pub fn render(c: &Confusion) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "user study: {} answers from {} participants ({} timed out or skipped, not counted)",
        c.trials, c.participants, c.excluded
    );
    let _ = write!(s, "  shown              ");
    for id in &c.ids {
        let _ = write!(s, "{id:>7}");
    }
    let _ = writeln!(s, "   hit rate");
    for (i, id) in c.ids.iter().enumerate() {
        let _ = write!(
            s,
            "  {id:<4} {:>5.0}x{:<5.0}   ",
            c.shapes_mm[i][0], c.shapes_mm[i][1]
        );
        for v in &c.percent[i] {
            let _ = write!(s, "{v:>6.1}%");
        }
        let _ = writeln!(s, "   {:5.1} %", c.hit_rate_percent[i]);
    }
    let n = c.ids.len();
    let _ = writeln!(
        s,
        "  hits {} of {} ({:.1} %; chance {:.1} %), Cohen's kappa {:.3}, P(at least as many hits by chance) = {:.3e}",
        c.hits,
        c.trials,
        if c.trials == 0 { 0.0 } else { 100.0 * c.hits as f64 / c.trials as f64 },
        100.0 / n as f64,
        c.kappa,
        c.p_chance
    );
    s
}

/// The matrix as an SVG heat map: one cell per shown × picked, shaded by
/// its percent, labelled with it.
pub fn heat_map_svg(c: &Confusion) -> String {
    use svg::node::element::{Rectangle, Text};
    let n = c.ids.len();
    let (cell, left, top) = (60.0, 150.0, 60.0);
    let (w, h) = (left + cell * n as f64 + 20.0, top + cell * n as f64 + 50.0);
    let mut doc = svg::Document::new()
        .set("viewBox", (0, 0, w, h))
        .set("width", w)
        .set("height", h)
        .set("font-family", "sans-serif")
        .set("font-size", 12);
    doc = doc.add(
        Text::new("picked")
            .set("x", left + cell * n as f64 / 2.0)
            .set("y", 20)
            .set("text-anchor", "middle"),
    );
    for (j, id) in c.ids.iter().enumerate() {
        doc = doc.add(
            Text::new(id.as_str())
                .set("x", left + cell * (j as f64 + 0.5))
                .set("y", top - 10.0)
                .set("text-anchor", "middle"),
        );
    }
    for (i, id) in c.ids.iter().enumerate() {
        let y = top + cell * i as f64;
        doc = doc.add(
            Text::new(format!(
                "{id} {:.0}x{:.0}",
                c.shapes_mm[i][0], c.shapes_mm[i][1]
            ))
            .set("x", left - 8.0)
            .set("y", y + cell / 2.0 + 4.0)
            .set("text-anchor", "end"),
        );
        for j in 0..n {
            let v = c.percent[i][j];
            // White at 0 %, dark magenta at 100 %.
            let k = v / 100.0;
            let shade = |full: f64| (255.0 - (255.0 - full) * k).round();
            let fill = format!("rgb({},{},{})", shade(139.0), shade(0.0), shade(139.0));
            let x = left + cell * j as f64;
            doc = doc.add(
                Rectangle::new()
                    .set("class", "cell")
                    .set("data-shown", id.as_str())
                    .set("data-picked", c.ids[j].as_str())
                    .set("data-percent", format!("{v:.1}"))
                    .set("x", x)
                    .set("y", y)
                    .set("width", cell)
                    .set("height", cell)
                    .set("fill", fill)
                    .set("stroke", if i == j { "#000" } else { "#999" })
                    .set("stroke-width", if i == j { 2 } else { 1 }),
            );
            doc = doc.add(
                Text::new(format!("{v:.0}%"))
                    .set("x", x + cell / 2.0)
                    .set("y", y + cell / 2.0 + 4.0)
                    .set("text-anchor", "middle")
                    .set("fill", if k > 0.55 { "#fff" } else { "#000" }),
            );
        }
    }
    doc = doc.add(
        Text::new(format!(
            "{} answers, {} participants; kappa {:.2}",
            c.trials, c.participants, c.kappa
        ))
        .set("x", 10)
        .set("y", h - 15.0),
    );
    let mut s = doc.to_string();
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_binomial_tail_is_exact_on_small_cases() {
        // P[X >= 2] for B(3, 1/2) = 4/8.
        assert!((binomial_tail(3, 2, 0.5) - 0.5).abs() < 1e-12);
        assert!((binomial_tail(10, 0, 0.2) - 1.0).abs() < 1e-12);
        assert!((binomial_tail(4, 4, 0.2) - 0.0016).abs() < 1e-12);
        assert_eq!(binomial_tail(4, 5, 0.2), 0.0);
    }
}
