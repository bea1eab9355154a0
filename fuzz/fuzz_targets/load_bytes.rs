//! The CLI's file parsers (OBJ, PLY, glTF/GLB) on arbitrary bytes, then a surface from
//! whatever they accept: errors, never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mesh_fire::Surface;

fuzz_target!(|data: &[u8]| {
    // The glTF loader contains the gltf crate's own panics (catch_unwind, turned into an
    // error); libfuzzer-sys's hook would abort on those before they are caught. A quiet
    // hook keeps uncaught panics fatal (libfuzzer-sys aborts on them) and caught ones not.
    static QUIET: std::sync::Once = std::sync::Once::new();
    QUIET.call_once(|| std::panic::set_hook(Box::new(|_| {})));
    // The first byte picks a format prefix, so each parser sees plenty of its own syntax.
    let (tag, rest) = data.split_first().unwrap_or((&0, &[]));
    let mut bytes = match tag % 4 {
        0 => b"ply\nformat ascii 1.0\n".to_vec(),
        1 => b"glTF".to_vec(),
        2 => b"v 0 0 0\nv 1 0 0\nv 0 1 0\n".to_vec(),
        _ => Vec::new(),
    };
    bytes.extend_from_slice(rest);
    if let Ok(mesh) = mesh_fire_cli::load::parse_bytes(&bytes) {
        let _ = Surface::new(&mesh.positions, &mesh.indices);
    }
});
