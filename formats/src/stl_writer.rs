//! Binary STL of the plate (no balls: STL has one body and no units; heft's
//! is in millimetres). 80-byte header, triangle count, then per triangle the
//! unit normal, three vertices (little-endian `f32`) and a zero attribute.

use crate::mesh::plate_mesh;
use crate::{ExportOptions, Exporter, FormatError, Part};
use std::io::Write;

/// The STL exporter.
pub struct Stl;

impl Exporter for Stl {
    fn name(&self) -> &'static str {
        "stl"
    }
    fn file_name(&self) -> &'static str {
        "controller.stl"
    }
    fn write(
        &self,
        part: &Part,
        options: &ExportOptions,
        w: &mut dyn Write,
    ) -> Result<(), FormatError> {
        let mesh = plate_mesh(part, options.circle_segments)?;
        let mut header = [b' '; 80];
        let text = format!(
            "heft controller plate, {} {} mm, units mm",
            part.material, part.thickness_mm
        );
        let n = text.len().min(80);
        header[..n].copy_from_slice(&text.as_bytes()[..n]);
        w.write_all(&header)?;
        let count = u32::try_from(mesh.triangles.len()).map_err(|_| {
            FormatError::InvalidPart(format!("binary STL holds at most {} triangles", u32::MAX))
        })?;
        w.write_all(&count.to_le_bytes())?;
        let mut buf = Vec::with_capacity(50 * mesh.triangles.len());
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let nrm = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2])
                .sqrt()
                .max(1e-300);
            for x in nrm.iter().map(|x| x / len).chain(a).chain(b).chain(c) {
                buf.extend_from_slice(&crate::single(x).to_le_bytes());
            }
            buf.extend_from_slice(&0u16.to_le_bytes());
        }
        w.write_all(&buf)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::sample_part;

    #[test]
    fn size_matches_triangle_count() {
        let mut out = Vec::new();
        Stl.write(&sample_part(), &ExportOptions::default(), &mut out)
            .unwrap();
        let n = u32::from_le_bytes(out[80..84].try_into().unwrap()) as usize;
        assert_eq!(out.len(), 84 + 50 * n);
        assert!(n > 100);
    }
}
