//! Mesh files: Wavefront OBJ, glTF/GLB and PLY, as a [`TriangleMesh`] in file order.
//!
//! Every loader keeps the file's own vertex order (so per-vertex outputs line up with the
//! file, unreferenced vertices included) and fan-triangulates polygons as
//! (v0,v1,v2), (v0,v2,v3), …, so triangle ids count the resulting triangles in file order.
//!
//! - **glTF/GLB** through the `gltf` crate: all triangle primitives (lists, strips, fans)
//!   of the first mesh, their vertex arrays concatenated in primitive order.
//! - **PLY** (ASCII and binary) through `ply-rs-bw`: the `vertex` element's `x, y, z` and the
//!   `face` element's `vertex_indices` (or `vertex_index`) lists.
//! - **OBJ** is read here directly: the `tobj` crate renumbers vertices per object in
//!   first-use order and drops unreferenced ones, which would break the file-order
//!   contract. The format is simple (`v` and `f` records, `v/vt/vn` and negative indices).

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use mesh_fire::TriangleMesh;
use thiserror::Error;

/// Why a mesh file could not be loaded.
#[derive(Debug, Error)]
pub enum LoadError {
    /// The file could not be read.
    // (The I/O error is part of the message, not a `source`: printed as a chain it would
    // say its cause twice.)
    #[error("cannot read {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file is not valid in its format.
    #[error("{path}: invalid {format} file: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// OBJ, glTF or PLY.
        format: &'static str,
        /// What is wrong, one line.
        message: String,
    },
    /// Neither the extension nor the content tells the format.
    #[error("{0}: unknown mesh format (expected .obj, .gltf, .glb or .ply)")]
    UnknownFormat(PathBuf),
    /// The file holds no triangles.
    #[error("{0}: the file contains no triangles")]
    NoTriangles(PathBuf),
}

/// The formats understood.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// glTF 2.0, JSON or binary (GLB).
    Gltf,
    /// Stanford PLY, ASCII or binary.
    Ply,
}

impl Format {
    fn name(self) -> &'static str {
        match self {
            Format::Obj => "OBJ",
            Format::Gltf => "glTF",
            Format::Ply => "PLY",
        }
    }
}

/// Loads a mesh file, choosing the format by extension (or by content when the extension
/// is unknown).
pub fn load_mesh(path: &Path) -> Result<TriangleMesh, LoadError> {
    let bytes = std::fs::read(path).map_err(|error| LoadError::Io {
        path: path.to_owned(),
        error,
    })?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let format = match ext.as_deref() {
        Some("obj") => Format::Obj,
        Some("gltf" | "glb") => Format::Gltf,
        Some("ply") => Format::Ply,
        _ if bytes.starts_with(b"glTF") => Format::Gltf,
        _ if bytes.starts_with(b"ply") => Format::Ply,
        _ => return Err(LoadError::UnknownFormat(path.to_owned())),
    };
    let parsed = match format {
        Format::Obj => parse_obj(&bytes),
        Format::Gltf => parse_gltf(&bytes, path.parent()),
        Format::Ply => parse_ply(&bytes),
    };
    let mesh = parsed.map_err(|message| LoadError::Parse {
        path: path.to_owned(),
        format: format.name(),
        message: one_line(&message),
    })?;
    if mesh.indices.is_empty() {
        return Err(LoadError::NoTriangles(path.to_owned()));
    }
    Ok(mesh)
}

/// Parses a mesh from bytes, choosing the format by content: binary glTF (`glTF` magic),
/// glTF JSON (starts with `{`; external buffers cannot be resolved), PLY (`ply`), else
/// OBJ. For fuzzing and in-memory callers.
pub fn parse_bytes(bytes: &[u8]) -> Result<TriangleMesh, String> {
    let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
    if bytes.starts_with(b"glTF") || first == Some(&b'{') {
        parse_gltf(bytes, None)
    } else if bytes.starts_with(b"ply") {
        parse_ply(bytes)
    } else {
        parse_obj(bytes)
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Appends polygon `poly` fan-triangulated.
fn push_fan(indices: &mut Vec<u32>, poly: &[u32]) {
    for k in 2..poly.len() {
        indices.extend_from_slice(&[poly[0], poly[k - 1], poly[k]]);
    }
}

/// Parses OBJ text: `v x y z [w]` and `f a b c ...` records (other records ignored).
pub fn parse_obj(bytes: &[u8]) -> Result<TriangleMesh, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("not UTF-8 text ({e})"))?;
    let mut mesh = TriangleMesh::default();
    let mut poly = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut fields = line.split_whitespace();
        match fields.next() {
            Some("v") => {
                let mut c = [0.0f32; 3];
                for slot in &mut c {
                    let field = fields
                        .next()
                        .ok_or_else(|| format!("line {}: vertex needs 3 coordinates", n + 1))?;
                    *slot = field
                        .parse()
                        .map_err(|_| format!("line {}: bad coordinate {field:?}", n + 1))?;
                }
                mesh.positions.push(Vec3::from_array(c));
            }
            Some("f") => {
                poly.clear();
                for field in fields {
                    let first = field.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| format!("line {}: bad face index {field:?}", n + 1))?;
                    // 1-based; negative counts back from the vertices read so far.
                    let count = mesh.positions.len() as i64;
                    let index = if i > 0 { i - 1 } else { count + i };
                    if i == 0 || index < 0 || index >= count {
                        return Err(format!(
                            "line {}: face index {i} is out of range ({count} vertices so far)",
                            n + 1
                        ));
                    }
                    poly.push(index as u32);
                }
                if poly.len() < 3 {
                    return Err(format!("line {}: a face needs at least 3 vertices", n + 1));
                }
                push_fan(&mut mesh.indices, &poly);
            }
            _ => {}
        }
    }
    if mesh.positions.is_empty() {
        return Err("no vertices".into());
    }
    Ok(mesh)
}

/// Parses glTF (JSON with external or data-URI buffers, or GLB).
fn parse_gltf(bytes: &[u8], base: Option<&Path>) -> Result<TriangleMesh, String> {
    // The gltf crate validates the document but its accessor readers trust buffer
    // contents; a panic there must become an error, not a crash.
    std::panic::catch_unwind(|| parse_gltf_inner(bytes, base))
        .unwrap_or_else(|_| Err("malformed accessor or buffer data".into()))
}

fn parse_gltf_inner(bytes: &[u8], base: Option<&Path>) -> Result<TriangleMesh, String> {
    use base64::Engine as _;

    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| e.to_string())?;
    let mut blob = gltf.blob.clone();
    let mut buffers = Vec::new();
    for buffer in gltf.document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or("the GLB has no binary chunk")?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let b64 = rest.split_once(";base64,").ok_or("unsupported data URI")?.1;
                    base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .map_err(|e| format!("bad base64 buffer: {e}"))?
                } else {
                    let file = base.unwrap_or(Path::new(".")).join(uri);
                    std::fs::read(&file)
                        .map_err(|e| format!("cannot read buffer {}: {e}", file.display()))?
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "buffer {} holds {} bytes, {} declared",
                buffer.index(),
                data.len(),
                buffer.length()
            ));
        }
        buffers.push(data);
    }
    // The default scene (else the first) flattened into one mesh: each node's mesh in
    // depth-first node order, placed by the node's world transform. A file without scenes
    // gives its first mesh as it is.
    let mut mesh = TriangleMesh::default();
    let scene = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next());
    let mut placed = Vec::new();
    match scene {
        Some(scene) => {
            let mut stack: Vec<_> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
            stack.reverse();
            while let Some((node, parent)) = stack.pop() {
                let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
                if let Some(m) = node.mesh() {
                    placed.push((m, world));
                }
                let at = stack.len();
                stack.extend(node.children().map(|c| (c, world)));
                stack[at..].reverse();
            }
        }
        None => placed.extend(gltf.document.meshes().next().map(|m| (m, Mat4::IDENTITY))),
    }
    if placed.is_empty() {
        return Err("the file has no mesh".into());
    }
    for (mesh_def, world) in placed {
        let first = mesh.positions.len();
        let first_index = mesh.indices.len();
        append_primitives(&mesh_def, &buffers, &mut mesh)?;
        for p in &mut mesh.positions[first..] {
            *p = world.transform_point3(*p);
        }
        // A mirroring transform turns the faces inside out: keep the winding outward.
        if world.determinant() < 0.0 {
            for t in mesh.indices[first_index..].chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
    }
    Ok(mesh)
}

/// Appends every triangle primitive of `mesh_def` to `mesh` (positions as stored).
fn append_primitives(
    mesh_def: &gltf::Mesh<'_>,
    buffers: &[Vec<u8>],
    mesh: &mut TriangleMesh,
) -> Result<(), String> {
    use gltf::mesh::Mode;

    for primitive in mesh_def.primitives() {
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            continue;
        }
        let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| d.as_slice()));
        let base_index = mesh.positions.len() as u32;
        let positions = reader
            .read_positions()
            .ok_or("a triangle primitive has no POSITION data")?;
        mesh.positions.extend(positions.map(Vec3::from_array));
        let count = mesh.positions.len() as u32 - base_index;
        let local: Vec<u32> = match reader.read_indices() {
            Some(indices) => indices.into_u32().collect(),
            None => (0..count).collect(),
        };
        if let Some(bad) = local.iter().find(|&&i| i >= count) {
            return Err(format!(
                "index {bad} is out of range ({count} vertices in the primitive)"
            ));
        }
        let tri = |a: u32, b: u32, c: u32| [a + base_index, b + base_index, c + base_index];
        match mode {
            Mode::Triangles => {
                if !local.len().is_multiple_of(3) {
                    return Err(format!("{} indices is not a multiple of 3", local.len()));
                }
                mesh.indices.extend(local.iter().map(|&i| i + base_index));
            }
            Mode::TriangleStrip => {
                for k in 2..local.len() {
                    let t = if k % 2 == 0 {
                        tri(local[k - 2], local[k - 1], local[k])
                    } else {
                        tri(local[k - 1], local[k - 2], local[k])
                    };
                    mesh.indices.extend_from_slice(&t);
                }
            }
            _ => {
                for k in 2..local.len() {
                    mesh.indices
                        .extend_from_slice(&tri(local[0], local[k - 1], local[k]));
                }
            }
        }
    }
    Ok(())
}

/// Parses PLY (ASCII or binary).
fn parse_ply(bytes: &[u8]) -> Result<TriangleMesh, String> {
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};

    let parser = Parser::<DefaultElement>::new();
    let mut reader = bytes;
    let ply = parser.read_ply(&mut reader).map_err(|e| e.to_string())?;
    let vertices = ply.payload.get("vertex").ok_or("no vertex element")?;
    let mut mesh = TriangleMesh::default();
    for (i, v) in vertices.iter().enumerate() {
        let mut c = [0.0f32; 3];
        for (slot, key) in c.iter_mut().zip(["x", "y", "z"]) {
            *slot = v
                .get(key)
                .and_then(Property::to_f32_lossy)
                .ok_or_else(|| format!("vertex {i} has no scalar {key}"))?;
        }
        mesh.positions.push(Vec3::from_array(c));
    }
    let faces = ply.payload.get("face").map(Vec::as_slice).unwrap_or(&[]);
    let count = mesh.positions.len() as i64;
    let mut poly = Vec::new();
    for (f, face) in faces.iter().enumerate() {
        let list = face
            .get("vertex_indices")
            .or_else(|| face.get("vertex_index"))
            .ok_or_else(|| format!("face {f} has no vertex_indices"))?;
        let values: Vec<i64> = match list {
            Property::ListChar(l) => l.iter().map(|&x| x.into()).collect(),
            Property::ListUChar(l) => l.iter().map(|&x| x.into()).collect(),
            Property::ListShort(l) => l.iter().map(|&x| x.into()).collect(),
            Property::ListUShort(l) => l.iter().map(|&x| x.into()).collect(),
            Property::ListInt(l) => l.iter().map(|&x| x.into()).collect(),
            Property::ListUInt(l) => l.iter().map(|&x| x.into()).collect(),
            _ => return Err(format!("face {f}: vertex_indices is not an integer list")),
        };
        poly.clear();
        for i in values {
            if i < 0 || i >= count {
                return Err(format!(
                    "face {f}: index {i} is out of range ({count} vertices)"
                ));
            }
            poly.push(i as u32);
        }
        if poly.len() < 3 {
            return Err(format!("face {f} has fewer than 3 vertices"));
        }
        push_fan(&mut mesh.indices, &poly);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obj_keeps_file_order_and_fans_polygons() {
        let obj = b"v 0 0 0\nv 9 9 9\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 3/1 4/2/3 5//1\nf -4 -3 -2\n";
        let m = parse_obj(obj).unwrap();
        assert_eq!(m.positions.len(), 5);
        assert_eq!(m.positions[1], Vec3::splat(9.0));
        assert_eq!(m.indices, vec![0, 2, 3, 0, 3, 4, 1, 2, 3]);
        assert!(parse_obj(b"v 0 0 0\nf 1 2 3\n").is_err());
        assert!(parse_obj(b"v 0 0\n").is_err());
        assert!(parse_obj(b"v 0 0 x\n").is_err());
        assert!(parse_obj(b"v 0 0 0\nv 1 0 0\nf 1 2\n").is_err());
    }

    #[test]
    fn ply_ascii_quads() {
        let ply = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let m = parse_ply(ply).unwrap();
        assert_eq!(m.indices, vec![0, 1, 2, 0, 2, 3]);
        assert!(
            parse_ply(
                b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n"
            )
            .is_err()
        );
    }
    /// A glTF whose default scene places one triangle twice (under a scaled parent, and
    /// mirrored), and a second scene that is not the default.
    #[test]
    fn gltf_flattens_the_default_scene_with_node_transforms() {
        use base64::Engine as _;
        let floats: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
        let data = base64::engine::general_purpose::STANDARD.encode(&bytes);
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":1,
            "scenes":[{{"nodes":[3]}},{{"nodes":[0,2]}}],
            "nodes":[{{"scale":[2,2,2],"children":[1]}},{{"mesh":0,"translation":[0,0,5]}},
                     {{"mesh":0,"scale":[-1,1,1]}},{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
                          "min":[0,0,0],"max":[1,1,0]}}],
            "bufferViews":[{{"buffer":0,"byteLength":36}}],
            "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{data}"}}]}}"#
        );
        let m = parse_gltf(json.as_bytes(), None).unwrap();
        assert_eq!(m.positions.len(), 6);
        // Node 1 under node 0: translated by 5 in z, then scaled by 2.
        assert_eq!(m.positions[1], Vec3::new(2.0, 0.0, 10.0));
        assert_eq!(m.positions[2], Vec3::new(0.0, 2.0, 10.0));
        // Node 2, mirrored in x: the triangle's winding is turned back.
        assert_eq!(m.positions[4], Vec3::new(-1.0, 0.0, 0.0));
        assert_eq!(m.indices, vec![0, 1, 2, 3, 5, 4]);
    }
}
