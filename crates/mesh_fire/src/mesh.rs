//! Triangle soups as they arrive from files, Bevy meshes and generators.

use glam::Vec3;

/// Positions and a triangle index list (three indices a face), the input of
/// [`crate::Surface::from_mesh`].
///
/// ```
/// let mesh = mesh_fire::shapes::icosphere(0);
/// assert_eq!((mesh.positions.len(), mesh.triangle_count()), (12, 20));
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

impl TriangleMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}
