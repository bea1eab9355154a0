//! The mesh families of the accuracy matrix, and where each is lit.

use glam::Vec3;
use mesh_fire::shapes;

use super::harness::{Case, Site};

/// One family: a mesh and its named sites (fixed ones, then random ones from the seed).
pub struct Family {
    pub case: Case,
    pub sites: Vec<(String, Vec<Site>)>,
}

fn nearest_vertex(case: &Case, p: Vec3) -> u32 {
    (0..case.surface.vertex_count() as u32)
        .filter(|&v| !case.surface.vertex_faces(v).is_empty())
        .min_by(|&a, &b| {
            let da = case
                .surface
                .vertex_position(a)
                .unwrap_or(Vec3::INFINITY)
                .distance(p);
            let db = case
                .surface
                .vertex_position(b)
                .unwrap_or(Vec3::INFINITY)
                .distance(p);
            da.total_cmp(&db)
        })
        .unwrap_or(0)
}

fn family(case: Case, fixed: &[(&str, Vec3)], seed: u64, random: bool) -> Family {
    let mut sites: Vec<(String, Vec<Site>)> = fixed
        .iter()
        .map(|(name, p)| {
            (
                format!("vertex {name}"),
                vec![Site::Vertex(nearest_vertex(&case, *p))],
            )
        })
        .collect();
    if random {
        sites.push(("random vertex".into(), case.random_sites(1, true, seed)));
        sites.push(("random point".into(), case.random_sites(1, false, seed + 1)));
        sites.push((
            "2 random points".into(),
            case.random_sites(2, false, seed + 2),
        ));
        sites.push((
            "3 random points".into(),
            case.random_sites(3, false, seed + 3),
        ));
    }
    Family { case, sites }
}

/// Every family, lit at its fixed sites and (with `random`) at sites drawn from `seed`.
/// `scale` multiplies the resolution (1 in the quick matrix).
pub fn families(seed: u64, random: bool, scale: u32) -> Vec<Family> {
    let s = scale.max(1);
    let mut out = Vec::new();
    // Open cylinder r 0.5, h 2: lit on the top rim, 0.3 below it, mid-height, on the bottom rim.
    out.push(family(
        Case::new("open cylinder", &shapes::cylinder(32 * s, 20 * s, 0.5, 2.0)),
        &[
            ("on top rim", Vec3::new(0.5, 2.0, 0.0)),
            ("0.3 below rim", Vec3::new(0.5, 1.7, 0.0)),
            ("mid-height", Vec3::new(0.5, 1.0, 0.0)),
            ("on bottom rim", Vec3::new(-0.5, 0.0, 0.0)),
        ],
        seed,
        random,
    ));
    out.push(family(
        Case::new("cone", &shapes::cone(32 * s, 12 * s, 1.0, 1.5)),
        &[
            ("tip", Vec3::new(0.0, 1.5, 0.0)),
            ("on rim", Vec3::new(1.0, 0.0, 0.0)),
            ("halfway", Vec3::new(0.5, 0.75, 0.0)),
        ],
        seed + 10,
        random,
    ));
    for (ratio, rings, sides) in [(0.35, 48, 24), (0.2, 48, 16), (0.6, 40, 28)] {
        let r = ratio as f32;
        out.push(family(
            Case::new(
                format!("torus r/R {ratio}"),
                &shapes::torus(rings * s, sides * s, 1.0, r),
            ),
            &[
                ("inside", Vec3::new(1.0 - r, 0.0, 0.0)),
                ("outside", Vec3::new(1.0 + r, 0.0, 0.0)),
                ("on top", Vec3::new(1.0, r, 0.0)),
            ],
            seed + 20,
            random,
        ));
    }
    let fingers = [
        (Vec3::Y, 0.14, 0.8),
        (Vec3::new(1.0, 0.6, 0.2), 0.2, 0.6),
        (Vec3::new(-0.7, 0.2, 0.7), 0.3, 0.5),
    ];
    out.push(family(
        Case::new(
            "sphere with fingers",
            &shapes::sphere_with_fingers(3 + (s > 1) as u32, &fingers),
        ),
        &[
            ("on the side", Vec3::new(0.0, 0.0, -1.0)),
            ("at a finger's root", Vec3::new(0.15, 0.97, 0.0)),
        ],
        seed + 30,
        random,
    ));
    out.push(family(
        Case::new(
            "plane with holes",
            &shapes::grid_where(30 * s, 30 * s, 2.0, |x, z| {
                let square = (x - 0.4).abs() < 0.2 && (z + 0.3).abs() < 0.2;
                // An L-shaped hole: not convex.
                let l = (-0.6..-0.1).contains(&x) && (0.2..0.4).contains(&z)
                    || (-0.6..-0.4).contains(&x) && (0.2..0.8).contains(&z);
                !(square || l)
            }),
        ),
        &[
            ("behind both", Vec3::new(0.9, 0.0, 0.9)),
            ("between", Vec3::new(0.0, 0.0, 0.0)),
        ],
        seed + 40,
        random,
    ));
    out.push(family(
        Case::new(
            "L-shaped domain",
            &shapes::grid_where(30 * s, 30 * s, 2.0, |x, z| x < 0.0 || z < 0.0),
        ),
        &[
            ("in one arm", Vec3::new(-0.8, 0.0, 0.8)),
            ("at the corner", Vec3::new(0.0, 0.0, 0.0)),
        ],
        seed + 50,
        random,
    ));
    out.push(family(
        Case::new(
            "U-shaped domain",
            &shapes::grid_where(30 * s, 30 * s, 2.0, |x, z| x.abs() > 0.35 || z > 0.4),
        ),
        &[
            ("in one arm", Vec3::new(-0.7, 0.0, -0.8)),
            ("on the edge", Vec3::new(-1.0, 0.0, 0.0)),
        ],
        seed + 60,
        random,
    ));
    out.push(family(
        // Resolved: at least six cells to a wavelength of its finest bumps (at 40 cells its
        // 13-cycle term has three, and no front on it is smoother than its triangles).
        Case::new("terrain", &shapes::terrain(80 * s, 4.0, 0.3)),
        &[
            ("inside", Vec3::new(0.3, 0.0, -0.2)),
            ("on the boundary", Vec3::new(2.0, 0.0, 0.5)),
        ],
        seed + 70,
        random,
    ));
    out.push(family(
        Case::new(
            "jittered plane",
            &shapes::jittered_grid(30 * s, 2.0, 0.45, seed),
        ),
        &[
            ("centre", Vec3::ZERO),
            ("corner", Vec3::new(-1.0, 0.0, -1.0)),
        ],
        seed + 80,
        random,
    ));
    out.push(family(
        Case::new("fine beside coarse", &shapes::graded_grid(24 * s, 2.0, 4.0)),
        &[
            ("fine side", Vec3::new(-0.7, 0.0, 0.1)),
            ("coarse side", Vec3::new(0.7, 0.0, -0.1)),
        ],
        seed + 90,
        random,
    ));
    out.push(family(
        Case::new("T-junction", &shapes::t_junction(16 * s, 1.0)),
        &[
            ("flat sheet", Vec3::new(-0.6, 0.0, 0.2)),
            ("standing sheet", Vec3::new(0.0, 0.5, -0.1)),
        ],
        seed + 100,
        random,
    ));
    out
}

/// What a case must meet: mean error (of the largest distance) and largest error (of the
/// tolerance: 2% of the largest distance or one edge, whichever is larger).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub mean: f64,
    pub max_over_tolerance: f64,
    /// Area whose front is not the nearest source's.
    pub wrong_region: f64,
}

/// The targets every case meets (no family has an exception).
pub const TARGET: Limits = Limits {
    mean: 0.005,
    max_over_tolerance: 1.0,
    wrong_region: 0.01,
};
