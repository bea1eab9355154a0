//! An orbit camera for the examples: drag with the right mouse button to turn round the
//! focus, scroll to move closer or farther. (The left button stays free for clicks that
//! light the fire.)

use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll, MouseScrollUnit};
use bevy::prelude::*;

/// A camera that orbits `focus` at `distance`.
#[derive(Component, Clone, Copy, Debug)]
pub struct Orbit {
    pub focus: Vec3,
    pub distance: f32,
    pub yaw: f32,
    pub pitch: f32,
}

impl Orbit {
    /// The orbit a camera at `eye` looking at `focus` is on.
    pub fn looking(eye: Vec3, focus: Vec3) -> Self {
        let d = eye - focus;
        let distance = d.length().max(1e-3);
        Self {
            focus,
            distance,
            yaw: d.x.atan2(d.z),
            pitch: (d.y / distance).clamp(-1.0, 1.0).asin(),
        }
    }

    /// Where the camera stands, looking at the focus.
    pub fn transform(&self) -> Transform {
        let dir = Vec3::new(
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.cos(),
        );
        Transform::from_translation(self.focus + self.distance * dir)
            .looking_at(self.focus, Vec3::Y)
    }
}

/// Turns and zooms every [`Orbit`] camera from the mouse.
pub fn orbit_cameras(
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    mut cameras: Query<(&mut Orbit, &mut Transform)>,
) {
    let turn = if buttons.pressed(MouseButton::Right) {
        motion.delta * 0.005
    } else {
        Vec2::ZERO
    };
    let lines = match scroll.unit {
        MouseScrollUnit::Line => scroll.delta.y,
        MouseScrollUnit::Pixel => scroll.delta.y / 40.0,
    };
    if turn == Vec2::ZERO && lines == 0.0 {
        return;
    }
    for (mut orbit, mut transform) in &mut cameras {
        orbit.yaw -= turn.x;
        orbit.pitch = (orbit.pitch + turn.y).clamp(0.05, 1.5);
        orbit.distance = (orbit.distance * 0.9f32.powf(lines)).clamp(1.0, 200.0);
        *transform = orbit.transform();
    }
}
