//! 3MF (3D Manufacturing Format, core specification 1.3): an OPC zip with
//! `[Content_Types].xml`, `_rels/.rels` and `3D/3dmodel.model`, unit
//! millimetre, holding the plate as its one object and build item. The balls
//! are not in the file: a slicer prints every object of a build, so a ball
//! there would be printed in plastic. Where they go is the sheet's and (for
//! a printed plate) the sealed cavities'.
//!
//! For a printed plate the package also carries the pause before the first
//! layer over the cavities ([`crate::Printed`]), for the slicers that read
//! one from a 3MF:
//! - PrusaSlicer: `Metadata/Prusa_Slicer_custom_gcode_per_print_z.xml`, a
//!   `code` of type 1 (pause print) at `print_z`; the G-code gets the
//!   printer profile's pause G-code (M601 on Prusa printers) with the
//!   message as M117.
//! - Bambu Studio and OrcaSlicer: `Metadata/custom_gcode_per_layer.xml`, a
//!   `layer` of type 1 (pause) at `top_z` on plate 1. Both read it only from
//!   a project they wrote themselves, so the sheet names the layer to pause
//!   at by hand.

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

const CONTENT_TYPES: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
  <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
  <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
  <Default Extension="xml" ContentType="application/xml"/>
</Types>
"#;

const RELS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
  <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
"#;

/// The message shown at the pause.
pub fn pause_message(part: &Part) -> String {
    format!(
        "heft: drop {} {} balls into their cavities, then resume",
        part.balls.len(),
        part.weight
    )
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

/// The `3D/3dmodel.model` document.
pub fn model_xml(part: &Part, options: &ExportOptions) -> Result<String, FormatError> {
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
            "The plate; {} balls ({}) are dropped into its sealed cavities when the print pauses at {:.2} mm (before layer {}).",
            part.balls.len(),
            part.weight,
            p.pause_z_mm,
            p.pause_layer
        ),
        None => format!(
            "The plate; its {} balls ({}) are not in this file (see the assembly sheet).",
            part.balls.len(),
            part.weight
        ),
    };
    let _ = writeln!(
        s,
        "  <metadata name=\"Description\">{}</metadata>",
        xml_escape(&what)
    );
    s.push_str("  <metadata name=\"Application\">heft</metadata>\n  <resources>\n");
    object(
        &mut s,
        1,
        "plate",
        &plate_mesh(part, options.circle_segments)?,
    );
    s.push_str("  </resources>\n  <build>\n    <item objectid=\"1\"/>\n  </build>\n</model>\n");
    Ok(s)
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
        let model = model_xml(part, options)?;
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
