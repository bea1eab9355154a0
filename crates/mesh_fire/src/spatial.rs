//! Bounding-volume hierarchy over faces for closest-surface-point queries.
//!
//! A binary BVH of axis-aligned boxes, split at the median centroid along the longest axis
//! of the node's centroid bounds (O(n log n) build, leaves of at most [`LEAF_SIZE`] faces).
//! Queries descend nearer child first and prune any box farther than the best distance
//! found, which is the standard branch-and-bound closest-point search; everything is `f64`
//! so that squared distances of far-away or huge-coordinate points stay finite.

use glam::DVec3;

const LEAF_SIZE: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    min: DVec3,
    max: DVec3,
    /// Leaf: first index into `order`. Inner: index of the left child (right = left + 1).
    first: u32,
    /// Leaf: number of faces (> 0). Inner: 0.
    count: u32,
}

/// A BVH over a subset of faces (the usable ones).
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

impl Bvh {
    /// Builds over `faces[i]` for every `i` in `usable` (must be non-empty for queries).
    pub(crate) fn build(positions: &[DVec3], faces: &[[u32; 3]], usable: &[u32]) -> Self {
        let mut order = usable.to_vec();
        let centroid = |f: u32| {
            let t = faces[f as usize];
            (positions[t[0] as usize] + positions[t[1] as usize] + positions[t[2] as usize]) / 3.0
        };
        let centroids: Vec<DVec3> = (0..faces.len() as u32).map(centroid).collect();
        let mut nodes = vec![Node {
            min: DVec3::ZERO,
            max: DVec3::ZERO,
            first: 0,
            count: order.len() as u32,
        }];
        // Explicit stack of (node, start, end) keeps deep meshes off the call stack.
        let mut stack = vec![(0usize, 0usize, order.len())];
        while let Some((node, start, end)) = stack.pop() {
            let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
            let (mut clo, mut chi) = (lo, hi);
            for &f in &order[start..end] {
                for &v in &faces[f as usize] {
                    lo = lo.min(positions[v as usize]);
                    hi = hi.max(positions[v as usize]);
                }
                clo = clo.min(centroids[f as usize]);
                chi = chi.max(centroids[f as usize]);
            }
            nodes[node].min = lo;
            nodes[node].max = hi;
            let n = end - start;
            let extent = chi - clo;
            if n <= LEAF_SIZE || extent.max_element() <= 0.0 {
                nodes[node].first = start as u32;
                nodes[node].count = n as u32;
                continue;
            }
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let mid = start + n / 2;
            order[start..end].select_nth_unstable_by(n / 2, |&a, &b| {
                centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
            });
            let left = nodes.len();
            let empty = Node {
                min: DVec3::ZERO,
                max: DVec3::ZERO,
                first: 0,
                count: 0,
            };
            nodes.push(empty);
            nodes.push(empty);
            nodes[node].first = left as u32;
            nodes[node].count = 0;
            stack.push((left + 1, mid, end));
            stack.push((left, start, mid));
        }
        Bvh { nodes, order }
    }

    /// Closest point to `q`: face, barycentrics and squared distance.
    pub(crate) fn closest(
        &self,
        positions: &[DVec3],
        faces: &[[u32; 3]],
        q: DVec3,
    ) -> (u32, DVec3, f64) {
        let mut best = (
            self.order.first().copied().unwrap_or(0),
            DVec3::X,
            f64::INFINITY,
        );
        let mut stack: [u32; 64] = [0; 64];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if box_distance2(&node, q) >= best.2 {
                continue;
            }
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                for &f in &self.order[range] {
                    let t = faces[f as usize];
                    let p = t.map(|v| positions[v as usize]);
                    let (bary, point) = closest_on_triangle(q, p[0], p[1], p[2]);
                    let d2 = (point - q).length_squared();
                    if d2 < best.2 {
                        best = (f, bary, d2);
                    }
                }
                continue;
            }
            let (l, r) = (node.first, node.first + 1);
            let (dl, dr) = (
                box_distance2(&self.nodes[l as usize], q),
                box_distance2(&self.nodes[r as usize], q),
            );
            // Median splits keep the depth near log2(n) < 64; the check is a cheap guard.
            if top + 2 > stack.len() {
                continue;
            }
            let (near, far) = if dl <= dr { (l, r) } else { (r, l) };
            stack[top] = far;
            stack[top + 1] = near;
            top += 2;
        }
        best
    }
}

fn box_distance2(node: &Node, q: DVec3) -> f64 {
    let d = (node.min - q).max(q - node.max).max(DVec3::ZERO);
    d.length_squared()
}

/// Closest point on triangle `abc` to `p` (Ericson, *Real-Time Collision Detection* 5.1.5):
/// returns barycentrics and the point.
pub(crate) fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, DVec3) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (DVec3::X, a);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (DVec3::Y, b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (DVec3::new(1.0 - v, v, 0.0), a + ab * v);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (DVec3::Z, c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (DVec3::new(1.0 - w, 0.0, w), a + ac * w);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (DVec3::new(0.0, 1.0 - w, w), b + (c - b) * w);
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (DVec3::new(1.0 - v - w, v, w), a + ab * v + ac * w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_on_triangle_regions() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let (bary, p) = closest_on_triangle(DVec3::new(0.25, 0.25, 1.0), a, b, c);
        assert!((p - DVec3::new(0.25, 0.25, 0.0)).length() < 1e-12);
        assert!((bary - DVec3::new(0.5, 0.25, 0.25)).length() < 1e-12);
        let (bary, _) = closest_on_triangle(DVec3::new(-1.0, -1.0, 0.0), a, b, c);
        assert_eq!(bary, DVec3::X);
        let (_, p) = closest_on_triangle(DVec3::new(1.0, 1.0, 0.0), a, b, c);
        assert!((p - DVec3::new(0.5, 0.5, 0.0)).length() < 1e-12);
    }
}
