//! What the plate carries and where it is held: the vertices over the
//! handle (clamped), each socket's ball (a laser-cut plate's spread along
//! its socket's rim, a printed plate's over the triangles above its
//! cavity), and the section a printed cavity leaves.
//!
//! # Units
//! mm, tonnes (the analysis's mass unit: N = t·mm/s²).

use super::mesh::PlateMesh;
use crate::error::{Error, Result};
use crate::geometry::buckets::Buckets;
use heft_formats::{Part, Point, Socket, SocketShape};

/// `g/cm³` in `t/mm³`.
pub(crate) const T_PER_MM3_PER_G_PER_CM3: f64 = 1e-9;
/// `g` in `t`.
pub(crate) const T_PER_G: f64 = 1e-6;
/// How far outside a socket's radius a rim edge's midpoint may lie, mm
/// (the socket's polygon reaches past the circle).
const RIM_SLACK_MM: f64 = 0.5;

/// A socket and what it holds.
pub(crate) struct Site {
    pub center: Point,
    /// The socket's circle, or its hexagon's corners' circle, mm.
    pub radius_mm: f64,
    pub shape: SocketShape,
    pub ball_t: f64,
}

impl Site {
    /// The site of socket `s` holding a ball of `ball_t` tonnes.
    fn of(s: &Socket, ball_t: f64) -> Self {
        Self {
            center: s.center_mm,
            radius_mm: s.diameter_mm / 2.0,
            shape: s.shape,
            ball_t,
        }
    }

    /// Whether `p` lies in the socket grown by `slack_mm`: within the
    /// circle, or within every pair of the hexagon's parallel flats
    /// (`|y| ≤ s/2`, `|x| √3/2 + |y|/2 ≤ s/2` for its flats parallel to `x`).
    fn contains(&self, p: Point, slack_mm: f64) -> bool {
        let (dx, dy) = (p[0] - self.center[0], p[1] - self.center[1]);
        match self.shape {
            SocketShape::Circle => {
                let r = self.radius_mm + slack_mm;
                dx * dx + dy * dy <= r * r
            }
            SocketShape::Hexagon => {
                let half = self.radius_mm * 3f64.sqrt() / 2.0 + slack_mm;
                dy.abs() <= half && dx.abs() * 3f64.sqrt() / 2.0 + dy.abs() / 2.0 <= half
            }
        }
    }
}

/// The plate's supports and masses on its mesh.
pub(crate) struct Loading {
    /// Per vertex: over the handle.
    pub held: Vec<bool>,
    /// Per vertex of a mirror-symmetric plate's half: on its axis
    /// (`super::mirror`); `None` for a whole plate.
    pub on_axis: Option<Vec<bool>>,
    /// The sockets.
    pub sites: Vec<Site>,
    /// A printed plate's share of the section left over a cavity, in
    /// bending and in plane.
    pub cavity: Option<(f64, f64)>,
    /// Per triangle: the cavity it lies over.
    pub over_site: Vec<Option<usize>>,
    /// Per socket: the area of the triangles over its cavity, mm².
    pub site_area: Vec<f64>,
    /// Per edge: the socket whose rim it is.
    pub rim_of_edge: Vec<Option<usize>>,
    /// Per socket: its rim's length, mm.
    pub rim_length: Vec<f64>,
    /// The plate's mass per unit area, t/mm².
    pub plate_t_per_mm2: f64,
}

impl Loading {
    /// The loading of `part` on `mesh`, each ball of `ball_mass_g`.
    pub fn new(part: &Part, mesh: &PlateMesh, ball_mass_g: f64) -> Result<Self> {
        let sites: Vec<Site> = part
            .sockets
            .iter()
            .map(|s| Site::of(s, ball_mass_g * T_PER_G))
            .collect();
        Self::with_sites(part, mesh, sites, None)
    }

    /// The loading of a mirror-symmetric `part` on the mesh of its half
    /// `x ≤ 0` (`super::mirror`), whose vertices `on_axis` lie on the
    /// axis: the sockets of that half, those centred on the axis with
    /// half their ball.
    pub fn of_half(
        part: &Part,
        half: &PlateMesh,
        ball_mass_g: f64,
        on_axis: Vec<bool>,
    ) -> Result<Self> {
        use super::mirror::MIRROR_TOLERANCE_MM;
        let sites: Vec<Site> = part
            .sockets
            .iter()
            .filter(|s| s.center_mm[0] <= MIRROR_TOLERANCE_MM)
            .map(|s| {
                let share = if s.center_mm[0].abs() <= MIRROR_TOLERANCE_MM {
                    0.5
                } else {
                    1.0
                };
                Site::of(s, ball_mass_g * T_PER_G * share)
            })
            .collect();
        Self::with_sites(part, half, sites, Some(on_axis))
    }

    fn with_sites(
        part: &Part,
        mesh: &PlateMesh,
        sites: Vec<Site>,
        on_axis: Option<Vec<bool>>,
    ) -> Result<Self> {
        let t = part.thickness_mm;
        let grid = SiteGrid::new(&sites);
        let [hx0, hy0, hx1, hy1] = part.handle_rect_mm;
        let tol = 1e-9 * (1.0 + hx1.abs().max(hy1.abs()).max(hx0.abs()).max(hy0.abs()));
        let held: Vec<bool> = mesh
            .vertices
            .iter()
            .map(|p| {
                p[0] >= hx0 - tol && p[0] <= hx1 + tol && p[1] >= hy0 - tol && p[1] <= hy1 + tol
            })
            .collect();
        if !held.iter().any(|&h| h) {
            return Err(Error::Internal(
                "structure: no vertex of the plate's mesh lies over the handle".into(),
            ));
        }
        let cavity = part.printed.as_ref().map(|p| {
            let c = (p.cavity_top_mm - p.cavity_floor_mm).clamp(0.0, t);
            let offset = (p.cavity_top_mm + p.cavity_floor_mm) / 2.0 - t / 2.0;
            let bending = (1.0 - (c.powi(3) + 12.0 * c * offset * offset) / t.powi(3)).max(0.0);
            (bending, 1.0 - c / t)
        });
        let nt = mesh.triangles.len();
        let over_site: Vec<Option<usize>> = (0..nt)
            .map(|k| cavity.and_then(|_| grid.containing(&sites, mesh.centroid(k), 0.0)))
            .collect();
        let mut site_area = vec![0.0; sites.len()];
        for k in 0..nt {
            if let Some(s) = over_site[k] {
                site_area[s] += mesh.area(k);
            }
        }
        let rim_of_edge: Vec<Option<usize>> = (0..mesh.edges.len())
            .map(|e| {
                if cavity.is_some() || mesh.edge_triangles[e] != 1 {
                    return None;
                }
                let [a, b] = mesh.edges[e].map(|i| mesh.vertices[i]);
                let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                grid.containing(&sites, mid, RIM_SLACK_MM)
            })
            .collect();
        let mut rim_length = vec![0.0; sites.len()];
        for (e, rim) in rim_of_edge.iter().enumerate() {
            if let Some(s) = *rim {
                let [a, b] = mesh.edges[e].map(|i| mesh.vertices[i]);
                rim_length[s] += (b[0] - a[0]).hypot(b[1] - a[1]);
            }
        }
        for (s, site) in sites.iter().enumerate() {
            let carried = if cavity.is_some() {
                site_area[s]
            } else {
                rim_length[s]
            };
            if carried.is_nan() || carried <= 0.0 {
                return Err(Error::Internal(format!(
                    "structure: the ball at ({:.1}, {:.1}) mm touches no triangle of the mesh",
                    site.center[0], site.center[1]
                )));
            }
        }
        Ok(Self {
            held,
            on_axis,
            sites,
            cavity,
            over_site,
            site_area,
            rim_of_edge,
            rim_length,
            plate_t_per_mm2: part.density_g_per_cm3 * T_PER_MM3_PER_G_PER_CM3 * t,
        })
    }

    /// Triangle `k`'s share of the plate's section, in bending and in plane.
    pub fn section(&self, k: usize) -> (f64, f64) {
        match (self.cavity, self.over_site[k]) {
            (Some(shares), Some(_)) => shares,
            _ => (1.0, 1.0),
        }
    }

    /// Mass per unit area on triangle `k`, t/mm²: the plate (less a
    /// cavity's void) and a sealed ball spread over its cavity.
    pub fn area_density(&self, k: usize) -> f64 {
        self.plate_t_per_mm2 * self.section(k).1
            + self.over_site[k].map_or(0.0, |s| self.sites[s].ball_t / self.site_area[s])
    }

    /// Whether vertex `v` lies on a half's axis.
    pub fn on_axis(&self, v: usize) -> bool {
        self.on_axis.as_ref().is_some_and(|a| a[v])
    }

    /// Mass per unit length along edge `e` when it is a rim, t/mm.
    pub fn rim_density(&self, e: usize) -> Option<f64> {
        self.rim_of_edge[e].map(|s| self.sites[s].ball_t / self.rim_length[s])
    }
}

/// Sockets by bucket, for the lookup of the socket near a point.
pub(crate) struct SiteGrid {
    buckets: Buckets,
}

impl SiteGrid {
    fn new(sites: &[Site]) -> Self {
        let size_mm = sites
            .iter()
            .map(|s| 2.0 * (s.radius_mm + RIM_SLACK_MM))
            .fold(1.0, f64::max);
        Self {
            buckets: Buckets::new(sites.iter().map(|s| s.center), size_mm),
        }
    }

    /// The socket whose circle, grown by `slack_mm`, contains `p`.
    fn containing(&self, sites: &[Site], p: Point, slack_mm: f64) -> Option<usize> {
        self.buckets
            .near(p)
            .find(|&s| sites[s].contains(p, slack_mm))
    }
}
