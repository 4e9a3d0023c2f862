//! Printer beds as data: the built-ins of `templates/printers.toml` plus any
//! from a user's TOML file, for the bed check of printed plates.
//!
//! # Units
//! `bed_mm`, `height_mm` in mm.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The built-in printers, embedded at compile time.
pub const BUILTIN_PRINTERS_TOML: &str = include_str!("../templates/printers.toml");
/// The printer a printed plate is checked against when none is named.
pub const DEFAULT_PRINTER: &str = "prusa-mk4";
/// Largest printer file heft reads, bytes.
const MAX_FILE_BYTES: u64 = 1 << 20;
/// Largest bed side accepted, mm.
pub const MAX_BED_MM: f64 = 1e5;

/// A printer: its bed and build height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Printer {
    /// Name used on the command line, e.g. `prusa-mk4`.
    pub name: String,
    /// Printable area `[x, y]`, mm.
    pub bed_mm: [f64; 2],
    /// Build height, mm.
    pub height_mm: f64,
    /// Free text (the model names).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct PrinterFile {
    #[serde(default)]
    printer: Vec<Printer>,
}

/// Printers known to a run.
#[derive(Debug, Clone)]
pub struct Printers(pub Vec<Printer>);

impl Printers {
    /// The built-in printers.
    #[expect(
        clippy::expect_used,
        reason = "the embedded printer list is parsed by a unit test"
    )]
    pub fn builtin() -> Self {
        let file: PrinterFile = toml::from_str(BUILTIN_PRINTERS_TOML)
            .expect("templates/printers.toml is valid (tested)");
        Printers(file.printer)
    }

    /// The built-ins plus the printers of a user TOML file, which replace
    /// built-ins of the same name.
    pub fn with_user_file(path: &Path) -> Result<Self> {
        let text = crate::io::read_user_file(path, MAX_FILE_BYTES)?;
        let file: PrinterFile =
            toml::from_str(&text).map_err(|e| Error::bad_file(path, e.to_string()))?;
        let mut all = Self::builtin();
        for (i, p) in file.printer.into_iter().enumerate() {
            validate(&p)
                .map_err(|m| Error::bad_file(path, format!("printer[{i}] '{}': {m}", p.name)))?;
            all.0.retain(|x| x.name != p.name);
            all.0.push(p);
        }
        Ok(all)
    }

    /// The printer called `name`.
    pub fn get(&self, name: &str) -> Result<&Printer> {
        self.0
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "printer",
                name: name.to_owned(),
                known: self
                    .0
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}

fn validate(p: &Printer) -> std::result::Result<(), String> {
    if p.name.trim().is_empty() {
        return Err("name is empty".into());
    }
    for (field, v) in [
        ("bed_mm[0]", p.bed_mm[0]),
        ("bed_mm[1]", p.bed_mm[1]),
        ("height_mm", p.height_mm),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= MAX_BED_MM) {
            return Err(format!(
                "{field} = {v}, expected more than 0 and at most {MAX_BED_MM} mm"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_parse_and_have_the_common_beds() {
        let all = Printers::builtin();
        for p in &all.0 {
            validate(p).unwrap();
        }
        assert_eq!(all.get("prusa-mk4").unwrap().bed_mm, [250.0, 210.0]);
        assert_eq!(all.get("prusa-xl").unwrap().bed_mm, [360.0, 360.0]);
        assert_eq!(all.get("bambu-x1").unwrap().bed_mm, [256.0, 256.0]);
        assert_eq!(all.get("creality-ender-3").unwrap().bed_mm, [220.0, 220.0]);
        assert!(all.get(DEFAULT_PRINTER).is_ok());
        let e = all.get("prusa-mk9").unwrap_err().to_string();
        assert!(e.contains("prusa-mk9") && e.contains("prusa-xl"), "{e}");
    }

    #[test]
    fn a_user_file_adds_and_a_bad_one_is_named() {
        let dir = std::env::temp_dir().join(format!("heft-printers-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("p.toml");
        std::fs::write(
            &good,
            "[[printer]]\nname = \"voron-350\"\nbed_mm = [350.0, 350.0]\nheight_mm = 340.0\n",
        )
        .unwrap();
        assert_eq!(
            Printers::with_user_file(&good)
                .unwrap()
                .get("voron-350")
                .unwrap()
                .bed_mm,
            [350.0, 350.0]
        );
        let bad = dir.join("bad.toml");
        std::fs::write(
            &bad,
            "[[printer]]\nname = \"x\"\nbed_mm = [0.0, 350.0]\nheight_mm = 340.0\n",
        )
        .unwrap();
        let e = Printers::with_user_file(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.toml") && e.contains("bed_mm[0]"), "{e}");
    }
}
