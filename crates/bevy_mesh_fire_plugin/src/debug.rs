//! The debug view (feature `debug`), in the [`FireGizmos`] config group: every live front
//! as a line strip in world space, the wind as arrows on a grid over the flammable
//! surfaces, and a slice through each surface's closest-point grid.

use bevy::gizmos::config::GizmoConfigGroup;
use bevy::prelude::*;
use mesh_fire::{ClosestPointGrid, WindSource};

use crate::FireSystems;
use crate::surfaces::FireBody;
use crate::wind::WorldWind;

/// Arrows along each side of the wind grid.
const WIND_ARROWS: usize = 9;

/// Points along each side of a closest-point grid slice.
const SLICE_POINTS: usize = 24;

/// A slice shows the grid this many cells either side of the surface.
const SLICE_REACH_CELLS: f32 = 4.0;

/// Draws the fronts when [`FireGizmos::draw_fronts`] is on. Added by `MeshFirePlugin` with
/// the `debug` feature; it draws in apps with Bevy's `GizmoPlugin` (part of
/// `DefaultPlugins`) and does nothing in the others.
pub struct FireDebugPlugin;

impl Plugin for FireDebugPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<FireGizmos>();
    }

    fn finish(&self, app: &mut App) {
        // (A gizmo group needs Bevy's `GizmoPlugin`, which a game may add after this one:
        // every plugin is in by `finish`.)
        if app.is_plugin_added::<bevy::gizmos::GizmoPlugin>() {
            app.init_gizmo_group::<FireGizmos>().add_systems(
                PostUpdate,
                (draw_fronts, draw_wind, draw_distance_slices).in_set(FireSystems::Writeback),
            );
        }
    }
}

/// The fire's gizmo config group: what the debug view draws, and in which colour (line
/// width, depth bias and the like are the group's `GizmoConfig`).
///
/// ```
/// use bevy::prelude::*;
/// use bevy_mesh_fire_plugin::FireGizmos;
///
/// fn show_fronts(mut store: ResMut<GizmoConfigStore>) {
///     let (config, fire) = store.config_mut::<FireGizmos>();
///     fire.draw_fronts = true;
///     config.line.width = 3.0;
/// }
/// # let _ = show_fronts;
/// ```
#[derive(Clone, Debug, Reflect, GizmoConfigGroup)]
#[reflect(Clone, Default)]
pub struct FireGizmos {
    /// Draw every live front as a line strip (off by default).
    pub draw_fronts: bool,
    /// The fronts' colour.
    pub front_color: Color,
    /// Draw the wind the fire last sampled (the uniform wind, emitters and turbulence) as
    /// arrows on a grid over the built flammable surfaces, a quarter of a second's travel
    /// long (off by default).
    pub draw_wind: bool,
    /// The wind arrows' colour.
    pub wind_color: Color,
    /// Draw a horizontal slice through the middle of each built surface's closest-point
    /// grid (what flame particles read to touch and light it): crosses where the grid is
    /// within a few cells of the surface, red outside, blue inside, white on it (off by
    /// default).
    pub draw_distance_slices: bool,
}

impl Default for FireGizmos {
    fn default() -> Self {
        Self {
            draw_fronts: false,
            front_color: Color::srgb(1.0, 0.8, 0.1),
            draw_wind: false,
            wind_color: Color::srgb(0.5, 0.8, 1.0),
            draw_distance_slices: false,
        }
    }
}

/// Draws live fronts as line strips (debug view).
fn draw_fronts(
    mut gizmos: Gizmos<FireGizmos>,
    mut bodies: Query<(&mut FireBody, &GlobalTransform)>,
) {
    if !gizmos.config_ext.draw_fronts {
        return;
    }
    let colour = gizmos.config_ext.front_color;
    // (A step away is waited for, not landed: the debug view never changes the fire.)
    for (mut body, at) in &mut bodies {
        for front in body.sim.get().fronts() {
            // Break the strip at dead samples; close loops.
            let mut strip: Vec<Vec3> = Vec::new();
            let n = front.positions.len();
            for k in 0..n {
                if front.alive[k] {
                    strip.push(at.transform_point(front.positions[k]));
                } else if !strip.is_empty() {
                    gizmos.linestrip(strip.drain(..), colour);
                }
            }
            if front.front.closed && n > 2 && front.alive[0] && front.alive[n - 1] {
                strip.push(at.transform_point(front.positions[0]));
            }
            if strip.len() > 1 {
                gizmos.linestrip(strip, colour);
            }
        }
    }
}

/// Draws the wind as arrows over the built surfaces (debug view).
fn draw_wind(
    mut gizmos: Gizmos<FireGizmos>,
    wind: Res<WorldWind>,
    bodies: Query<(&FireBody, &GlobalTransform)>,
) {
    if !gizmos.config_ext.draw_wind {
        return;
    }
    let bounds = bodies
        .iter()
        .fold(None, |acc: Option<(Vec3, Vec3)>, (body, at)| {
            let (lo, hi) = world_bounds(body.shared.surface.bounds(), at);
            Some(acc.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))))
        });
    let Some(bounds) = bounds else {
        return;
    };
    let colour = gizmos.config_ext.wind_color;
    for (at, velocity) in wind_arrows(bounds, &wind.field, wind.time) {
        gizmos.arrow(at, at + velocity * 0.25, colour);
    }
}

/// Where the wind arrows stand (a square grid over `bounds` at its mid-height) and the wind
/// there at time `t`.
fn wind_arrows(bounds: (Vec3, Vec3), field: &impl WindSource, t: f32) -> Vec<(Vec3, Vec3)> {
    let (lo, hi) = bounds;
    let mid = (lo.y + hi.y) * 0.5;
    let steps = (WIND_ARROWS - 1) as f32;
    (0..WIND_ARROWS * WIND_ARROWS)
        .map(|k| {
            let (i, j) = ((k % WIND_ARROWS) as f32, (k / WIND_ARROWS) as f32);
            let at = Vec3::new(
                lo.x + (hi.x - lo.x) * i / steps,
                mid,
                lo.z + (hi.z - lo.z) * j / steps,
            );
            (at, field.sample(at, t))
        })
        .collect()
}

/// Draws each built surface's closest-point grid slice (debug view).
fn draw_distance_slices(
    mut gizmos: Gizmos<FireGizmos>,
    bodies: Query<(&FireBody, &GlobalTransform)>,
) {
    if !gizmos.config_ext.draw_distance_slices {
        return;
    }
    for (body, at) in &bodies {
        let grid = &body.shared.grid;
        let reach = SLICE_REACH_CELLS * grid.cell_size();
        let half = grid.cell_size() * 0.3;
        for (p, d) in distance_slice(grid) {
            let t = (d.abs() / reach).clamp(0.0, 1.0);
            let far = if d < 0.0 {
                LinearRgba::rgb(0.2, 0.4, 1.0)
            } else {
                LinearRgba::rgb(1.0, 0.25, 0.15)
            };
            let colour = LinearRgba::WHITE.mix(&far, t);
            gizmos.cross(
                Isometry3d::from_translation(at.transform_point(p)),
                half,
                colour,
            );
        }
    }
}

/// Points of the horizontal slice through the middle of `grid` (local frame) within
/// [`SLICE_REACH_CELLS`] cells of the surface, with their distances.
fn distance_slice(grid: &ClosestPointGrid) -> Vec<(Vec3, f32)> {
    // (Nodes span `dims - 1` cells; points sit at the centres of a square's cells.)
    let size = (grid.dims() - IVec3::ONE).as_vec3() * grid.cell_size();
    let (origin, reach) = (grid.origin(), SLICE_REACH_CELLS * grid.cell_size());
    let n = SLICE_POINTS as f32;
    (0..SLICE_POINTS * SLICE_POINTS)
        .filter_map(|k| {
            let (i, j) = (
                (k % SLICE_POINTS) as f32 + 0.5,
                (k / SLICE_POINTS) as f32 + 0.5,
            );
            let p = origin + Vec3::new(size.x * i / n, size.y * 0.5, size.z * j / n);
            let d = grid.distance(p)?;
            (d.abs() <= reach).then_some((p, d))
        })
        .collect()
}

/// The world-space box around a local box.
fn world_bounds([lo, hi]: [Vec3; 2], at: &GlobalTransform) -> (Vec3, Vec3) {
    (0..8).fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), k| {
        let corner = Vec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
        let p = at.transform_point(corner);
        (a.min(p), b.max(p))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh_fire::{CptSettings, Surface, WindField, WindPrimitive, shapes};

    #[test]
    fn wind_arrows_cover_the_box_and_carry_the_wind() {
        let mut field = WindField::new();
        field.add(WindPrimitive::Uniform {
            velocity: Vec3::new(1.0, 0.0, 0.5),
        });
        let arrows = wind_arrows(
            (Vec3::new(-1.0, 0.0, -2.0), Vec3::new(3.0, 2.0, 2.0)),
            &field,
            0.0,
        );
        assert_eq!(arrows.len(), WIND_ARROWS * WIND_ARROWS);
        assert!(
            arrows
                .iter()
                .all(|(p, w)| p.y == 1.0 && *w == Vec3::new(1.0, 0.0, 0.5))
        );
        let (lo, hi) = arrows
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), (p, _)| {
                (a.min(*p), b.max(*p))
            });
        assert_eq!((lo.x, lo.z, hi.x, hi.z), (-1.0, -2.0, 3.0, 2.0));
    }

    #[test]
    fn a_sphere_slice_lies_around_its_equator() {
        let surface = Surface::from_mesh(&shapes::icosphere(3)).unwrap();
        let grid = ClosestPointGrid::build(
            &surface,
            CptSettings {
                resolution: 32,
                ..CptSettings::default()
            },
        );
        let slice = distance_slice(&grid);
        assert!(slice.len() > 40, "{}", slice.len());
        let reach = SLICE_REACH_CELLS * grid.cell_size();
        for (p, d) in &slice {
            // The slice is the sphere's equatorial plane; each point's distance is its
            // distance to the unit circle there (negative inside), within a cell.
            assert!(p.y.abs() < grid.cell_size(), "{p}");
            let exact = Vec2::new(p.x, p.z).length() - 1.0;
            assert!((d - exact).abs() < grid.cell_size(), "{p}: {d} vs {exact}");
            assert!(d.abs() <= reach);
        }
        assert!(slice.iter().any(|(_, d)| *d < 0.0) && slice.iter().any(|(_, d)| *d > 0.0));
    }
}
