//! What the render tests share: the Vulkan check, a screenshot that keeps its pixels, a
//! camera looking straight down, and pixel measures over the ground it sees.

use std::sync::{Arc, Mutex};

use bevy::app::AppExit;
use bevy::camera::{RenderTarget, ScalingMode};
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};

/// The screenshots taken so far (RGBA8 rows), in order.
#[derive(Resource, Clone, Default)]
pub struct Shots(pub Arc<Mutex<Vec<Vec<u8>>>>);

/// Whether to skip for want of a Vulkan driver: prints SKIPPED and returns true; under CI
/// (which installs lavapipe first) fails instead.
pub fn skip_without_vulkan() -> bool {
    let found = ["/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d"]
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .any(|e| e.is_ok());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "no Vulkan driver in CI (install mesa-vulkan-drivers for lavapipe)"
        );
        println!("SKIPPED: no Vulkan driver (install mesa-vulkan-drivers for lavapipe)");
    }
    !found
}

/// Screenshots `target` into `path` and `shots`; the app exits after the `last` one.
pub fn shoot(
    commands: &mut Commands,
    target: &Handle<Image>,
    shots: &Shots,
    path: String,
    last: bool,
) {
    let shots = shots.clone();
    let mut shot = commands.spawn(Screenshot::image(target.clone()));
    shot.observe(save_to_disk(path)).observe(
        move |captured: On<ScreenshotCaptured>, mut exit: MessageWriter<AppExit>| {
            let rgba = captured
                .image
                .clone()
                .try_into_dynamic()
                .map(|i| i.to_rgba8());
            if let (Ok(rgba), Ok(mut all)) = (rgba, shots.0.lock()) {
                all.push(rgba.into_raw());
                if last {
                    exit.write(AppExit::Success);
                }
            }
        },
    );
}

/// An orthographic camera 10 m up looking straight down at the origin into `target`,
/// `view` metres across (x) and down (z): pixel (px, py) sees world (x, z) linearly, screen
/// up = -z.
pub fn top_down_camera(target: &Handle<Image>, view: (f32, f32)) -> impl Bundle {
    (
        Camera3d::default(),
        Projection::Orthographic(OrthographicProjection {
            scaling_mode: ScalingMode::Fixed {
                width: view.0,
                height: view.1,
            },
            ..OrthographicProjection::default_3d()
        }),
        RenderTarget::Image(target.clone().into()),
        Transform::from_xyz(0.0, 10.0, 0.0).looking_at(Vec3::ZERO, Vec3::NEG_Z),
    )
}

/// The pixels of a `w` × `h` top-down picture of `view` metres whose ground point lies
/// between `r0` and `r1` metres from the origin.
pub fn ring(w: u32, h: u32, view: (f32, f32), r0: f32, r1: f32) -> Vec<usize> {
    ground_where(w, h, view, |x, z| {
        (r0..r1).contains(&(x * x + z * z).sqrt())
    })
}

/// The pixels of a `w` × `h` top-down picture of `view` metres whose ground point (x, z)
/// is one that `keep` keeps.
pub fn ground_where(
    w: u32,
    h: u32,
    view: (f32, f32),
    keep: impl Fn(f32, f32) -> bool,
) -> Vec<usize> {
    (0..w * h)
        .filter(|&k| {
            let (px, py) = ((k % w) as f32 + 0.5, (k / w) as f32 + 0.5);
            keep(
                (px / w as f32 - 0.5) * view.0,
                (py / h as f32 - 0.5) * view.1,
            )
        })
        .map(|k| k as usize)
        .collect()
}

/// Mean luma (Rec. 709 weights, 0–255) of `pixels` in an RGBA8 picture.
pub fn mean_luma(img: &[u8], pixels: &[usize]) -> f32 {
    let sum: f32 = pixels
        .iter()
        .map(|&k| {
            let p = &img[4 * k..4 * k + 3];
            0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2])
        })
        .sum();
    sum / pixels.len().max(1) as f32
}
