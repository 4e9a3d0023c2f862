//! Perceptual data for calibration: `responses.csv`, one row per trial, and
//! the kit's `controllers.csv` with each controller's mass properties.
//!
//! `responses.csv` columns (header required, order free): `participant`,
//! `controller`, `length_mm`, `width_mm`, and either `ix_g_mm2`, `iy_g_mm2`,
//! `my_g_mm` inline or nothing, in which case the features are joined from
//! `controllers.csv` (`id`, `ix_g_mm2`, `iy_g_mm2`, `my_g_mm`, …) by
//! controller id. Optional columns: `start` (min/max), `repetition`,
//! `source` (`synthetic…` marks simulated data), `status` (a study's: rows
//! other than `ok`, timed out or skipped, are left out and counted), and
//! `offset_mm`, the felt
//! lateral offset of the centre of mass of an asymmetric kit's controller,
//! with its `mx_g_mm` inline or in `controllers.csv`. Extra columns are
//! ignored.
//!
//! # Units
//! mm, g·mm², g·mm.

use crate::error::{Error, Result};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Largest CSV file heft reads, bytes.
pub const MAX_CSV_BYTES: u64 = 64 << 20;
/// Most trials heft reads.
pub const MAX_TRIALS: usize = 1_000_000;

/// One trial: a participant's report of one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Line in the CSV file (1 = header).
    pub line: usize,
    /// Participant id.
    pub participant: String,
    /// Controller id.
    pub controller: String,
    /// `[I_x g·mm², I_y g·mm², M_y g·mm]`.
    pub features: [f64; 3],
    /// Reported `[length_mm, width_mm]`.
    pub size_mm: [f64; 2],
    /// The reported lateral offset and the controller's `M_x`, when the
    /// data has an `offset_mm` column.
    pub offset: Option<OffsetResponse>,
}

/// A reported lateral offset of the centre of mass with its controller's
/// lateral static moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffsetResponse {
    /// `M_x`, g·mm.
    pub mx_g_mm: f64,
    /// The felt offset, mm (`+x`).
    pub offset_mm: f64,
}

/// A data set of trials.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The trials.
    pub trials: Vec<Trial>,
    /// The responses file.
    pub source: PathBuf,
    /// SHA-256 of the responses file, hex.
    pub sha256: String,
    /// True when the data is marked synthetic (a `source` column starting with `synthetic`).
    pub synthetic: bool,
    /// Rows left out because their `status` is not `ok` (timed out,
    /// skipped: a study's data file).
    pub excluded: usize,
}

impl Dataset {
    /// Distinct participants.
    pub fn participants(&self) -> usize {
        self.trials
            .iter()
            .map(|t| &t.participant)
            .collect::<BTreeSet<_>>()
            .len()
    }
    /// Distinct controllers, sorted.
    pub fn controllers(&self) -> Vec<String> {
        self.trials
            .iter()
            .map(|t| t.controller.clone())
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect()
    }
}

fn reader(path: &Path) -> Result<(csv::Reader<std::io::Cursor<Vec<u8>>>, String)> {
    let meta =
        std::fs::metadata(path).map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
    if meta.len() > MAX_CSV_BYTES {
        return Err(Error::bad_file(
            path,
            format!(
                "file is {} bytes, more than the {MAX_CSV_BYTES} heft reads",
                meta.len()
            ),
        ));
    }
    let bytes =
        std::fs::read(path).map_err(|e| Error::bad_file(path, format!("cannot read: {e}")))?;
    let hash: String = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    Ok((
        csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(std::io::Cursor::new(bytes)),
        hash,
    ))
}

fn columns(
    rdr: &mut csv::Reader<std::io::Cursor<Vec<u8>>>,
    path: &Path,
) -> Result<BTreeMap<String, usize>> {
    let h = rdr
        .headers()
        .map_err(|e| Error::bad_file(path, format!("header: {e}")))?;
    Ok(h.iter()
        .enumerate()
        .map(|(i, n)| (n.to_string(), i))
        .collect())
}

fn need(cols: &BTreeMap<String, usize>, name: &str, path: &Path) -> Result<usize> {
    cols.get(name).copied().ok_or_else(|| {
        Error::bad_file(
            path,
            format!(
                "missing column '{name}' (header has: {})",
                cols.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        )
    })
}

fn number(
    rec: &csv::StringRecord,
    col: usize,
    name: &str,
    line: usize,
    path: &Path,
) -> Result<f64> {
    let s = rec.get(col).unwrap_or("");
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| {
            Error::bad_file(
                path,
                format!("line {line}, column {name}: '{s}' is not a number"),
            )
        })
}

/// Reads `controllers.csv`: id → features.
pub fn load_controllers(path: &Path) -> Result<BTreeMap<String, [f64; 3]>> {
    Ok(read_controllers(path)?.0)
}

/// The controllers table: id → features, and id → `M_x` when the file has
/// the optional `mx_g_mm` column (an asymmetric kit's).
type ControllerTable = (BTreeMap<String, [f64; 3]>, Option<BTreeMap<String, f64>>);

/// Reads `controllers.csv` in one pass: its features and its `M_x`.
fn read_controllers(path: &Path) -> Result<ControllerTable> {
    let (features, mx, _) = read_kit_table(path)?;
    Ok((features, mx))
}

/// A kit's `controllers.csv` in one pass: id → features, id → `M_x` (when
/// the file has `mx_g_mm`) and id → mass, g (when it has `mass_g`).
pub type KitTable = (
    BTreeMap<String, [f64; 3]>,
    Option<BTreeMap<String, f64>>,
    Option<BTreeMap<String, f64>>,
);

/// Reads a kit's `controllers.csv`: its features, `M_x` and masses.
pub fn read_kit_table(path: &Path) -> Result<KitTable> {
    let (mut rdr, _) = reader(path)?;
    let cols = columns(&mut rdr, path)?;
    let (id, ix, iy, my) = (
        need(&cols, "id", path)?,
        need(&cols, "ix_g_mm2", path)?,
        need(&cols, "iy_g_mm2", path)?,
        need(&cols, "my_g_mm", path)?,
    );
    let mx_col = cols.get("mx_g_mm").copied();
    let mass_col = cols.get("mass_g").copied();
    let mut out = BTreeMap::new();
    let mut mx = mx_col.map(|_| BTreeMap::new());
    let mut mass = mass_col.map(|_| BTreeMap::new());
    for (k, rec) in rdr.records().enumerate() {
        let line = k + 2;
        let rec = rec.map_err(|e| Error::bad_file(path, format!("line {line}: {e}")))?;
        let name = rec.get(id).unwrap_or("").to_string();
        if name.is_empty() {
            return Err(Error::bad_file(path, format!("line {line}: empty id")));
        }
        let f = [
            number(&rec, ix, "ix_g_mm2", line, path)?,
            number(&rec, iy, "iy_g_mm2", line, path)?,
            number(&rec, my, "my_g_mm", line, path)?,
        ];
        check_features(f).map_err(|m| Error::bad_file(path, format!("line {line}: {m}")))?;
        if let (Some(c), Some(table)) = (mx_col, mx.as_mut()) {
            table.insert(name.clone(), lateral_moment(&rec, c, line, path)?);
        }
        if let (Some(c), Some(table)) = (mass_col, mass.as_mut()) {
            let m = number(&rec, c, "mass_g", line, path)?;
            if !(m > 0.0 && m <= 1e7) {
                return Err(Error::bad_file(
                    path,
                    format!(
                        "line {line}: mass_g = {}: expected more than 0 and at most 10000000 g",
                        crate::parse::show(m)
                    ),
                ));
            }
            table.insert(name.clone(), m);
        }
        if out.insert(name.clone(), f).is_some() {
            return Err(Error::bad_file(
                path,
                format!("line {line}: controller '{name}' appears twice"),
            ));
        }
        if out.len() > MAX_TRIALS {
            return Err(Error::bad_file(
                path,
                format!("more than {MAX_TRIALS} controllers"),
            ));
        }
    }
    Ok((out, mx, mass))
}

/// The `mx_g_mm` of record `rec` (column `col`, line `line`), at most
/// [`MAX_STATIC_MOMENT_G_MM`] either way.
fn lateral_moment(rec: &csv::StringRecord, col: usize, line: usize, path: &Path) -> Result<f64> {
    let v = number(rec, col, "mx_g_mm", line, path)?;
    if v.abs() > MAX_STATIC_MOMENT_G_MM {
        return Err(Error::bad_file(
            path,
            format!(
                "line {line}: mx_g_mm = {}: a static moment must be at most {} g·mm either way",
                crate::parse::show(v),
                crate::parse::show(MAX_STATIC_MOMENT_G_MM)
            ),
        ));
    }
    Ok(v)
}

/// Largest perceived size accepted in responses, mm (100 m).
pub const MAX_SIZE_MM: f64 = 1e5;
/// Largest moment of inertia accepted, g·mm² (a 10 kg object at 10 m).
pub const MAX_INERTIA_G_MM2: f64 = 1e12;
/// Largest static moment accepted in magnitude, g·mm.
pub const MAX_STATIC_MOMENT_G_MM: f64 = 1e11;

/// Checks a controller's `[ix, iy, my]`: moments of inertia positive and at
/// most [`MAX_INERTIA_G_MM2`], the static moment at most
/// [`MAX_STATIC_MOMENT_G_MM`] either way.
fn check_features(f: [f64; 3]) -> std::result::Result<(), String> {
    let show = crate::parse::show;
    for (v, name) in [(f[0], "ix_g_mm2"), (f[1], "iy_g_mm2")] {
        if !(v > 0.0 && v <= MAX_INERTIA_G_MM2) {
            return Err(format!(
                "{name} = {}: a moment of inertia must be more than 0 and at most {} g·mm²",
                show(v),
                show(MAX_INERTIA_G_MM2)
            ));
        }
    }
    if f[2].abs() > MAX_STATIC_MOMENT_G_MM {
        return Err(format!(
            "my_g_mm = {}: a static moment must be at most {} g·mm either way",
            show(f[2]),
            show(MAX_STATIC_MOMENT_G_MM)
        ));
    }
    Ok(())
}

/// Where a response's mass properties come from.
enum FeatureSource {
    /// The columns of `ix_g_mm2`, `iy_g_mm2`, `my_g_mm` in the responses.
    Inline([usize; 3]),
    /// The controllers table and the file it was read from.
    Joined(ControllerTable, std::path::PathBuf),
}

/// The columns of the three features, `[I_x, I_y, M_y]`.
pub(crate) const FEATURE_COLUMNS: [&str; 3] = ["ix_g_mm2", "iy_g_mm2", "my_g_mm"];

/// Where a response's offset and its controller's `M_x` are read: the
/// `offset_mm` column, and `mx_g_mm` inline or from the controllers file.
struct OffsetColumns<'a> {
    offset: Option<usize>,
    mx_inline: Option<usize>,
    mx_table: Option<&'a BTreeMap<String, f64>>,
}

impl<'a> OffsetColumns<'a> {
    /// The columns of a responses file `path` whose features come from `table`.
    fn of(cols: &BTreeMap<String, usize>, table: &'a FeatureSource, path: &Path) -> Result<Self> {
        let offset = cols.get("offset_mm").copied();
        let mx_inline = cols.get("mx_g_mm").copied();
        let mx_table = match (table, offset, mx_inline) {
            (FeatureSource::Joined((_, mx), tp), Some(_), None) => Some(mx.as_ref().ok_or_else(|| {
                Error::bad_file(
                    path,
                    format!("has an offset_mm column but neither it nor {} has mx_g_mm, the controllers' lateral static moments", tp.display()),
                )
            })?),
            (FeatureSource::Inline(_), Some(_), None) => {
                return Err(Error::bad_file(
                    path,
                    "has an offset_mm column but no mx_g_mm column, the controllers' lateral static moments",
                ))
            }
            _ => None,
        };
        Ok(OffsetColumns {
            offset,
            mx_inline,
            mx_table,
        })
    }

    /// The offset of record `rec` (line `line`) of `controller`, when the
    /// file has the column.
    fn read(
        &self,
        rec: &csv::StringRecord,
        controller: &str,
        line: usize,
        path: &Path,
    ) -> Result<Option<OffsetResponse>> {
        let Some(oc) = self.offset else {
            return Ok(None);
        };
        let offset_mm = number(rec, oc, "offset_mm", line, path)?;
        if offset_mm.abs() > MAX_SIZE_MM {
            return Err(Error::bad_file(
                path,
                format!("line {line}: offset_mm = {}: an offset must be at most {MAX_SIZE_MM} mm either way", crate::parse::show(offset_mm)),
            ));
        }
        let mx_g_mm = match (self.mx_inline, self.mx_table) {
            (Some(c), _) => lateral_moment(rec, c, line, path)?,
            (None, Some(t)) => *t.get(controller).ok_or_else(|| {
                Error::bad_file(path, format!("line {line}: controller '{controller}' has no mx_g_mm in the controllers file"))
            })?,
            (None, None) => 0.0,
        };
        Ok(Some(OffsetResponse { mx_g_mm, offset_mm }))
    }
}

/// Whether record `rec` (line `line`) is a trial answered in time: its
/// `status` (column `col`, when the file has one) is `ok`; `timed_out` and
/// `skipped` are not; anything else is an error.
fn is_ok(rec: &csv::StringRecord, col: Option<usize>, line: usize, path: &Path) -> Result<bool> {
    match col.map(|c| rec.get(c).unwrap_or("")) {
        None | Some("ok") => Ok(true),
        Some("timed_out" | "skipped") => Ok(false),
        Some(other) => Err(Error::bad_file(
            path,
            format!("line {line}, column status: '{other}': expected ok, timed_out or skipped"),
        )),
    }
}

/// Why a responses file has no trial to fit.
fn no_trials(excluded: usize) -> String {
    if excluded > 0 {
        format!("no trials with status ok ({excluded} timed out or skipped)")
    } else {
        "no trials (only a header?)".to_string()
    }
}

/// Reads `responses.csv`; features inline or joined from `controllers`
/// (default: `controllers.csv` beside it).
pub fn load_responses(path: &Path, controllers: Option<&Path>) -> Result<Dataset> {
    let (mut rdr, sha256) = reader(path)?;
    let cols = columns(&mut rdr, path)?;
    let (part, ctrl, l, w) = (
        need(&cols, "participant", path)?,
        need(&cols, "controller", path)?,
        need(&cols, "length_mm", path)?,
        need(&cols, "width_mm", path)?,
    );
    let inline = FEATURE_COLUMNS.map(|c| cols.get(c).copied());
    let table = if let [Some(ix), Some(iy), Some(my)] = inline {
        FeatureSource::Inline([ix, iy, my])
    } else {
        let p = controllers
            .map(Path::to_path_buf)
            .unwrap_or_else(|| path.with_file_name("controllers.csv"));
        if !p.exists() {
            return Err(Error::bad_file(
                path,
                format!("no ix_g_mm2, iy_g_mm2, my_g_mm columns and no controllers file at {} to join them from (give the controllers file)", p.display()),
            ));
        }
        FeatureSource::Joined(read_controllers(&p)?, p)
    };
    let source = cols.get("source").copied();
    let status = cols.get("status").copied();
    let offsets = OffsetColumns::of(&cols, &table, path)?;
    let mut trials = Vec::new();
    let mut synthetic = false;
    let mut excluded = 0;
    for (k, rec) in rdr.records().enumerate() {
        let line = k + 2;
        let rec = rec.map_err(|e| Error::bad_file(path, format!("line {line}: {e}")))?;
        if trials.len() >= MAX_TRIALS {
            return Err(Error::bad_file(
                path,
                format!("more than {MAX_TRIALS} trials"),
            ));
        }
        if !is_ok(&rec, status, line, path)? {
            excluded += 1;
            continue;
        }
        let controller = rec.get(ctrl).unwrap_or("").to_string();
        let participant = rec.get(part).unwrap_or("").to_string();
        if controller.is_empty() || participant.is_empty() {
            return Err(Error::bad_file(
                path,
                format!("line {line}: empty participant or controller"),
            ));
        }
        let size_mm = [
            number(&rec, l, "length_mm", line, path)?,
            number(&rec, w, "width_mm", line, path)?,
        ];
        if size_mm.iter().any(|&v| v <= 0.0 || v > MAX_SIZE_MM) {
            return Err(Error::bad_file(
                path,
                format!(
                    "line {line}: perceived sizes must be more than 0 and at most {MAX_SIZE_MM} mm, got {} × {} mm",
                    crate::parse::show(size_mm[0]),
                    crate::parse::show(size_mm[1])
                ),
            ));
        }
        let features = match &table {
            FeatureSource::Inline([ix, iy, my]) => [
                number(&rec, *ix, "ix_g_mm2", line, path)?,
                number(&rec, *iy, "iy_g_mm2", line, path)?,
                number(&rec, *my, "my_g_mm", line, path)?,
            ],
            FeatureSource::Joined((t, _), tp) => *t.get(&controller).ok_or_else(|| {
                Error::bad_file(path, format!("line {line}: controller '{controller}' has no mass properties in {} (known: {})", tp.display(), t.keys().cloned().collect::<Vec<_>>().join(", ")))
            })?,
        };
        check_features(features).map_err(|m| Error::bad_file(path, format!("line {line}: {m}")))?;
        if let Some(s) = source {
            synthetic |= rec.get(s).unwrap_or("").starts_with("synthetic");
        }
        let offset = offsets.read(&rec, &controller, line, path)?;
        trials.push(Trial {
            line,
            participant,
            controller,
            features,
            size_mm,
            offset,
        });
    }
    if trials.is_empty() {
        return Err(Error::bad_file(path, no_trials(excluded)));
    }
    Ok(Dataset {
        trials,
        source: path.to_path_buf(),
        sha256,
        synthetic,
        excluded,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        std::fs::create_dir_all(dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn joins_features_and_reports_bad_rows() {
        let dir = std::env::temp_dir().join(format!("heft-data-{}", std::process::id()));
        write(
            &dir,
            "controllers.csv",
            "id,mass_g,ix_g_mm2,iy_g_mm2,my_g_mm\nC1,80,3e6,4e5,1.2e4\nC2,90,4e6,3e5,1.5e4\n",
        );
        let r = write(&dir, "responses.csv", "participant,controller,start,length_mm,width_mm\nP1,C1,min,300,150\nP1,C2,max,350,140\n");
        let d = load_responses(&r, None).unwrap();
        assert_eq!(d.trials.len(), 2);
        assert_eq!(d.trials[1].features, [4e6, 3e5, 1.5e4]);
        // The file's SHA-256 as `sha256sum` prints it.
        let text = std::fs::read(&r).unwrap();
        assert_eq!(text.len(), 84);
        assert_eq!(
            d.sha256,
            "f9fc39eadeb6f46e26f7731b9d42b1168896530ff518fa986a7183aeb6e218e7"
        );
        assert!(!d.synthetic);
        let cases = [
            (
                "participant,controller,length_mm\nP1,C1,300\n",
                "missing column 'width_mm'",
            ),
            (
                "participant,controller,length_mm,width_mm\nP1,C1,abc,150\n",
                "line 2, column length_mm: 'abc'",
            ),
            (
                "participant,controller,length_mm,width_mm\nP1,C9,300,150\n",
                "controller 'C9' has no mass properties",
            ),
            ("participant,controller,length_mm,width_mm\n", "no trials"),
            (
                "participant,controller,length_mm,width_mm\nP1,C1,-3,150\n",
                "more than 0",
            ),
        ];
        for (text, want) in cases {
            let p = write(&dir, "bad.csv", text);
            let e = load_responses(&p, Some(&dir.join("controllers.csv"))).unwrap_err();
            assert!(e.to_string().contains(want), "{e} lacks {want}");
            assert!(e.is_user_error());
        }
        let p = write(
            &dir.join("alone"),
            "responses.csv",
            "participant,controller,length_mm,width_mm\nP1,C1,300,150\n",
        );
        assert!(load_responses(&p, None)
            .unwrap_err()
            .to_string()
            .contains("no ix_g_mm2"));
        let p = write(&dir, "inline.csv", "participant,controller,length_mm,width_mm,ix_g_mm2,iy_g_mm2,my_g_mm,source\nP1,X,300,150,3e6,4e5,1e4,synthetic seed=1\n");
        let d = load_responses(&p, None).unwrap();
        assert!(d.synthetic);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
