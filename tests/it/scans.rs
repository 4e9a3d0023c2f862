//! Models as people bring them: scans with holes, slivers in the handle,
//! parts apart from the object, handles that are not elongated, repeated
//! OBJ groups. Each input is generated here.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;
use clipper2::{EndType, FillRule, JoinType, Milli, Paths};
use common::meshes::*;
use common::*;
use heft::geometry::AreaMoments;
use heft::import::from_model::{target_from_model, HandleSpec};
use heft::import::model::{MeshPart, Model3};
use heft::import::sample::{spoon, to_binary_stl, ScanOptions};
use heft::import::silhouette::filled_outline;

fn write(dir: &std::path::Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn grip() -> HandleSpec {
    HandleSpec::Named("Grip".into())
}

/// A closed box projects to its rectangle: its sides project to segments
/// and cover nothing, top and bottom cover it.
#[test]
fn a_closed_box_projects_to_its_rectangle() {
    let (v, t) = cuboid([-10.0, 0.0, -2.0], [10.0, 50.0, 2.0]);
    let points: Vec<[f64; 2]> = v.iter().map(|p| [p[0], p[1]]).collect();
    let s = filled_outline(&points, &t, &[], &[]).unwrap();
    assert_eq!(s.rings.len(), 1);
    assert_eq!(s.projected, 4);
    let area = AreaMoments::of_ring(&s.rings[0]).area_mm2;
    assert!((area - 1000.0).abs() < 0.05, "{area}");
}

/// A sliver in the grip (76 mm long, 2e-6 mm high: area 7.6e-5 mm², far
/// above any absolute threshold) reached 45 mm past the grip's end, and its
/// corners made the handle 30 × 145 and the target shorter.
#[test]
fn regression_a_sliver_in_the_grip_leaves_the_handle_and_target_true() {
    let dir = temp_dir("sliver");
    let mut s = sword(false);
    let part = &mut s.parts[0];
    let n = u32::try_from(part.1.len()).unwrap();
    part.1
        .extend([[0.0, -50.0, 0.0], [0.0, -126.0, 0.0], [0.0, -88.0, 2e-6]].map(to_model));
    part.2.push([n, n + 1, n + 2]);
    let p = write(&dir, "sliver.obj", obj(&s, 1.0).as_bytes());
    let m = Model3::load(&p, None).unwrap();
    assert!(
        m.warnings.iter().any(|w| w.contains("1 degenerate")),
        "{:?}",
        m.warnings
    );
    let t = target_from_model(&m, &grip(), 1.0, None, "sliver").unwrap();
    let h = t.outline.handle;
    assert!(
        (h.width_mm - 30.0).abs() < 1e-6 && (h.length_mm - 100.0).abs() < 1e-6,
        "{h:?}"
    );
    assert!((t.size.length_mm - 666.0).abs() < 0.01, "{:?}", t.size);
}

/// Area of the parts of `a` outside `b`, mm².
fn outside_mm2(a: &Paths<Milli>, b: &Paths<Milli>) -> f64 {
    a.to_clipper_subject()
        .add_clip(b.clone())
        .difference(FillRule::NonZero)
        .unwrap()
        .signed_area()
}

fn paths(rings: &[Vec<[f64; 2]>]) -> Paths<Milli> {
    Paths::from(
        rings
            .iter()
            .map(|r| r.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>())
            .collect::<Vec<_>>(),
    )
}

/// The filled union by another road: every projected triangle at once,
/// wound counter-clockwise, closed by 0.01 mm (round joins), holes dropped
/// until none is left.
fn reference(m: &Model3) -> Paths<Milli> {
    let tris: Vec<Vec<[f64; 2]>> = m
        .triangles
        .iter()
        .map(|t| {
            let mut c = t
                .map(|i| [m.positions[i as usize][0], m.positions[i as usize][1]])
                .to_vec();
            let cross = (c[1][0] - c[0][0]) * (c[2][1] - c[0][1])
                - (c[1][1] - c[0][1]) * (c[2][0] - c[0][0]);
            if cross < 0.0 {
                c.swap(1, 2);
            }
            c
        })
        .collect();
    let mut u = paths(&tris)
        .inflate(0.01, JoinType::Round, EndType::Polygon, 2.0)
        .to_clipper_subject()
        .add_clip(Paths::<Milli>::new(vec![]))
        .union(FillRule::NonZero)
        .unwrap();
    for _ in 0..8 {
        let outer: Paths<Milli> = u
            .iter()
            .filter(|p| p.signed_area() > 0.0)
            .cloned()
            .collect();
        let holes = outer.len() < u.len();
        u = outer
            .to_clipper_subject()
            .add_clip(Paths::<Milli>::new(vec![]))
            .union(FillRule::NonZero)
            .unwrap();
        if !holes {
            break;
        }
    }
    u.inflate(-0.01, JoinType::Round, EndType::Polygon, 2.0)
}

/// A spoon scan with half or three quarters of its triangles missing gave
/// "outline intersects itself", blaming the file, at 1.3 and 5.9 GB: now a
/// valid outline, and the same as every triangle unioned at once.
#[test]
fn regression_holey_scans_give_a_valid_outline_near_the_exact_union() {
    let dir = temp_dir("holey");
    for missing in [0.5, 0.75] {
        let scan = spoon(&ScanOptions {
            triangles: 40_000,
            missing,
            ..ScanOptions::default()
        });
        let p = write(&dir, &format!("spoon-{missing}.stl"), &to_binary_stl(&scan));
        let m = Model3::load(&p, None).unwrap();
        let points: Vec<[f64; 2]> = m.positions.iter().map(|q| [q[0], q[1]]).collect();
        let ours = filled_outline(&points, &m.triangles, &[], &[]).unwrap();
        let ring = &ours.rings[0];
        let area = AreaMoments::of_ring(ring).area_mm2;
        let exact = reference(&m);
        let exact_area = exact.signed_area();
        // Both close by 0.01 mm, ours with squares: it stands out by up to
        // 0.0042 mm along diagonal edges and cuts sharp concave corners at
        // up to 0.02 mm (`heft::import::silhouette`); measured on the
        // boundary's length, on average.
        let ours_paths = paths(std::slice::from_ref(ring));
        let perimeter: f64 = (0..ring.len())
            .map(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                (b[0] - a[0]).hypot(b[1] - a[1])
            })
            .sum();
        let outside = outside_mm2(&ours_paths, &exact);
        let missed = outside_mm2(&exact, &ours_paths);
        assert!(
            outside < 0.005 * perimeter,
            "{missing}: {outside} mm² outside"
        );
        assert!(missed < 0.02 * perimeter, "{missing}: {missed} mm² missed");
        assert!(
            (area - exact_area).abs() / exact_area < 0.01,
            "{area} vs {exact_area}"
        );
        // Through the whole import, the outline is a target.
        let spec = HandleSpec::model_frame();
        let t = target_from_model(&m, &spec, 1.0, None, "spoon").unwrap();
        assert!((t.size.length_mm - 240.0).abs() < 1.0, "{:?}", t.size);
    }
}

/// The sizes (a 324,568-triangle spoon with half and three
/// quarters missing) through `heft-bench import`, each in its own process:
/// under 1 GB, the spoon's whole area.
#[test]
fn holey_scans_of_a_third_of_a_million_triangles_stay_under_a_gigabyte() {
    for missing in ["0.5", "0.75"] {
        let o = heft_bench(&["import", "--triangles", "324568", "--missing", missing]);
        let (out, err) = text(&o);
        assert!(o.status.success(), "{err}");
        // A benchmark's figures end with the load they were taken under.
        let last = out.lines().last().unwrap_or_default();
        assert!(
            last.starts_with("load average ") && last.contains(" before the run"),
            "{out}"
        );
        let row: Vec<&str> = out
            .lines()
            .find(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
            .unwrap()
            .split_whitespace()
            .collect();
        let peak_mb: f64 = row[5].parse().unwrap();
        let area: f64 = row[8].parse().unwrap();
        assert!(peak_mb < 1000.0, "{missing}: {peak_mb} MB\n{out}");
        assert!(
            (10_800.0..11_000.0).contains(&area),
            "{missing}: {area}\n{out}"
        );
    }
}

/// A wrench's ring end, apart from the rest, was dropped from the outline
/// without a word.
#[test]
fn regression_a_part_apart_from_the_object_is_a_warning_with_its_area_and_place() {
    let dir = temp_dir("apart");
    let mut s = sword(false);
    let (v, t) = cuboid([-15.0, 800.0, -3.0], [15.0, 830.0, 3.0]);
    s.parts
        .push(("Ring".into(), v.into_iter().map(to_model).collect(), t));
    let p = write(&dir, "apart.obj", obj(&s, 1.0).as_bytes());
    let m = Model3::load(&p, None).unwrap();
    let t = target_from_model(&m, &grip(), 1.0, None, "apart").unwrap();
    assert!((t.size.length_mm - 666.0).abs() < 0.01, "{:?}", t.size);
    assert_eq!(t.warnings.len(), 1, "{:?}", t.warnings);
    let w = &t.warnings[0];
    assert!(w.contains("900 mm² around (0, 815) mm"), "{w}");
}

/// A sphere named as the handle gave an arbitrary frame without a word.
#[test]
fn regression_a_handle_that_is_not_elongated_warns_that_the_frame_is_a_guess() {
    let dir = temp_dir("round-grip");
    let mut s = sword(false);
    let (v, t) = cuboid([-15.0, -15.0, -15.0], [15.0, 15.0, 15.0]);
    s.parts[0] = ("Grip".into(), v.into_iter().map(to_model).collect(), t);
    // The guard and blade start at the cube's top.
    for part in &mut s.parts[1..] {
        for p in &mut part.1 {
            p[0] -= 35.0;
        }
    }
    let p = write(&dir, "round.obj", obj(&s, 1.0).as_bytes());
    let m = Model3::load(&p, None).unwrap();
    let t = target_from_model(&m, &grip(), 1.0, None, "round").unwrap();
    assert!(
        t.warnings.iter().any(|w| w.contains("not elongated")
            && w.contains("ratio 1.00")
            && w.contains("guess")),
        "{:?}",
        t.warnings
    );
}

/// Duplicates across repeated OBJ `g` blocks of one name were not counted
/// (6 where the same soup as STL counted 360): the counts are the format's
/// no longer.
#[test]
fn regression_duplicates_count_the_same_in_every_format() {
    let dir = temp_dir("dups");
    let (v, t) = cuboid([-15.0, -50.0, -12.5], [15.0, 50.0, 12.5]);
    let mut text = String::new();
    for p in &v {
        text += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for _ in 0..4 {
        text += "g grip\n";
        for f in &t {
            text += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
        }
    }
    let obj_model = Model3::load(&write(&dir, "d.obj", text.as_bytes()), None).unwrap();
    let soup = Soup {
        parts: (0..4)
            .map(|_| ("grip".to_string(), v.clone(), t.clone()))
            .collect(),
    };
    let stl_model = Model3::load(&write(&dir, "d.stl", &stl_binary(&soup)), None).unwrap();
    for m in [&obj_model, &stl_model] {
        assert!(
            m.warnings
                .iter()
                .any(|w| w.contains("0 degenerate and 36 duplicate of its 48 triangles")),
            "{:?}",
            m.warnings
        );
    }
}

/// A sword whose blade mesh is also placed by `extra` more nodes, each
/// moved by a few millimetres, and one `dag` node of `dag` children each
/// holding `dag` instances of the guard: the instanced scenes of
/// marketplaces.
fn instanced_glb(extra: usize, dag: usize) -> Vec<u8> {
    let (mut json, bin) = gltf_parts(&sword(false));
    let nodes = json["nodes"].as_array_mut().unwrap();
    let base = nodes.len();
    for k in 0..extra {
        let d = (k % 50) as f64 * 0.002;
        nodes.push(serde_json::json!({"mesh": 2, "translation": [d, 0.0, 0.0]}));
    }
    let mut roots: Vec<usize> = (0..base + extra).collect();
    if dag > 0 {
        let mids: Vec<usize> = (0..dag).map(|m| nodes.len() + m).collect();
        for m in 0..dag {
            let d = m as f64 * 0.0001;
            nodes.push(serde_json::json!({"translation": [d, 0.0, 0.0]}));
        }
        // Every middle node holds the same `dag` leaves, each the guard.
        let mut kids = Vec::new();
        for k in 0..dag {
            kids.push(nodes.len());
            let d = k as f64 * 0.0001;
            nodes.push(serde_json::json!({"mesh": 1, "translation": [0.0, d, 0.0]}));
        }
        for &m in &mids {
            nodes[m]["children"] = serde_json::json!(kids);
        }
        let top = nodes.len();
        nodes.push(serde_json::json!({"children": mids}));
        roots.retain(|&r| r < base + extra);
        roots.push(top);
    }
    json["scenes"][0]["nodes"] = serde_json::json!(roots);
    glb_of(&json, bin)
}

/// An OBJ soup: a box at the origin and `n` coincident triangles 5 m
/// away.
fn far_soup(n: usize) -> String {
    let (v, t) = cuboid([-15.0, -50.0, -12.5], [15.0, 50.0, 12.5]);
    let mut text = String::new();
    for p in &v {
        text += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    text += "v 5000 0 0\nv 5010 0 0\nv 5000 10 0\n";
    for f in &t {
        text += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    for k in 0..n {
        // The same corners, in turn wound both ways.
        text += if k % 2 == 0 {
            "f 9 10 11\n"
        } else {
            "f 9 11 10\n"
        };
    }
    text
}

/// Instanced scenes took 58 s (5,000 instances of one mesh) and over 240 s
/// (a 314 × 314 node DAG, 98,596 instances): now each is answered. The
/// `heft-bench`-style timing is in the README; here they must finish.
#[test]
fn regression_instanced_scenes_are_answered() {
    let dir = temp_dir("instanced");
    for (extra, dag, ok) in [(5000, 0, true), (0, 314, false)] {
        let p = write(
            &dir,
            &format!("i-{extra}-{dag}.glb"),
            &instanced_glb(extra, dag),
        );
        let out = dir.join(format!("o-{extra}-{dag}"));
        let o = design_grip_model(&p, &out);
        let (_, err) = text(&o);
        // The DAG's guards pile up into a block around the grip (the handle
        // in the middle of the object): refused as the user's, exit 2.
        assert_eq!(
            o.status.code(),
            Some(if ok { 0 } else { 2 }),
            "{extra} {dag}: {err}"
        );
        if !ok {
            assert!(
                err.contains("toward +y") && err.contains("dynamic-touch-prior (power)"),
                "{err}"
            );
        }
    }
}

/// `m` with every copy of its parts written out as triangles of their own
/// (each copy a part of the same names, placed once): the soup a reader
/// that does not keep instances would make.
fn flattened(m: &Model3) -> Model3 {
    let mut flat = Model3 {
        positions: m.positions.clone(),
        triangles: m.triangles.clone(),
        parts: m
            .parts
            .iter()
            .map(|p| MeshPart::new(p.names.clone(), p.triangles.clone()))
            .collect(),
        mm_per_unit: m.mm_per_unit,
        warnings: vec![],
    };
    for part in &m.parts {
        for d in &part.copies_mm {
            let first = flat.triangles.len();
            for &t in &part.triangles {
                let base = u32::try_from(flat.positions.len()).unwrap();
                for i in m.triangles[t] {
                    let p = m.positions[i as usize];
                    flat.positions.push([p[0] + d[0], p[1] + d[1], p[2] + d[2]]);
                }
                flat.triangles.push([base, base + 1, base + 2]);
            }
            let own = (first..flat.triangles.len()).collect();
            flat.parts.push(MeshPart::new(part.names.clone(), own));
        }
    }
    flat
}

/// A glTF mesh placed by many nodes that only move it is read once, with
/// its copies: the target, the handle frame and the counts are those of
/// the soup with every instance written out, whichever part is the handle
/// (the grip, placed once, or the blade's mesh, placed 40 more times).
#[test]
fn an_instanced_scene_gives_the_target_of_its_written_out_soup() {
    let dir = temp_dir("instanced-flat");
    let p = write(&dir, "i.glb", &instanced_glb(40, 12));
    let m = Model3::load(&p, None).unwrap();
    let copies: Vec<usize> = m.parts.iter().map(|p| p.copies_mm.len()).collect();
    assert!(copies.contains(&143) && copies.contains(&39), "{copies:?}");
    let flat = flattened(&m);
    assert_eq!(flat.triangles.len(), m.placed_triangle_count());
    assert_eq!(flat.placed_triangle_count(), m.placed_triangle_count());
    for spec in [grip(), HandleSpec::Named("BladeMesh".into())] {
        let a = target_from_model(&m, &spec, 1.0, None, "instanced").unwrap();
        let b = target_from_model(&flat, &spec, 1.0, None, "flat").unwrap();
        for k in 0..3 {
            assert!(
                (a.frame.origin[k] - b.frame.origin[k]).abs() < 1e-9,
                "{spec:?}"
            );
            for j in 0..3 {
                assert!(
                    (a.frame.axes[k][j] - b.frame.axes[k][j]).abs() < 1e-9,
                    "{spec:?}"
                );
            }
        }
        let (ha, hb) = (a.outline.handle, b.outline.handle);
        assert!(
            (ha.width_mm - hb.width_mm).abs() < 1e-5 && (ha.length_mm - hb.length_mm).abs() < 1e-5,
            "{spec:?}: {ha:?} {hb:?}"
        );
        assert_eq!(a.projected_triangles, b.projected_triangles, "{spec:?}");
        let (ra, rb) = (
            paths(std::slice::from_ref(&a.outline.ring)),
            paths(std::slice::from_ref(&b.outline.ring)),
        );
        let apart = outside_mm2(&ra, &rb) + outside_mm2(&rb, &ra);
        let area = AreaMoments::of_ring(&b.outline.ring).area_mm2;
        assert!(apart < 1e-6 * area, "{spec:?}: {apart} mm² apart of {area}");
        assert!(
            (a.size.length_mm - b.size.length_mm).abs() < 2e-3,
            "{spec:?}"
        );
        assert!((a.size.width_mm - b.size.width_mm).abs() < 2e-3, "{spec:?}");
    }
}

/// Copies of a part at one place are duplicates: the blade's mesh placed by
/// 120 nameless nodes at 50 places on 2 mm steps is one part (the named
/// blade another) with 49 copies, and the 70 copies dropped are counted as
/// their triangles (12 each). One of the 50 places is the named blade's,
/// which a copy of another part does not count against.
#[test]
fn copies_at_one_place_are_counted_as_duplicates() {
    let dir = temp_dir("instanced-dup");
    let p = write(&dir, "d.glb", &instanced_glb(120, 0));
    let m = Model3::load(&p, None).unwrap();
    let blade = m.parts.iter().find(|p| !p.copies_mm.is_empty()).unwrap();
    assert_eq!(blade.copies_mm.len(), 49, "{:?}", blade.copies_mm);
    assert_eq!(blade.triangles.len(), 12);
    let dropped = (119 - 49) * 12;
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains(&format!("0 degenerate and {dropped} duplicate"))),
        "{:?}",
        m.warnings
    );
}

/// 10,000 coincident triangles 5 m from the handle spent minutes in the
/// union before the extent check ran: refused first now.
#[test]
fn regression_a_far_soup_is_refused_before_any_union() {
    let dir = temp_dir("far-soup");
    let p = write(&dir, "far.obj", far_soup(10_000).as_bytes());
    let m = Model3::load(&p, None).unwrap();
    let spec = HandleSpec::model_frame();
    let e = target_from_model(&m, &spec, 1.0, None, "far").unwrap_err();
    assert!(e.is_user_error());
    assert!(e.to_string().contains("beyond ±3000 mm"), "{e}");
}

/// The fuzzer's seeds for instanced scenes and far soups are these
/// generators' output (regenerated by `UPDATE_GOLDEN=1`).
#[test]
fn the_fuzz_seeds_are_the_generated_scenes() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let update = std::env::var_os("UPDATE_GOLDEN").is_some();
    for (path, bytes) in [
        ("glb/instanced.glb", instanced_glb(600, 0)),
        ("obj/far-soup.obj", far_soup(2000).into_bytes()),
    ] {
        let p = root.join(path);
        if update {
            std::fs::write(&p, &bytes).unwrap();
        }
        let on_disk = std::fs::read(&p)
            .unwrap_or_else(|_| panic!("{} is missing: run UPDATE_GOLDEN=1", p.display()));
        assert!(
            on_disk == bytes,
            "{} differs: run UPDATE_GOLDEN=1",
            p.display()
        );
        assert!(bytes.len() < 64 * 1024, "{path}: {} bytes", bytes.len());
    }
}
