//! 3MF (3D Manufacturing Format, core specification 1.3): an OPC zip with
//! `[Content_Types].xml`, `_rels/.rels` and `3D/3dmodel.model`, unit
//! millimetre, holding the plate as its one object and build item. The balls
//! are not in the file: a slicer prints every object of a build, so a ball
//! there would be printed in plastic. Where they go is the sheet's and (for
//! a printed plate) the sealed cavities'.
//!
//! Given a printer's bed ([`crate::ExportOptions::bed`]), the build item's
//! transform (core §3.4.1) places the plate on it as
//! [`crate::placement::place`] decides (turned as the `bed` check found it
//! fits, centred, its bottom face on the bed); PrusaSlicer's command line
//! slices it where it stands.
//!
//! For a printed plate the package also carries what the print must be for
//! the design's mass properties to hold ([`crate::print_settings`]) and the
//! pause before the first layer over the cavities ([`crate::Printed`]):
//! - PrusaSlicer: the print's settings in `Metadata/Slic3r_PE.config`
//!   (`; key = value` lines: `fill_density`, `fill_pattern`, `layer_height`,
//!   `first_layer_height`, `skirt_distance`), which its command line and
//!   "open as project" apply; the per-object ones again in
//!   `Metadata/Slic3r_PE_model.config` (`fill_density`, `fill_pattern`,
//!   `layer_height`), which its "import" (geometry into the user's own
//!   profiles) keeps; the pause in
//!   `Metadata/Prusa_Slicer_custom_gcode_per_print_z.xml`, a `code` of type 1
//!   (pause print) at `print_z`, whose G-code is the printer profile's pause
//!   (M601 on Prusa printers) with the message as M117.
//! - Bambu Studio and OrcaSlicer: the per-object settings in
//!   `Metadata/model_settings.config` (`sparse_infill_density`,
//!   `sparse_infill_pattern`, `layer_height` as metadata of object 1),
//!   which their 3MF loader (`bbs_3mf.cpp`) reads from any file and applies
//!   as the object's settings; the pause in
//!   `Metadata/custom_gcode_per_layer.xml`, a `layer` of type 1 (pause) at
//!   `top_z` on plate 1, which the same loader reads (with the print's
//!   settings in `Metadata/project_settings.config`, not written) only from
//!   a project whose `Application` names their own version of the same
//!   major number. This file does not claim to be theirs: the sheet lists
//!   the print-wide settings and the layer to pause at to set by hand.

use crate::mesh::{plate_mesh, Mesh};
use crate::{ExportOptions, Exporter, FormatError, Part, Printed};
use std::fmt::Write as _;
use std::io::{Cursor, Write};
use zip::write::SimpleFileOptions;

/// The 3MF exporter.
pub struct ThreeMf;

/// PrusaSlicer's per-height custom G-code part.
pub const PRUSA_PAUSE_PART: &str = "Metadata/Prusa_Slicer_custom_gcode_per_print_z.xml";
/// Bambu Studio's and OrcaSlicer's per-layer custom G-code part.
pub const BAMBU_PAUSE_PART: &str = "Metadata/custom_gcode_per_layer.xml";
/// PrusaSlicer's print configuration part.
pub const PRUSA_CONFIG_PART: &str = "Metadata/Slic3r_PE.config";
/// PrusaSlicer's per-object configuration part.
pub const PRUSA_MODEL_CONFIG_PART: &str = "Metadata/Slic3r_PE_model.config";
/// Bambu Studio's and OrcaSlicer's per-object configuration part.
pub const BAMBU_MODEL_CONFIG_PART: &str = "Metadata/model_settings.config";

const CONTENT_TYPES: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
  <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
  <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
  <Default Extension="xml" ContentType="application/xml"/>
  <Default Extension="config" ContentType="text/plain"/>
</Types>
"#;

const RELS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
  <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
"#;

/// The message shown at the pause.
pub fn pause_message(part: &Part) -> String {
    if part.shot.is_some() {
        format!(
            "heft: fill the {} cavities level with {} shot, then resume",
            part.balls.len(),
            part.weight
        )
    } else {
        format!(
            "heft: drop {} {} {}s into their cavities, then resume",
            part.balls.len(),
            part.weight,
            part.weight_noun()
        )
    }
}

/// PrusaSlicer's pause part for a printed plate.
pub fn prusa_pause_xml(part: &Part, p: &Printed) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<custom_gcodes_per_print_z>\n\
         <code print_z=\"{:.3}\" type=\"1\" extruder=\"1\" color=\"\" extra=\"{}\" gcode=\"M601\"/>\n\
         <mode value=\"SingleExtruder\"/>\n</custom_gcodes_per_print_z>\n",
        p.pause_z_mm,
        xml_escape(&pause_message(part))
    )
}

/// Bambu Studio's and OrcaSlicer's pause part for a printed plate.
pub fn bambu_pause_xml(part: &Part, p: &Printed) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<custom_gcodes_per_layer>\n<plate>\n\
         <plate_info id=\"1\"/>\n\
         <layer top_z=\"{:.3}\" type=\"1\" extruder=\"1\" color=\"\" extra=\"{}\" gcode=\"M400 U1\"/>\n\
         <mode value=\"SingleExtruder\"/>\n</plate>\n</custom_gcodes_per_layer>\n",
        p.pause_z_mm,
        xml_escape(&pause_message(part))
    )
}

/// PrusaSlicer's print configuration of a printed plate: the settings of
/// [`crate::print_settings::settings`] as `; key = value` lines.
pub fn prusa_config(p: &Printed) -> String {
    let mut s =
        String::from("; print settings of a heft controller: its mass properties assume them\n");
    for setting in crate::print_settings::settings(p) {
        let _ = writeln!(s, "; {} = {}", setting.prusa_key, setting.value);
    }
    s
}

/// PrusaSlicer's per-object configuration of the plate (object 1, its one
/// volume of `triangles` triangles).
pub fn prusa_model_config(p: &Printed, triangles: usize) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n <object id=\"1\" instances_count=\"1\">\n  <metadata type=\"object\" key=\"name\" value=\"plate\"/>\n",
    );
    for setting in crate::print_settings::settings(p)
        .into_iter()
        .filter(|x| x.per_object)
    {
        let _ = writeln!(
            s,
            "  <metadata type=\"object\" key=\"{}\" value=\"{}\"/>",
            setting.prusa_key,
            xml_escape(&setting.value)
        );
    }
    let _ = write!(
        s,
        "  <volume firstid=\"0\" lastid=\"{}\">\n   <metadata type=\"volume\" key=\"name\" value=\"plate\"/>\n   <metadata type=\"volume\" key=\"volume_type\" value=\"ModelPart\"/>\n  </volume>\n </object>\n</config>\n",
        triangles.saturating_sub(1)
    );
    s
}

/// Bambu Studio's and OrcaSlicer's per-object configuration of the plate
/// (object 1 of the model; its mesh is its one part, so no `part` entry).
pub fn bambu_model_config(p: &Printed) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n  <object id=\"1\">\n    <metadata key=\"name\" value=\"plate\"/>\n",
    );
    for setting in crate::print_settings::settings(p)
        .into_iter()
        .filter(|x| x.per_object)
    {
        let _ = writeln!(
            s,
            "    <metadata key=\"{}\" value=\"{}\"/>",
            setting.bambu_key,
            xml_escape(&setting.bambu_value)
        );
    }
    s.push_str("  </object>\n</config>\n");
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn object(out: &mut String, id: usize, name: &str, mesh: &Mesh) {
    let _ = writeln!(
        out,
        r#"    <object id="{id}" name="{}" type="model">"#,
        xml_escape(name)
    );
    out.push_str("      <mesh>\n        <vertices>\n");
    for v in &mesh.vertices {
        let _ = writeln!(
            out,
            r#"          <vertex x="{:.6}" y="{:.6}" z="{:.6}"/>"#,
            v[0], v[1], v[2]
        );
    }
    out.push_str("        </vertices>\n        <triangles>\n");
    for t in &mesh.triangles {
        let _ = writeln!(
            out,
            r#"          <triangle v1="{}" v2="{}" v3="{}"/>"#,
            t[0], t[1], t[2]
        );
    }
    out.push_str("        </triangles>\n      </mesh>\n    </object>\n");
}

/// The `3D/3dmodel.model` document and the number of the plate's
/// triangles.
pub fn model_xml(part: &Part, options: &ExportOptions) -> Result<(String, usize), FormatError> {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s.push_str("<model unit=\"millimeter\" xml:lang=\"en-US\" xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n");
    let _ = writeln!(
        s,
        "  <metadata name=\"Title\">heft controller ({})</metadata>",
        xml_escape(&part.material)
    );
    let what = match &part.printed {
        Some(p) => format!(
            "The plate; {} {}s ({}) are {} into its sealed cavities when the print pauses at {:.2} mm (before layer {}).",
            part.balls.len(),
            part.weight_noun(),
            part.weight,
            if part.shot.is_some() { "poured" } else { "dropped" },
            p.pause_z_mm,
            p.pause_layer
        ),
        None => format!(
            "The plate; its {} {}s ({}) are not in this file (see the assembly sheet).",
            part.balls.len(),
            part.weight_noun(),
            part.weight
        ),
    };
    let _ = writeln!(
        s,
        "  <metadata name=\"Description\">{}</metadata>",
        xml_escape(&what)
    );
    s.push_str("  <metadata name=\"Application\">heft</metadata>\n  <resources>\n");
    let mesh = plate_mesh(part, options.circle_segments)?;
    object(&mut s, 1, "plate", &mesh);
    s.push_str("  </resources>\n  <build>\n");
    match &options.bed {
        Some(bed) => {
            let m =
                crate::placement::place(&part.outline, bed).transform_3mf(-part.thickness_mm / 2.0);
            let m: Vec<String> = m.iter().map(|v| format!("{:.6}", v + 0.0)).collect();
            let _ = writeln!(
                s,
                "    <item objectid=\"1\" transform=\"{}\"/>",
                m.join(" ")
            );
        }
        None => s.push_str("    <item objectid=\"1\"/>\n"),
    }
    s.push_str("  </build>\n</model>\n");
    Ok((s, mesh.triangles.len()))
}

/// Deflate level of the package's parts. Measured on the paper frame at
/// 300 × 160 mm (`heft bench`, 15 runs): level 6 (zip's default) 26.6 ms and
/// 152,737 bytes, level 4 23.5 ms and 160,127 bytes (+4.8 %), level 1
/// 15.9 ms but 264,883 bytes (+73 %).
pub const DEFLATE_LEVEL: i64 = 4;

impl Exporter for ThreeMf {
    fn name(&self) -> &'static str {
        "3mf"
    }
    fn file_name(&self) -> &'static str {
        "controller.3mf"
    }
    fn write(
        &self,
        part: &Part,
        options: &ExportOptions,
        w: &mut dyn Write,
    ) -> Result<(), FormatError> {
        let (model, triangles) = model_xml(part, options)?;
        let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
        // A fixed timestamp keeps the file reproducible.
        let opts = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .compression_level(Some(DEFLATE_LEVEL))
            .last_modified_time(zip::DateTime::default());
        let enc = |e: zip::result::ZipError| FormatError::Encode {
            format: "3mf",
            message: e.to_string(),
        };
        let mut parts = vec![
            ("[Content_Types].xml", CONTENT_TYPES.to_string()),
            ("_rels/.rels", RELS.to_string()),
            ("3D/3dmodel.model", model),
        ];
        if let Some(p) = &part.printed {
            parts.push((PRUSA_CONFIG_PART, prusa_config(p)));
            parts.push((PRUSA_MODEL_CONFIG_PART, prusa_model_config(p, triangles)));
            parts.push((BAMBU_MODEL_CONFIG_PART, bambu_model_config(p)));
            parts.push((PRUSA_PAUSE_PART, prusa_pause_xml(part, p)));
            parts.push((BAMBU_PAUSE_PART, bambu_pause_xml(part, p)));
        }
        for (name, body) in parts {
            zip.start_file(name, opts).map_err(enc)?;
            zip.write_all(body.as_bytes())?;
        }
        let bytes = zip.finish().map_err(enc)?.into_inner();
        w.write_all(&bytes)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::placement::Bed;
    use crate::tests::{printed_sample_part, sample_part};
    use std::io::Read;

    fn parts(part: &Part, options: &ExportOptions) -> Vec<(String, String)> {
        let mut buf = Vec::new();
        ThreeMf.write(part, options, &mut buf).unwrap();
        let mut zip = zip::ZipArchive::new(Cursor::new(buf)).unwrap();
        (0..zip.len())
            .map(|i| {
                let mut f = zip.by_index(i).unwrap();
                let mut s = String::new();
                f.read_to_string(&mut s).unwrap();
                (f.name().unwrap().to_string(), s)
            })
            .collect()
    }

    fn part_named<'a>(all: &'a [(String, String)], name: &str) -> Option<&'a str> {
        all.iter().find(|(n, _)| n == name).map(|(_, s)| s.as_str())
    }

    #[test]
    fn a_printed_plate_carries_its_settings_for_the_print_and_the_object() {
        let part = printed_sample_part();
        let all = parts(&part, &ExportOptions::default());
        let config = part_named(&all, PRUSA_CONFIG_PART).unwrap();
        for line in [
            "; fill_density = 100%",
            "; fill_pattern = rectilinear",
            "; layer_height = 0.2",
            "; first_layer_height = 0.2",
            "; skirt_distance = 2",
        ] {
            assert!(config.lines().any(|l| l == line), "{line} in {config}");
        }
        let object = part_named(&all, PRUSA_MODEL_CONFIG_PART).unwrap();
        assert!(
            object.contains(r#"key="fill_density" value="100%""#),
            "{object}"
        );
        assert!(
            !object.contains("first_layer_height"),
            "not an object setting: {object}"
        );
        // The volume spans every triangle of the one mesh.
        let model = part_named(&all, "3D/3dmodel.model").unwrap();
        let triangles = model.matches("<triangle ").count();
        assert!(
            object.contains(&format!(r#"lastid="{}""#, triangles - 1)),
            "{object}"
        );
        assert!(part_named(&all, PRUSA_PAUSE_PART).is_some());
        // Bambu Studio's and OrcaSlicer's object 1, the model's one object.
        let bambu = part_named(&all, BAMBU_MODEL_CONFIG_PART).unwrap();
        for entry in [
            r#"<object id="1">"#,
            r#"<metadata key="sparse_infill_density" value="100%"/>"#,
            r#"<metadata key="sparse_infill_pattern" value="zig-zag"/>"#,
            r#"<metadata key="layer_height" value="0.2"/>"#,
        ] {
            assert!(bambu.contains(entry), "{entry} in {bambu}");
        }
        assert!(model.contains(r#"<object id="1" name="plate""#));
        assert!(
            !bambu.contains("initial_layer_print_height"),
            "print-wide: {bambu}"
        );
        // A laser-cut plate's 3MF carries none of it.
        let cut = parts(&sample_part(), &ExportOptions::default());
        assert!(part_named(&cut, PRUSA_CONFIG_PART).is_none());
        assert!(part_named(&cut, PRUSA_MODEL_CONFIG_PART).is_none());
        assert!(part_named(&cut, BAMBU_MODEL_CONFIG_PART).is_none());
    }

    #[test]
    fn the_build_item_stands_on_the_bed_turned_as_it_fits() {
        // The sample is 60 × 160 mm: on a 170 × 100 bed only turned.
        let part = printed_sample_part();
        let options = ExportOptions {
            bed: Some(Bed {
                name: "test".into(),
                size_mm: [170.0, 100.0],
                margin_mm: 3.0,
            }),
            ..ExportOptions::default()
        };
        let all = parts(&part, &options);
        let model = part_named(&all, "3D/3dmodel.model").unwrap();
        let at = model.find("transform=\"").unwrap() + 11;
        let m: Vec<f64> = model[at..model[at..].find('"').unwrap() + at]
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(m.len(), 12);
        // Turned a quarter: x' = −y, y' = x; bottom face on the bed.
        assert!(m[0].abs() < 1e-9 && (m[1] - 1.0).abs() < 1e-9 && (m[3] + 1.0).abs() < 1e-9);
        assert!((m[11] - part.thickness_mm / 2.0).abs() < 1e-9);
        // The outline's turned box is centred on the bed.
        let bb = part.bbox();
        let xs = [-bb[1] + m[9], -bb[3] + m[9]];
        let ys = [bb[0] + m[10], bb[2] + m[10]];
        assert!(((xs[0] + xs[1]) / 2.0 - 85.0).abs() < 1e-6, "{xs:?}");
        assert!(((ys[0] + ys[1]) / 2.0 - 50.0).abs() < 1e-6, "{ys:?}");
        // Without a bed, the part as drawn.
        let plain = parts(&part, &ExportOptions::default());
        assert!(part_named(&plain, "3D/3dmodel.model")
            .unwrap()
            .contains(r#"<item objectid="1"/>"#));
    }
}
