use super::bending::{Bending, Restriction};
use super::loads::Loading;
use super::membrane::Membrane;
use super::mirror::Parity;
use super::*;
use crate::material::Mechanics;
use heft_formats::Part;
use nalgebra::Matrix3;

const MDF: Mechanics = Mechanics {
    youngs_modulus_mpa: 3500.0,
    bending_strength_mpa: 30.0,
    poisson_ratio: 0.25,
};

/// A strip `width × length` beyond a 20 mm handle clamped over `y ≤ 0`.
fn strip(width: f64, length: f64) -> Part {
    let (x, h) = (width / 2.0, 20.0);
    super::mesh::test_part(
        vec![[-x, -h], [x, -h], [x, length], [-x, length]],
        [-x - 1.0, -h - 1.0, x + 1.0, 0.0],
    )
}

fn only(alpha: f64, gravity: f64) -> StructureOptions {
    StructureOptions {
        load: SwingLoad {
            alpha_rad_per_s2: alpha,
            omega_rad_per_s: 0.0,
            gravity_mm_per_s2: gravity,
        },
        ..StructureOptions::default()
    }
}

/// The mean stress of the triangles whose centroids lie within 2 mm of `y`.
fn section_stress(a: &Analysis, y: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0.0);
    for k in 0..a.mesh.triangles.len() {
        if (a.mesh.centroid(k)[1] - y).abs() < 2.0 {
            s += a.stress_mpa[k] * a.mesh.area(k);
            n += a.mesh.area(k);
        }
    }
    s / n
}

#[test]
fn a_narrow_strip_bends_as_a_cantilever_beam() {
    let (b, l, t) = (20.0_f64, 200.0_f64, 5.5_f64);
    let part = strip(b, l);
    let rho_a = 0.75e-9 * t * b; // t/mm
    let ei = MDF.youngs_modulus_mpa * b * t.powi(3) / 12.0;
    let within = |got: f64, want: f64, what: &str| {
        assert!(
            (got / want - 1.0).abs() < 0.02,
            "{what}: {got} vs beam theory {want}"
        );
    };
    // Gravity alone: a uniform load q; tip q L⁴ / 8EI, M(y) = q (L − y)² / 2.
    let g = 9806.65;
    let a = analyse(&part, &MDF, 0.0, &only(0.0, g)).unwrap();
    let q = rho_a * g;
    within(
        a.structure.tip_deflection_mm,
        q * l.powi(4) / (8.0 * ei),
        "uniform tip",
    );
    within(
        a.structure.max_deflection_mm,
        q * l.powi(4) / (8.0 * ei),
        "uniform max",
    );
    let m = q * (l / 2.0).powi(2) / 2.0;
    within(
        section_stress(&a, l / 2.0),
        6.0 * m / (b * t * t),
        "uniform mid-span stress",
    );
    // The swing alone: a load rising linearly to w₀ = ρA α L; tip 11 w₀ L⁴ / 120EI.
    let alpha = 300.0;
    let a = analyse(&part, &MDF, 0.0, &only(alpha, 0.0)).unwrap();
    let w0 = rho_a * alpha * l;
    within(
        a.structure.tip_deflection_mm,
        11.0 * w0 * l.powi(4) / (120.0 * ei),
        "swing tip",
    );
    // M(y) = w₀ / (6L) (L − y)² (2L + y).
    let y = l / 2.0;
    let m = w0 / (6.0 * l) * (l - y).powi(2) * (2.0 * l + y);
    within(
        section_stress(&a, y),
        6.0 * m / (b * t * t),
        "swing mid-span stress",
    );
    // First bending mode of a cantilever: (1.8751² / 2π L²) √(EI / ρA).
    let f = 1.875_104_07_f64.powi(2) / (std::f64::consts::TAU * l * l) * (ei / rho_a).sqrt();
    within(a.structure.first_frequency_hz, f, "first mode");
    assert!(a.structure.in_plane_stress_mpa == 0.0);
    assert!((a.structure.safety_factor - 30.0 / a.structure.max_stress_mpa).abs() < 1e-12);
}

#[test]
fn the_centripetal_load_stretches_the_strip_as_a_bar() {
    // N(y) = ρ t b ω² (L² − y²) / 2 along the strip: σ = N / (b t).
    let (b, l, omega) = (20.0, 200.0, 20.0_f64);
    let part = strip(b, l);
    let mut o = only(0.0, 0.0);
    o.load.omega_rad_per_s = omega;
    let a = analyse(&part, &MDF, 0.0, &o).unwrap();
    let rho = 0.75e-9;
    // At the clamp, averaged over a disc of the thickness (half of it off
    // the plate), the largest in-plane stress.
    let at_clamp = rho * omega * omega * l * l / 2.0;
    let got = a.structure.in_plane_stress_mpa;
    assert!(
        (got / at_clamp - 1.0).abs() < 0.05,
        "{got} vs bar theory {at_clamp}"
    );
    let mid = rho * omega * omega * (l * l - (l / 2.0).powi(2)) / 2.0;
    let s = section_stress(&a, l / 2.0);
    assert!((s / mid - 1.0).abs() < 0.02, "{s} vs {mid}");
}

#[test]
fn a_ball_at_the_tip_lowers_the_frequency_as_a_tip_mass_does() {
    // Cantilever with a tip mass m ≫ the beam's: f ≈ √(3EI / (L³ (m + 0.24 ρAL))) / 2π.
    let (b, l, t) = (20.0_f64, 200.0_f64, 5.5_f64);
    let mut part = strip(b, l);
    let at = [0.0, l - 8.0];
    part.sockets.push(heft_formats::Socket::circle(at, 9.1));
    let ball_g = 4.33;
    let a = analyse(&part, &MDF, ball_g, &only(0.0, 0.0)).unwrap();
    let ei = MDF.youngs_modulus_mpa * b * t.powi(3) / 12.0;
    let rho_a = 0.75e-9 * t * b;
    let le = at[1];
    let m = ball_g * 1e-6 + 0.2357 * rho_a * l * (l / le).powi(3);
    let f = (3.0 * ei / (le.powi(3) * m)).sqrt() / std::f64::consts::TAU;
    let got = a.structure.first_frequency_hz;
    assert!((got / f - 1.0).abs() < 0.05, "{got} Hz vs {f} Hz");
}

#[test]
fn a_square_cantilever_plate_rings_at_leissas_frequency() {
    // Clamped along one edge, free on three (CFFF), ν = 0.3: the first
    // mode's ω a² √(ρt / D) = 3.492 (Leissa 1969, "Vibration of Plates",
    // NASA SP-160, Table 4.33).
    let a = 150.0_f64;
    let part = strip(a, a);
    let steel = Mechanics {
        youngs_modulus_mpa: 3500.0,
        bending_strength_mpa: 30.0,
        poisson_ratio: 0.3,
    };
    let r = analyse(&part, &steel, 0.0, &only(0.0, 9806.65)).unwrap();
    let t = part.thickness_mm;
    let d = steel.youngs_modulus_mpa * t.powi(3) / (12.0 * (1.0 - 0.09));
    let rho_t = 0.75e-9 * t;
    let f = 3.492 / (a * a) * (d / rho_t).sqrt() / std::f64::consts::TAU;
    let got = r.structure.first_frequency_hz;
    assert!(
        (got / f - 1.0).abs() < 0.02,
        "{got} Hz vs plate theory {f} Hz"
    );
}

#[test]
fn a_wide_plate_bends_cylindrically_in_its_middle() {
    // Five times wider than long: its middle bends as a strip of flexural
    // rigidity D = E t³ / 12 (1 − ν²) (cylindrical bending), tip q L⁴ / 8D.
    let (l, b) = (80.0_f64, 400.0);
    let part = strip(b, l);
    let r = analyse(&part, &MDF, 0.0, &only(0.0, 9806.65)).unwrap();
    let t = part.thickness_mm;
    let d = MDF.youngs_modulus_mpa * t.powi(3) / (12.0 * (1.0 - 0.0625));
    let q = 0.75e-9 * t * 9806.65;
    let want = q * l.powi(4) / (8.0 * d);
    let m = &r.mesh;
    let mid = (0..m.vertices.len())
        .filter(|&v| (m.vertices[v][1] - l).abs() < 1e-9)
        .min_by(|&a, &b| m.vertices[a][0].abs().total_cmp(&m.vertices[b][0].abs()))
        .unwrap();
    let got = r.deflection_mm[mid].abs();
    assert!(m.vertices[mid][0].abs() < 5.0);
    assert!(
        (got / want - 1.0).abs() < 0.02,
        "{got} mm vs cylindrical bending {want} mm"
    );
}

/// A 60 × 160 plate beyond the handle carved with a 4 × 12 grid of 8 mm
/// squares (2 mm webs), on its own mesh.
fn carved_plate() -> (Part, PlateMesh) {
    let mut part = strip(60.0, 160.0);
    for i in 0..4 {
        for j in 0..12 {
            part.holes.push(heft_formats::SquareHole {
                center_mm: [-15.0 + 10.0 * f64::from(i), 35.0 + 10.0 * f64::from(j)],
                side_mm: 8.0,
            });
        }
    }
    let mesh = PlateMesh::of_part(&part, &MeshOptions::default()).unwrap();
    (part, mesh)
}

#[test]
fn the_vertex_graph_order_fills_about_as_each_systems_own_amd_order() {
    let (part, mesh) = carved_plate();
    let loading = Loading::new(&part, &mesh, 0.0).unwrap();
    let ranks = ordering::vertex_ranks(&mesh, &loading.held);
    let bending = Bending::assemble(&mesh, &loading, 1.0e5, 0.25).unwrap();
    let bending_order = bending.order(&mesh, &ranks);
    let inertia = bending.inertia(&mesh, &loading, |p| p[1]);
    let plane = Matrix3::new(1.0, 0.25, 0.0, 0.25, 1.0, 0.0, 0.0, 0.0, 0.375) * 3733.0;
    let membrane = Membrane::assemble(&mesh, &loading, &plane, 5.5, |p| p[1]);
    let membrane_order = super::membrane::order(&membrane.dof, &ranks);
    for (what, k, order, load) in [
        ("bending", &bending.stiffness, &bending_order, &inertia.load),
        (
            "plane stress",
            &membrane.stiffness,
            &membrane_order,
            &membrane.load,
        ),
    ] {
        let mut ours = k.factor(Some(order.clone())).unwrap();
        let mut own = k.factor(None).unwrap();
        let (a, b) = (ours.fill() as f64, own.fill() as f64);
        assert!(a <= 1.15 * b, "{what}: fill {a} against AMD's {b}");
        let (x, y) = (ours.solve(load), own.solve(load));
        let scale = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let apart = x
            .iter()
            .zip(&y)
            .fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(
            apart <= 1e-9 * scale,
            "{what}: solutions {apart} apart of {scale}"
        );
    }
    // An order of the wrong length is refused, not trusted.
    assert!(bending.stiffness.factor(Some(vec![0, 1])).is_err());
}

/// Whether `half` and `whole` agree to `rel` of `whole`'s largest.
fn agree(what: &str, half: &[f64], whole: &[f64], rel: f64) {
    assert_eq!(half.len(), whole.len(), "{what}: lengths");
    let scale = whole.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for (i, (p, q)) in half.iter().zip(whole).enumerate() {
        assert!(
            (p - q).abs() <= rel * scale,
            "{what} {i}: half {p} vs whole {q} (of {scale})"
        );
    }
}

#[test]
fn a_symmetric_plate_solved_on_its_half_is_its_mirrored_whole_solved() {
    for printed in [false, true] {
        let part = super::mirror::test_symmetric_part(printed);
        let options = StructureOptions::default();
        let mirrored =
            super::mirror::Mirrored::of_part(&part, &options.mesh).expect("a symmetric plate");
        let half = analyse(&part, &MDF, 4.3, &options).unwrap();
        let whole = analyse_mesh(&part, &MDF, 4.3, &options, mirrored.whole.clone()).unwrap();
        let (a, b) = (&half.structure, &whole.structure);
        for (what, x, y) in [
            ("max deflection", a.max_deflection_mm, b.max_deflection_mm),
            ("tip deflection", a.tip_deflection_mm, b.tip_deflection_mm),
            ("max stress", a.max_stress_mpa, b.max_stress_mpa),
            ("peak stress", a.peak_stress_mpa, b.peak_stress_mpa),
            ("p99 stress", a.p99_stress_mpa, b.p99_stress_mpa),
            (
                "in-plane stress",
                a.in_plane_stress_mpa,
                b.in_plane_stress_mpa,
            ),
            (
                "first frequency",
                a.first_frequency_hz,
                b.first_frequency_hz,
            ),
        ] {
            agree(what, &[x], &[y], 1e-7);
        }
        assert_eq!(a.mesh_triangles, b.mesh_triangles);
        agree(
            "deflection",
            &half.deflection_mm,
            &whole.deflection_mm,
            1e-7,
        );
        agree("stress", &half.stress_mpa, &whole.stress_mpa, 1e-7);
        agree(
            "averaged stress",
            &half.averaged_stress_mpa,
            &whole.averaged_stress_mpa,
            1e-7,
        );
        // The plate is not trivially loaded: its balls and holes count.
        assert!(
            a.max_deflection_mm > 0.1 && a.first_frequency_hz > 1.0,
            "{a:?}"
        );
    }
}

#[test]
fn a_plate_whose_first_mode_twists_has_it_found_on_its_half() {
    // A bar across the end of a narrow stem: the stem twists more easily
    // than it bends, so the first mode is antisymmetric.
    let part = super::mesh::test_part(
        vec![
            [-10.0, -20.0],
            [10.0, -20.0],
            [10.0, 40.0],
            [120.0, 40.0],
            [120.0, 70.0],
            [-120.0, 70.0],
            [-120.0, 40.0],
            [-10.0, 40.0],
        ],
        [-10.0, -20.0, 10.0, 20.0],
    );
    let options = StructureOptions::default();
    let mirrored =
        super::mirror::Mirrored::of_part(&part, &options.mesh).expect("a symmetric plate");
    let half = analyse(&part, &MDF, 0.0, &options).unwrap();
    let whole = analyse_mesh(&part, &MDF, 0.0, &options, mirrored.whole.clone()).unwrap();
    let (f_half, f_whole) = (
        half.structure.first_frequency_hz,
        whole.structure.first_frequency_hz,
    );
    assert!(
        (f_half - f_whole).abs() <= 1e-7 * f_whole,
        "{f_half} vs {f_whole}"
    );
    // The half's symmetric modes alone ring higher.
    let loading = Loading::of_half(&part, &mirrored.half, 0.0, mirrored.on_axis.clone()).unwrap();
    let mesh = &mirrored.half;
    let ranks = ordering::vertex_ranks(mesh, &loading.held);
    let rigidity = MDF.youngs_modulus_mpa * 5.5_f64.powi(3) / (12.0 * (1.0 - 0.0625));
    let bending = Bending::assemble(mesh, &loading, rigidity, 0.25).unwrap();
    let sym = Restriction::new(&bending, mesh, &loading, Parity::Symmetric);
    let mass = sym.matrix(&bending.inertia(mesh, &loading, |_| 0.0).mass);
    let factor = sym
        .matrix(&bending.stiffness)
        .factor(Some(sym.order(&bending.keys(mesh, &ranks))))
        .unwrap();
    let starts = [0.0, 1.0, 2.0].map(|phase: f64| {
        let mut v = vec![0.0; bending.n];
        for (i, p) in mesh.vertices.iter().enumerate() {
            if let Some(d) = bending.dof[i] {
                v[d] = p[1] * p[1] * (1.0 + phase * (p[1] * 0.1).sin());
            }
        }
        sym.vector(&v)
    });
    let symmetric = super::analysis::lowest_hz(&factor, &mass, starts).unwrap();
    assert!(
        symmetric > 1.1 * f_whole,
        "symmetric {symmetric} Hz, first {f_whole} Hz"
    );
}
