//! Damaged save files: a real fire snapshot (binary, postcard) with fuzzed bytes flipped,
//! inserted or cut off. Restoring either refuses it or gives a fire that steps without a
//! panic.
#![no_main]

use std::sync::{Arc, OnceLock};

use libfuzzer_sys::fuzz_target;
use mesh_fire::{FireSim, FireSimSettings, FireSnapshot, IgnitionSite, Surface, shapes};

/// The surface and a snapshot of a fire burning on it, encoded.
fn saved() -> &'static (Arc<Surface>, Vec<u8>) {
    static SAVED: OnceLock<(Arc<Surface>, Vec<u8>)> = OnceLock::new();
    SAVED.get_or_init(|| {
        let surface = Arc::new(Surface::from_mesh(&shapes::icosphere(2)).expect("sphere"));
        let mut fire =
            FireSim::new(Arc::clone(&surface), FireSimSettings::default()).expect("fire");
        fire.ignite(IgnitionSite::Vertex(0)).expect("lit");
        fire.ignite(IgnitionSite::Vertex(40)).expect("lit");
        for _ in 0..12 {
            fire.step();
        }
        let bytes = postcard::to_allocvec(&fire.snapshot()).expect("encoded");
        (surface, bytes)
    })
}

fuzz_target!(|data: &[u8]| {
    let (surface, bytes) = saved();
    let mut bytes = bytes.clone();
    // Each 3-byte chunk: offset (2 bytes), then an xor mask; a 0 mask cuts the file there.
    for edit in data.chunks_exact(3) {
        if bytes.is_empty() {
            break;
        }
        let at = usize::from(u16::from_le_bytes([edit[0], edit[1]])) % bytes.len();
        match edit[2] {
            0 => bytes.truncate(at),
            0xff => bytes.insert(at, edit[1]),
            mask => bytes[at] ^= mask,
        }
    }
    let Ok(snapshot) = postcard::from_bytes::<FireSnapshot>(&bytes) else {
        return;
    };
    let Ok(mut fire) = FireSim::from_snapshot(Arc::clone(surface), &snapshot) else {
        return;
    };
    for _ in 0..4 {
        fire.step();
    }
});
