//! Turning fuzz bytes into meshes and numbers (shared by the targets).
#![allow(dead_code)] // each target uses part of it

use glam::Vec3;

/// A cursor over the fuzz input; runs out into zeros.
pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }

    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }

    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    /// Any f32 bit pattern (NaN, inf, huge, subnormal) a quarter of the time, else a tame
    /// value in [-4, 4] so that real meshes come up often.
    pub fn f32(&mut self) -> f32 {
        let tag = self.u8();
        if tag < 64 {
            f32::from_bits(self.u32())
        } else {
            (f32::from(self.u16()) / 65535.0 - 0.5) * 8.0
        }
    }

    pub fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.f32(), self.f32(), self.f32())
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// A mesh from the input: up to 64 vertices, up to 128 triangles, indices mostly in range
/// (some out of range, some repeated) — degenerate, non-manifold and inconsistent meshes
/// come up by themselves.
pub fn mesh(b: &mut Bytes) -> (Vec<Vec3>, Vec<u32>) {
    let n = usize::from(b.u8() % 64) + 1;
    let positions: Vec<Vec3> = (0..n).map(|_| b.vec3()).collect();
    let m = usize::from(b.u8() % 128);
    let mut indices = Vec::with_capacity(3 * m + 2);
    for _ in 0..3 * m {
        let raw = b.u8();
        indices.push(if raw == 255 {
            b.u32()
        } else {
            u32::from(raw) % n as u32
        });
    }
    // Sometimes an index count that is not a multiple of three.
    if b.u8() == 7 {
        indices.push(0);
    }
    (positions, indices)
}
