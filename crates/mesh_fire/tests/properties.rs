//! Property tests of the tracer's invariants on random and deliberately ugly meshes.

use glam::Vec3;
use mesh_fire::{Surface, SurfacePoint, TracePath, TraceStop, TriangleMesh, shapes};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// The kinds of mesh the properties run on.
#[derive(Clone, Copy, Debug)]
enum Kind {
    /// A grid with jittered vertices and random heights (flipped and thin triangles).
    Jittered,
    /// A grid where random vertices are pulled almost onto a neighbour (slivers,
    /// near-degenerate and exactly degenerate faces).
    Slivers,
    /// One vertex of very high valence, cone- or saddle-shaped.
    HighValence,
    /// A noisy sphere (closed, curved everywhere).
    NoisySphere,
}

fn build(kind: Kind, seed: u64) -> TriangleMesh {
    let mut rng = Pcg64::seed_from_u64(seed);
    match kind {
        Kind::Jittered => {
            let n = rng.random_range(2..12);
            let mut m = shapes::grid(n, n, 2.0);
            let cell = 2.0 / n as f32;
            let (jitter, amp) = (rng.random_range(0.0..0.6), rng.random_range(0.0..0.5));
            for p in &mut m.positions {
                p.x += cell * jitter * rng.random_range(-1.0..1.0);
                p.z += cell * jitter * rng.random_range(-1.0..1.0);
                p.y += amp * rng.random_range(-1.0..1.0) * cell;
            }
            m
        }
        Kind::Slivers => {
            let n = rng.random_range(3..10);
            let mut m = shapes::heightfield(n, n, 2.0, |x, z| 0.3 * (2.0 * x).sin() * z);
            let row = n as usize + 1;
            for _ in 0..rng.random_range(1..8) {
                let i = rng.random_range(0..m.positions.len());
                let j = if i % row + 1 < row { i + 1 } else { i - 1 };
                let gap = [0.0, 1e-7, 1e-5, 1e-3][rng.random_range(0..4)];
                m.positions[i] = m.positions[j] + Vec3::new(gap, 0.0, gap * 0.5);
            }
            m
        }
        Kind::HighValence => {
            let ring = rng.random_range(20..300);
            shapes::vertex_fan(
                ring,
                rng.random_range(-0.5..0.5),
                rng.random_range(0.0..0.3),
            )
        }
        Kind::NoisySphere => {
            let mut m = shapes::icosphere(2);
            for p in &mut m.positions {
                *p *= 1.0 + rng.random_range(-0.15..0.15);
            }
            m
        }
    }
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        Just(Kind::Jittered),
        Just(Kind::Slivers),
        Just(Kind::HighValence),
        Just(Kind::NoisySphere)
    ]
}

fn usable_face(s: &Surface, pick: u32) -> Option<u32> {
    let n = s.face_count() as u32;
    (0..n)
        .map(|k| (pick + k) % n)
        .find(|&f| !s.is_degenerate(f))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn traces_stay_valid(
        kind in kind(),
        seed in any::<u64>(),
        pick in any::<u32>(),
        bary in prop::array::uniform3(0.0f32..1.0),
        dir in prop::array::uniform3(-1.0f32..1.0),
        length in 0.0f32..6.0,
    ) {
        let mesh = build(kind, seed);
        let Ok(s) = Surface::from_mesh(&mesh) else { return Ok(()) };
        let face = usable_face(&s, pick).unwrap();
        let Ok(tangent) = s.tangent_at(SurfacePoint::new(face, bary), Vec3::from_array(dir)) else {
            // Zero barycentrics or a direction along the normal: rejected, fine.
            return Ok(());
        };
        let mut t = tangent;
        let mut path = TracePath::default();
        let adv = s.advance(&mut t, length, Some(&mut path));
        // The end state names a usable face and valid barycentrics.
        prop_assert!(!s.is_degenerate(t.point.face));
        let b = t.point.bary;
        prop_assert!(b.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)), "{b:?}");
        prop_assert!((b.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        prop_assert!((t.dir.length() - 1.0).abs() < 1e-5);
        // Full length unless stopped.
        match adv.stop {
            TraceStop::Length => prop_assert!((adv.length - length).abs() <= 1e-5 * length.max(1.0), "{adv:?} vs {length}"),
            _ => prop_assert!(adv.length <= length * (1.0 + 1e-6) + 1e-6),
        }
        // The polyline is consistent and as long as the traced arc.
        prop_assert_eq!(path.faces.len() + 1, path.points.len());
        prop_assert!(path.faces.iter().all(|&f| !s.is_degenerate(f)));
        prop_assert!(path.points.iter().all(|p| p.is_finite()));
        prop_assert!((path.length() - adv.length).abs() <= 1e-4 * adv.length.max(1.0), "{} vs {}", path.length(), adv.length);
        prop_assert_eq!(*path.faces.last().unwrap(), t.point.face);
        // The end point is where the path says.
        let end = s.position(t.point).unwrap();
        prop_assert!(end.distance(*path.points.last().unwrap()) < 1e-4);
    }

    #[test]
    fn a_point_on_a_shared_edge_traces_the_same_from_either_face(
        kind in kind(),
        seed in any::<u64>(),
        pick in any::<u32>(),
        edge in 0usize..3,
        s_along in 0.05f32..0.95,
        angle in 0.15f32..3.0,
        length in 0.0f32..1.5,
    ) {
        let mesh = build(kind, seed);
        let Ok(s) = Surface::from_mesh(&mesh) else { return Ok(()) };
        let n = s.face_count() as u32;
        // Find an interior edge, starting from a random face.
        let Some((f, j, g, k)) = (0..n).flat_map(|i| (0..3).map(move |e| ((pick + i) % n, (edge + e) % 3)))
            .find_map(|(f, j)| s.neighbour(f, j).map(|(g, k)| (f, j, g, k))) else { return Ok(()) };
        // On a sliver the face normal, and so "the same direction in each face's plane", is
        // ill-conditioned (fuzzed directions a hair off the edge leave through a neighbour
        // edge instead): the property is about well-shaped faces.
        let well_shaped = |face: u32| s.corner_angles(face).is_some_and(|a| a.iter().all(|&x| x > 1e-2));
        if !well_shaped(f) || !well_shaped(g) {
            return Ok(());
        }
        let vf = s.face(f).unwrap();
        let vg = s.face(g).unwrap();
        let (a, c) = (vf[(j + 1) % 3], vf[(j + 2) % 3]);
        let mut bf = [0.0f32; 3];
        bf[(j + 1) % 3] = 1.0 - s_along;
        bf[(j + 2) % 3] = s_along;
        let mut bg = [0.0f32; 3];
        for (corner, v) in vg.iter().enumerate() {
            if *v == a { bg[corner] = 1.0 - s_along; }
            if *v == c { bg[corner] = s_along; }
        }
        prop_assert!(bg[k] == 0.0);
        // The same tangent direction written in each face's plane: angle `angle` from the
        // edge, into f, i.e. (seen from g) out of g across the edge.
        let pa = s.vertex_position(a).unwrap();
        let pc = s.vertex_position(c).unwrap();
        let u = (pc - pa).normalize();
        let inward = |face: u32, opposite: u32| {
            let n = s.face_normal(face).unwrap();
            let w = n.cross(u);
            let to = s.vertex_position(opposite).unwrap() - pa;
            if w.dot(to) >= 0.0 { w } else { -w }
        };
        let wf = inward(f, vf[j]);
        let wg = inward(g, vg[k]);
        let df = u * angle.cos() + wf * angle.sin();
        let dg = u * angle.cos() - wg * angle.sin();
        let tf = s.trace(SurfacePoint::new(f, bf), df, length, None);
        let tg = s.trace(SurfacePoint::new(g, bg), dg, length, None);
        let (Ok(tf), Ok(tg)) = (tf, tg) else {
            prop_assert!(false, "both starts are valid");
            unreachable!()
        };
        let (ef, eg) = (s.position(tf.end).unwrap(), s.position(tg.end).unwrap());
        let scale = s.mean_edge_length();
        prop_assert!(ef.distance(eg) <= 1e-4 * scale.max(1.0), "{ef} vs {eg} ({:?} / {:?})", tf.advance, tg.advance);
        prop_assert_eq!(tf.stop, tg.stop);
    }
}
