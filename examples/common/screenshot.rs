//! The examples' screenshot mode: with `MESH_FIRE_SCREENSHOT=out.png` an example renders
//! offscreen (no window; the software Vulkan driver is fine), saves a picture after
//! `MESH_FIRE_FRAMES` frames (default 240) and exits. CI runs the examples this way, and
//! the README's pictures are theirs.

use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};

use super::offscreen;

/// Where to save, after how many frames, and the image the camera renders into.
#[derive(Resource, Clone)]
pub struct Shot {
    pub path: String,
    pub frames: u32,
    target: Option<Handle<Image>>,
}

impl Shot {
    /// The screenshot mode the environment asks for, if any.
    pub fn from_env() -> Option<Self> {
        let path = std::env::var("MESH_FIRE_SCREENSHOT").ok()?;
        let frames = std::env::var("MESH_FIRE_FRAMES")
            .ok()
            .and_then(|f| f.parse().ok())
            .unwrap_or(240);
        Some(Self {
            path,
            frames,
            target: None,
        })
    }
}

/// A window titled `title`, or (with `shot`) the offscreen set-up and the screenshot system.
pub fn add_window_or_offscreen(app: &mut App, title: &str, shot: Option<Shot>) {
    match shot {
        None => {
            app.add_plugins(DefaultPlugins.set(WindowPlugin {
                primary_window: Some(Window {
                    title: title.into(),
                    ..default()
                }),
                ..default()
            }));
        }
        Some(shot) => {
            offscreen::add_offscreen_plugins(app);
            app.insert_resource(shot)
                .add_systems(Update, take_screenshot);
        }
    }
}

/// Spawns the 3-D camera at `at`: on the window, or into a 960 × 540 image in screenshot
/// mode.
pub fn spawn_camera(
    commands: &mut Commands,
    images: &mut Assets<Image>,
    shot: Option<ResMut<Shot>>,
    at: Transform,
) -> Entity {
    match shot {
        None => commands.spawn((Camera3d::default(), at)).id(),
        Some(mut shot) => {
            let target = offscreen::render_target(images, 960, 540);
            shot.target = Some(target.clone());
            commands
                .spawn((Camera3d::default(), RenderTarget::Image(target.into()), at))
                .id()
        }
    }
}

fn take_screenshot(mut commands: Commands, shot: Res<Shot>, mut frame: Local<u32>) {
    *frame += 1;
    if *frame != shot.frames {
        return;
    }
    let Some(target) = shot.target.clone() else {
        return;
    };
    commands
        .spawn(Screenshot::image(target))
        .observe(save_to_disk(shot.path.clone()))
        .observe(
            |_: On<ScreenshotCaptured>, mut exit: MessageWriter<AppExit>| {
                exit.write(AppExit::Success);
            },
        );
}
