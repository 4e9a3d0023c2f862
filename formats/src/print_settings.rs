//! The slicer settings a printed plate's mass properties assume, stated once
//! for the 3MF, the sheet and the report.
//!
//! heft's mass properties take the filament's density for the whole plate:
//! that holds only for a solid print (100 % infill) in the layers the cavity
//! heights were laid out on (the pause falls on a layer boundary only for
//! those). PrusaSlicer's default pattern (gyroid in its profiles, stars in
//! its built-in defaults) refuses 100 %; rectilinear takes it. The skirt is
//! drawn close to the part so that a plate that fills the bed keeps its
//! skirt on it.
//!
//! # Units
//! mm, percent.

use crate::Printed;

/// Infill a solid plate needs, percent.
pub const INFILL_PERCENT: u32 = 100;
/// Infill pattern that accepts 100 % in PrusaSlicer (its key's value).
pub const INFILL_PATTERN: &str = "rectilinear";
/// The same pattern by Bambu Studio's and OrcaSlicer's name.
pub const BAMBU_INFILL_PATTERN: &str = "zig-zag";
/// Skirt distance from the part, mm (PrusaSlicer's default is 6).
pub const SKIRT_DISTANCE_MM: f64 = 2.0;

/// One setting: where each slicer keeps it, its value and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// PrusaSlicer's key (`Metadata/Slic3r_PE.config`, and per object in
    /// `Metadata/Slic3r_PE_model.config` where `per_object`).
    pub prusa_key: &'static str,
    /// Bambu Studio's and OrcaSlicer's name of the same setting.
    pub bambu_key: &'static str,
    /// Whether the slicers take it per object (else only for the print).
    pub per_object: bool,
    /// The value as PrusaSlicer writes it, e.g. `100%`, `0.2`.
    pub value: String,
    /// The value as Bambu Studio and OrcaSlicer write it (their pattern
    /// names differ: PrusaSlicer's rectilinear is their zig-zag).
    pub bambu_value: String,
    /// What it is, as the sheet and the report name it.
    pub label: &'static str,
}

impl Setting {
    /// Bambu Studio's and OrcaSlicer's key, with their value when it is
    /// not PrusaSlicer's, e.g. `sparse_infill_pattern (zig-zag)`.
    pub fn bambu_name(&self) -> String {
        if self.bambu_value == self.value {
            self.bambu_key.to_string()
        } else {
            format!("{} ({})", self.bambu_key, self.bambu_value)
        }
    }
}

/// Formats a height the way the slicers' configs write it: no trailing
/// zeros (`0.2`, `0.15`).
fn height(mm: f64) -> String {
    let s = format!("{mm:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// The settings a printed plate is sliced with, in the order the sheet
/// lists them.
pub fn settings(p: &Printed) -> Vec<Setting> {
    vec![
        Setting {
            prusa_key: "fill_density",
            bambu_key: "sparse_infill_density",
            per_object: true,
            value: format!("{INFILL_PERCENT}%"),
            bambu_value: format!("{INFILL_PERCENT}%"),
            label: "infill",
        },
        Setting {
            prusa_key: "fill_pattern",
            bambu_key: "sparse_infill_pattern",
            per_object: true,
            value: INFILL_PATTERN.to_string(),
            bambu_value: BAMBU_INFILL_PATTERN.to_string(),
            label: "infill pattern",
        },
        Setting {
            prusa_key: "layer_height",
            bambu_key: "layer_height",
            per_object: true,
            value: height(p.layer_height_mm),
            bambu_value: height(p.layer_height_mm),
            label: "layer height, mm",
        },
        Setting {
            prusa_key: "first_layer_height",
            bambu_key: "initial_layer_print_height",
            per_object: false,
            value: height(p.first_layer_height_mm),
            bambu_value: height(p.first_layer_height_mm),
            label: "first layer height, mm",
        },
        Setting {
            prusa_key: "skirt_distance",
            bambu_key: "skirt_distance",
            per_object: false,
            value: height(SKIRT_DISTANCE_MM),
            bambu_value: height(SKIRT_DISTANCE_MM),
            label: "skirt distance, mm",
        },
    ]
}

/// The settings in one line, e.g. `infill 100%, rectilinear; layers 0.2 mm
/// (first 0.2 mm)`.
pub fn summary(p: &Printed) -> String {
    format!(
        "infill {INFILL_PERCENT}% {INFILL_PATTERN}, layers {} mm (first {} mm)",
        height(p.layer_height_mm),
        height(p.first_layer_height_mm)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heights_are_written_as_the_slicers_write_them() {
        assert_eq!(height(0.2), "0.2");
        assert_eq!(height(0.15), "0.15");
        assert_eq!(height(2.0), "2");
    }

    #[test]
    fn the_settings_name_the_solid_print_and_the_layers() {
        let p = crate::tests::printed_sample_part().printed.unwrap();
        let s = settings(&p);
        let get = |k: &str| s.iter().find(|x| x.prusa_key == k).unwrap().value.clone();
        assert_eq!(get("fill_density"), "100%");
        assert_eq!(get("fill_pattern"), "rectilinear");
        assert_eq!(get("layer_height"), "0.2");
        assert_eq!(get("first_layer_height"), "0.2");
        assert!(summary(&p).contains("100% rectilinear"));
    }
}
