//! 3MF (3D Manufacturing Format, core specification 1.3): an OPC zip with
//! `[Content_Types].xml`, `_rels/.rels` and `3D/3dmodel.model`, unit
//! millimetre. The plate is one object and every ball its own object, each
//! with a build item, so a slicer or viewer shows where the balls go.

use crate::mesh::{plate_mesh, sphere_mesh, Mesh};
use crate::{ExportOptions, Exporter, FormatError, Part};
use std::fmt::Write as _;
use std::io::{Cursor, Write};
use zip::write::SimpleFileOptions;

/// The 3MF exporter.
pub struct ThreeMf;

/// Latitude rings of a ball mesh.
const BALL_RINGS: u32 = 12;
/// Longitude segments of a ball mesh.
const BALL_SEGMENTS: u32 = 24;

const CONTENT_TYPES: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
  <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
  <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
</Types>
"#;

const RELS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
  <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
"#;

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
    s.push_str("  <metadata name=\"Application\">heft</metadata>\n  <resources>\n");
    object(
        &mut s,
        1,
        "plate",
        &plate_mesh(part, options.circle_segments)?,
    );
    for (k, b) in part.balls.iter().enumerate() {
        let mesh = sphere_mesh(
            [b.center_mm[0], b.center_mm[1], 0.0],
            b.diameter_mm / 2.0,
            BALL_RINGS,
            BALL_SEGMENTS,
        );
        object(&mut s, k + 2, &format!("ball {}", b.number), &mesh);
    }
    s.push_str("  </resources>\n  <build>\n");
    for id in 1..=part.balls.len() + 1 {
        let _ = writeln!(s, "    <item objectid=\"{id}\"/>");
    }
    s.push_str("  </build>\n</model>\n");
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
        for (name, body) in [
            ("[Content_Types].xml", CONTENT_TYPES),
            ("_rels/.rels", RELS),
            ("3D/3dmodel.model", model.as_str()),
        ] {
            zip.start_file(name, opts).map_err(enc)?;
            zip.write_all(body.as_bytes())?;
        }
        let bytes = zip.finish().map_err(enc)?.into_inner();
        w.write_all(&bytes)?;
        Ok(())
    }
}
