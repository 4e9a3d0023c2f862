//! Weights other than balls. Hex nuts: an M6 design end to end (hexagonal
//! sockets on the nut's grid, its checks, every file), the mass that adds
//! up from the nuts' catalogue mass, and a user's nut read from a weights
//! file whose mistakes name their field. Shot: a fill of a printed plate's
//! sealed cavities only, its height a whole number of layers, its weighed
//! mass taken over the estimate.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common::*;
use heft_formats::SocketShape;

/// Area of the hexagon with corners on a circle of `diameter_mm`, by the
/// shoelace formula over its six corners.
fn hexagon_area_mm2(diameter_mm: f64) -> f64 {
    let r = diameter_mm / 2.0;
    let p: Vec<[f64; 2]> = (0..6)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::PI / 3.0;
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    (0..6)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % 6]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

#[test]
fn an_m6_nut_design_cuts_hexagons_on_its_grid_and_passes_its_checks() {
    let (d, report, out) = design(
        &[
            "--target-size",
            "300x160",
            "--outline",
            "paper-frame",
            "--weight",
            "nut-m6",
            "--formats",
            "dxf,svg,stl,3mf,pdf,step",
        ],
        "nut-m6",
    );
    let n = d.cut.balls.len();
    assert!(n > 0, "{report}");
    assert!(
        report.contains(&format!("  nuts       {n} × nut-m6 (2.62 g each)")),
        "{report}"
    );
    assert!(report.contains("in mdf-5.5, nut-m6 nuts"), "{report}");
    assert_eq!(d.request.options.grid.cell_size_mm, 13.0);
    // Sockets 0.1 mm wider than the nut across its 10 mm flats.
    for s in &d.cut.sockets {
        assert_eq!(s.shape, SocketShape::Hexagon);
        assert!((s.diameter_mm * 3f64.sqrt() / 2.0 - 10.1).abs() < 1e-9);
    }
    // The mass: the plate less its squares and hexagons, plus the nuts' own.
    let m = &d.controller.material;
    let outline: f64 = (0..d.controller.outline.len())
        .map(|i| {
            let (a, b) = (
                d.controller.outline[i],
                d.controller.outline[(i + 1) % d.controller.outline.len()],
            );
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0;
    let squares: f64 = d.cut.holes.iter().map(|h| h.side_mm * h.side_mm).sum();
    let hexagons = n as f64 * hexagon_area_mm2(d.cut.sockets[0].diameter_mm);
    let want = m.density_g_per_cm3 * 1e-3 * m.thickness_mm * (outline - squares - hexagons)
        + n as f64 * 2.617;
    assert!(
        (d.mass_properties.mass_g - want).abs() < 1e-9 * want,
        "{} vs {want}",
        d.mass_properties.mass_g
    );
    for f in [
        "controller.dxf",
        "controller.svg",
        "controller.stl",
        "controller.3mf",
        "assembly.pdf",
        "controller.step",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let o = heft(&["check", out.join("design.json").to_str().unwrap()]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    assert!(stdout.contains("sockets        ok"), "{stdout}");
}

#[test]
fn a_users_nut_is_read_and_a_wrong_entry_names_its_field() {
    let dir = temp_dir("user-nut");
    let file = dir.join("w.toml");
    let out = dir.join("o");
    let run = |toml: &str| {
        std::fs::write(&file, toml).unwrap();
        heft(&[
            "design",
            "--target-size",
            "300x160",
            "--weight",
            "nut-m4",
            "--materials",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let m4 = "[[weight]]\nname = \"nut-m4\"\nshape = \"hex-nut\"\nacross_flats_mm = 7.0\nthickness_mm = 3.2\nhole_mm = 3.545\n";
    // Its cell by the rule: across corners 8.08 mm plus a 1 mm web, up to 10 mm.
    let o = run(&format!("{m4}mass_g = 0.8\n"));
    assert!(o.status.success(), "{}", text(&o).1);
    let d = heft::document::Design::load(&out.join("design.json")).unwrap();
    assert_eq!(d.request.options.grid.cell_size_mm, 10.0);
    assert_eq!(d.controller.weight.hex_nut.unwrap().mass_g, 0.8);
    for (toml, needle) in [
        (m4.to_owned(), "a hex nut needs mass_g"),
        (
            format!("{m4}mass_g = 0.8\ndiameter_mm = 7.0\n"),
            "diameter_mm is not a field of a hex nut",
        ),
        (format!("{m4}mass_g = 40.0\n"), "mass_g = 40 g is"),
        (
            m4.replace("hole_mm = 3.545", "hole_mm = 6.9") + "mass_g = 0.8\n",
            "hole_mm = 6.9 mm",
        ),
    ] {
        let o = run(&toml);
        let (_, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{toml}: {stderr}");
        assert!(
            stderr.contains("w.toml") && stderr.contains(needle),
            "{toml}: {stderr}"
        );
    }
}

#[test]
fn shot_fills_a_printed_plates_cavities_to_whole_layers_only() {
    let base = [
        "--template",
        "test-320x180",
        "--max-size",
        "150x240",
        "--max-mass",
        "300",
    ];
    // A laser-cut plate has no sealed cavity: refused by the weight's flag.
    design_fails(
        &[&base[..], &["--weight", "shot-bismuth"]].concat(),
        "invalid --weight: shot-bismuth is shot, which needs a sealed cavity: mdf-5.5 is laser cut",
        "shot-laser",
    );
    let (d, report, out) = design(
        &[
            &base[..],
            &[
                "--weight",
                "shot-bismuth",
                "--material",
                "pla-100",
                "--formats",
                "3mf,pdf",
            ],
        ]
        .concat(),
        "shot-pla",
    );
    let n = d.cut.balls.len();
    assert!(n > 0, "{report}");
    assert!(
        report.contains("to fill the cavities with shot"),
        "{report}"
    );
    // 10 x 6 mm cavities from the 1.2 mm floor to 7.2 mm, the plate 8.4 mm.
    assert!((d.controller.material.thickness_mm - 8.4).abs() < 1e-9);
    assert!(d
        .cut
        .sockets
        .iter()
        .all(|s| s.shape == SocketShape::Circle && (s.diameter_mm - 10.0).abs() < 1e-12));
    let fill = 0.6 * 9.6e-3 * std::f64::consts::PI * 25.0 * 6.0;
    assert!((d.controller.weight.mass_g - fill).abs() < 1e-9);
    let o = heft(&["check", out.join("design.json").to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o).0);

    // A user's weighed fill, and a height off the layers with the two nearest.
    let dir = temp_dir("user-shot");
    let file = dir.join("w.toml");
    let entry = |h: &str, extra: &str| {
        format!("[[weight]]\nname = \"my-shot\"\nshape = \"shot-fill\"\npocket_diameter_mm = 10.0\nfill_height_mm = {h}\ndensity_g_per_cm3 = 9.6\nshot_diameter_mm = 3.8\npacking_fraction = 0.6\n{extra}")
    };
    let run = |toml: String, name: &str| {
        std::fs::write(&file, toml).unwrap();
        let args = [
            &base[..],
            &[
                "--material",
                "pla-100",
                "--weight",
                "my-shot",
                "--materials",
                file.to_str().unwrap(),
            ],
        ]
        .concat();
        (
            args.iter().map(|a| a.to_string()).collect::<Vec<_>>(),
            name.to_owned(),
        )
    };
    let (args, name) = run(entry("6.0", "mass_g = 2.5\n"), "shot-weighed");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (d, _, _) = design(&args, &name);
    assert_eq!(d.controller.weight.mass_g, 2.5);
    assert_eq!(d.controller.weight.shot_fill.unwrap().mass_g, Some(2.5));
    let (args, name) = run(entry("6.1", ""), "shot-off-layers");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    design_fails(
        &args,
        "invalid --weight: my-shot's fill_height_mm 6.1 mm is not a whole number of pla-100's 0.2 mm layers above its cavity floor",
        &name,
    );
    let (args, name) = run(
        entry("6.1", "")
            .replace("6.1", "6.0")
            .replace("packing_fraction = 0.6", "packing_fraction = 0.9"),
        "shot-packing",
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    design_fails(&args, "packing_fraction = 0.9", &name);
}
