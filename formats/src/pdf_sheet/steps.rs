//! The assembly sheet's steps, as lines: print a printed plate with the
//! pause that seals its weights in (balls and nuts dropped in, shot poured
//! level), or cut a laser-cut one and glue or press its weights in.

use crate::Part;

/// The assembly steps of `part`, as lines: printing with the pause that
/// seals the balls in, or cutting and gluing; no ball step without balls.
pub fn steps(part: &Part) -> Vec<String> {
    let mut out = match &part.printed {
        Some(p) => print_steps(part, p),
        None => cut_steps(part),
    };
    out.push(format!(
        "Wrap the handle (dashed rectangle on the {}) in tape so the hand feels only the handle.",
        if part.printed.is_some() {
            "overview"
        } else {
            "template"
        }
    ));
    let mut k = 0;
    out.into_iter()
        .map(|line| {
            if line.starts_with("   ") {
                line
            } else {
                k += 1;
                format!("{k}. {line}")
            }
        })
        .collect()
}

/// The steps of a printed plate: slice, pause, drop the balls in.
fn print_steps(part: &Part, p: &crate::Printed) -> Vec<String> {
    let n = part.balls.len();
    let noun = part.weight_noun();
    let mut out: Vec<String> = Vec::new();
    out.push(format!(
        "Print controller.3mf in {}: it carries the settings below and stands on the bed as placed. PrusaSlicer:",
        part.material
    ));
    out.push(
        "   import it (Ctrl+I) over your profiles; its first layer must be as below. Bambu Studio, OrcaSlicer: the"
            .into(),
    );
    out.push(format!(
        "   plate keeps its infill and layers; set the first layer by hand. From the STL: set all ({}).",
        crate::print_settings::summary(p)
    ));
    if n > 0 {
        out.push(format!(
            "The print must pause at {:.2} mm, before layer {}: PrusaSlicer reads the pause from the 3MF; in",
            p.pause_z_mm, p.pause_layer
        ));
        out.push(format!(
            "   Bambu Studio, OrcaSlicer or from the STL, add a pause at layer {} ({:.2} mm) on the layer slider.",
            p.pause_layer, p.pause_z_mm
        ));
        if let Some(shot) = part.shot {
            out.extend(shot_steps(n, p, &part.weight, shot));
            return out;
        }
        out.push(format!(
            "At the pause the {n} cavities are open and {:.1} mm deep: drop one {} {noun} into each, in the order",
            p.cavity_top_mm - p.cavity_floor_mm,
            part.weight
        ));
        let gap = p.cavity_top_mm - p.cavity_floor_mm - part.weight_height_mm();
        if gap < p.layer_height_mm {
            out.push(
                "   of the table below (the overview shows the numbers), check each sits on its floor, resume: the"
                    .into(),
            );
            out.push(format!(
                "   first layer over the cavities closes onto the {noun}s ({gap:.2} mm above them) and holds them, no glue."
            ));
        } else {
            out.push(
                "   of the table below (the overview shows the numbers), check every cavity holds one, resume."
                    .into(),
            );
        }
    } else {
        out.push(format!(
            "This design has no {noun}s: the print needs no pause."
        ));
    }
    out
}

/// The steps at the pause of a plate whose `n` cavities take `weight`'s
/// shot: weigh one cavity's fill first (an estimate until weighed), fill
/// every cavity level to its top, resume.
fn shot_steps(n: usize, p: &crate::Printed, weight: &str, shot: crate::ShotSize) -> Vec<String> {
    let depth = p.cavity_top_mm - p.cavity_floor_mm;
    let mut out = vec![format!(
        "At the pause the {n} cavities are open and {depth:.1} mm deep; each takes {:.2} g of {weight} shot{}",
        shot.mass_g,
        if shot.weighed { " (weighed)." } else { "," }
    )];
    if !shot.weighed {
        out.push(
            "   an estimate from a packing fraction: fill one, level it, tip it onto a scale; if it is not within 2 %"
                .into(),
        );
        out.push(
            "   of that, stop the print, give the weight's mass_g what you weighed and design again.".into(),
        );
    }
    out.push(
        "Fill every cavity level with its top (tap the plate so the shot settles, top up, scrape the surplus off"
            .into(),
    );
    out.push(
        "   with a card) and resume: the first layer over the cavities closes onto the shot, so it cannot shift."
            .into(),
    );
    out
}

/// The steps of a cut plate: cut, then glue or press the balls in.
fn cut_steps(part: &Part) -> Vec<String> {
    let n = part.balls.len();
    let noun = part.weight_noun();
    let mut out: Vec<String> = Vec::new();
    out.push(
        "Cut the plate from controller.dxf or controller.svg: MARK (black) scored first, CUT_INNER"
            .into(),
    );
    out.push("   (blue) next, CUT_OUTER (red) last.".into());
    out.push(
        "Print this sheet at 100 % and check the 50 mm scale bar on every page with a ruler."
            .into(),
    );
    let d = part.sockets.first().map_or(0.0, |s| s.across_flats_mm());
    let b = part.balls.first().map_or(0.0, |b| b.diameter_mm);
    let sizes = match part.nut {
        None => format!("the sockets are {d:.2} mm for {b} mm balls"),
        Some(_) => format!("the sockets are {d:.2} mm across flats for nuts of {b} mm"),
    };
    if n > 0 && part.press_fit {
        out.push(format!(
            "Before the plate, cut one test socket ({d:.2} mm) in a scrap of the same sheet and press a {noun} in:"
        ));
        out.push(
            "   it must hold without cracking the sheet; if it is loose or cracks, adjust --kerf and cut again."
                .into(),
        );
        out.push(format!(
            "Lay the template over the plate (join tiles at the overlap lines) and press each of the {n} {noun}s"
        ));
        out.push(format!(
            "   into the socket with its number: {sizes} (a press fit in"
        ));
        out.push(format!(
            "   {}); press with a flat vise jaw or a clamp, the plate flat on a board.",
            part.material
        ));
    } else if n > 0 {
        out.push(format!(
            "Lay the template over the plate (join tiles at the overlap lines) and glue each of the {n} {noun}s"
        ));
        out.push(format!(
            "   into the socket with its number: {sizes}, so a drop of"
        ));
        out.push(
            "   cyanoacrylate (super glue) or hot glue holds each; let it set before handling."
                .into(),
        );
    } else {
        out.push(format!("This design has no {noun}s: nothing to glue."));
    }
    out
}
