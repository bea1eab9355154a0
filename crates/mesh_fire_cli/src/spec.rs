//! Command-line values: vectors `X,Y,Z` and surface-point specs (`vertex:I`,
//! `face:F:B0,B1,B2`, `point:X,Y,Z`), resolved against a surface.

use anyhow::{Context, Result, bail};
use glam::Vec3;
use mesh_fire::{Surface, SurfacePoint};

/// Parses `X,Y,Z` into a finite vector.
///
/// ```
/// use mesh_fire_cli::spec::{parse_vec3, PointSpec};
/// assert_eq!(parse_vec3("-1,0,2.5").unwrap(), glam::Vec3::new(-1.0, 0.0, 2.5));
/// assert!(parse_vec3("1,nan,0").is_err());
/// assert_eq!("vertex:7".parse::<PointSpec>(), Ok(PointSpec::Vertex(7)));
/// ```
pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected X,Y,Z, got {s:?}"));
    }
    let mut v = [0.0f32; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p
            .parse()
            .map_err(|_| format!("bad number {p:?} in {s:?}"))?;
        if !slot.is_finite() {
            return Err(format!("non-finite number {p:?} in {s:?}"));
        }
    }
    Ok(Vec3::from_array(v))
}

/// Where a command starts on the surface, as the user named it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PointSpec {
    /// An input vertex index (0-based, file order).
    Vertex(u32),
    /// A face (0-based triangle id) and barycentrics (renormalised).
    Face(u32, [f32; 3]),
    /// Any 3-D point, projected to the closest surface point.
    Point(Vec3),
}

impl std::str::FromStr for PointSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("bad surface point {s:?} (expected vertex:I, face:F:B0,B1,B2 or point:X,Y,Z)")
        };
        let (kind, rest) = s.split_once(':').ok_or_else(bad)?;
        match kind {
            "vertex" => rest
                .trim()
                .parse()
                .map(PointSpec::Vertex)
                .map_err(|_| bad()),
            "face" => {
                let (f, b) = rest.split_once(':').ok_or_else(bad)?;
                let face = f.trim().parse().map_err(|_| bad())?;
                let b = parse_vec3(b)?;
                if b.min_element() < 0.0 {
                    return Err(format!("negative barycentric in {s:?}"));
                }
                if b.element_sum() <= 0.0 {
                    return Err(format!("barycentrics in {s:?} sum to zero"));
                }
                Ok(PointSpec::Face(face, (b / b.element_sum()).to_array()))
            }
            "point" => parse_vec3(rest).map(PointSpec::Point),
            _ => Err(bad()),
        }
    }
}

/// A resolved start: a welded vertex, or a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// A welded vertex (traces use the normalised polar-angle rule there).
    Vertex(u32),
    /// A point inside, on an edge of or at a corner of a face.
    Point(SurfacePoint),
}

impl PointSpec {
    /// Resolves the spec on `surface` (input vertex ids go through the weld map).
    pub fn resolve(&self, surface: &Surface) -> Result<Start> {
        Ok(match *self {
            PointSpec::Vertex(i) => {
                let n = surface.input_vertex_map().len();
                let v = surface
                    .input_vertex_to_vertex(i)
                    .with_context(|| format!("vertex {i} is out of range ({n} vertices)"))?;
                if surface.vertex_faces(v).is_empty() {
                    bail!("vertex {i} belongs to no (non-degenerate) face");
                }
                Start::Vertex(v)
            }
            PointSpec::Face(f, bary) => {
                let p = surface.validate_point(SurfacePoint::new(f, bary))?;
                Start::Point(p)
            }
            PointSpec::Point(p) => Start::Point(surface.closest_point(p)?.point),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse() {
        assert_eq!("vertex:3".parse(), Ok(PointSpec::Vertex(3)));
        assert_eq!(
            "face:2:1,1,2".parse(),
            Ok(PointSpec::Face(2, [0.25, 0.25, 0.5]))
        );
        assert_eq!(
            "point:1,-2,3.5".parse(),
            Ok(PointSpec::Point(Vec3::new(1.0, -2.0, 3.5)))
        );
        for bad in [
            "vertex:-1",
            "face:1:0.5,-0.1,0.6",
            "face:1:0,0,0",
            "edge:1",
            "point:1,2",
            "point:nan,0,0",
            "vertex",
        ] {
            assert!(bad.parse::<PointSpec>().is_err(), "{bad}");
        }
        assert_eq!(parse_vec3("-1,0,0"), Ok(Vec3::NEG_X));
        assert!(parse_vec3("1,inf,0").is_err());
    }
}
