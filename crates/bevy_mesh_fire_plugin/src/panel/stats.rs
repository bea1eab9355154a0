//! The panel's statistics: the flame particle pool (use, drops, fronts the flames started),
//! the fronts' samples, and the mean burnt fraction over fire time as a small plot.

use bevy::prelude::*;
use bevy_egui::egui;

use super::{FirePanel, FirePanelState};
use crate::clock::Fire;
use crate::components::{FireState, SurfaceStatus};
use crate::diagnostics::{FIRE_STAGE_DIAGNOSTICS, FIRE_STEP_DIAGNOSTIC};

/// Points the plot keeps; past it every other point goes and the spacing doubles.
const HISTORY_POINTS: usize = 512;

/// Fire seconds between two points of a fresh history.
const HISTORY_SPACING: f64 = 0.25;

/// The mean burnt fraction of the built surfaces over fire time.
#[derive(Clone, Debug, Default)]
pub(crate) struct History {
    /// `(fire seconds, mean burnt fraction)`, in time order.
    pub(crate) points: Vec<(f64, f32)>,
    spacing: f64,
}

impl History {
    /// Whether a point at fire time `t` would be kept: a spacing past the last, or a clock
    /// that went back (a quick load, a reset clock), which starts the history over.
    fn due(&self, t: f64) -> bool {
        self.points
            .last()
            .is_none_or(|&(last, _)| t < last || t - last >= self.spacing())
    }

    fn spacing(&self) -> f64 {
        if self.spacing == 0.0 {
            HISTORY_SPACING
        } else {
            self.spacing
        }
    }

    /// Adds a point at fire time `t` if it is [`History::due`].
    pub(crate) fn record(&mut self, t: f64, burnt: f32) {
        if !self.due(t) {
            return;
        }
        self.spacing = self.spacing();
        if self.points.last().is_some_and(|&(last, _)| t < last) {
            self.points.clear();
            self.spacing = HISTORY_SPACING;
        }
        if self.points.len() == HISTORY_POINTS {
            // (Every other point, in place.)
            let mut k = 0;
            self.points.retain(|_| {
                k += 1;
                k % 2 == 1
            });
            self.spacing *= 2.0;
        }
        self.points.push((t, burnt));
    }
}

/// Records the mean burnt fraction after the fire's writeback, a point every spacing of
/// fire time while the panel is open (the surfaces are read only when a point is due).
pub(crate) fn record_history(
    time: Res<Time<Fire>>,
    states: Query<&FireState>,
    mut panel: ResMut<FirePanelState>,
) {
    let t = time.elapsed_secs_f64();
    if !panel.open || !panel.history.due(t) {
        return;
    }
    let (sum, n) = states
        .iter()
        .filter(|s| *s.status() == SurfaceStatus::Ready)
        .fold((0.0, 0u32), |(sum, n), s| (sum + s.burnt_fraction(), n + 1));
    if n > 0 {
        panel
            .bypass_change_detection()
            .history
            .record(t, sum / n as f32);
    }
}

/// The plot and the numbers.
pub(crate) fn ui(ui: &mut egui::Ui, panel: &mut FirePanel) {
    plot(ui, &panel.state.history.points);
    let particles = panel.flames.particles().len();
    let capacity = panel.settings.flames.capacity.max(1);
    let stats = panel.flames.stats();
    ui.horizontal(|ui| {
        ui.label("particles");
        ui.add(
            egui::ProgressBar::new(particles as f32 / capacity as f32)
                .desired_width(140.0)
                .text(format!("{particles} / {capacity}")),
        );
    });
    let dropped = format!("dropped (pool full) {}", stats.dropped);
    if stats.dropped > 0 {
        ui.colored_label(egui::Color32::YELLOW, dropped)
            .on_hover_text("Raise FireSettings::flames.capacity, or emit fewer");
    } else {
        ui.label(dropped);
    }
    ui.label(format!(
        "emitted {}, fronts lit by flames {}",
        stats.emitted, stats.ignitions
    ));
    let (samples, fronts, ready, failed) = panel.bodies.iter().fold(
        (0u64, 0u64, 0usize, 0usize),
        |(samples, fronts, ready, failed), row| {
            let s = row.state;
            (
                samples + u64::from(s.live_samples()),
                fronts + u64::from(s.front_count()),
                ready + usize::from(*s.status() == SurfaceStatus::Ready),
                failed + usize::from(matches!(s.status(), SurfaceStatus::Failed(_))),
            )
        },
    );
    ui.label(format!(
        "surfaces ready {ready}, failed {failed}; fronts started {fronts}, live samples {samples}"
    ));
    stage_times_ui(ui, panel);
}

/// Milliseconds per fire stage (smoothed), from Bevy's diagnostics.
fn stage_times_ui(ui: &mut egui::Ui, panel: &FirePanel) {
    let Some(store) = panel.diagnostics.as_ref() else {
        return;
    };
    let smoothed = |path: &bevy::diagnostic::DiagnosticPath| {
        store
            .get(path)
            .and_then(bevy::diagnostic::Diagnostic::smoothed)
    };
    let Some(step) = smoothed(&FIRE_STEP_DIAGNOSTIC) else {
        return;
    };
    ui.collapsing(format!("fire step {step:.2} ms per run"), |ui| {
        egui::Grid::new("bevy_mesh_fire stage times").show(ui, |ui| {
            for (stage, path) in &FIRE_STAGE_DIAGNOSTICS {
                ui.label(format!("{stage:?}"));
                ui.label(format!("{:.3} ms", smoothed(path).unwrap_or(0.0)));
                ui.end_row();
            }
        });
    });
}

/// Burnt fraction (0–100%) over fire time, drawn with the painter (no plot crate needed).
fn plot(ui: &mut egui::Ui, points: &[(f64, f32)]) {
    let size = egui::vec2(ui.available_width().max(120.0), 64.0);
    let (rect, response) = ui.allocate_exact_size(size, egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    painter.rect_filled(rect, 2.0, visuals.extreme_bg_color);
    let (Some(&(t0, _)), Some(&(t1, last))) = (points.first(), points.last()) else {
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "burnt over time: nothing built yet",
            egui::FontId::proportional(12.0),
            visuals.weak_text_color(),
        );
        return;
    };
    let span = (t1 - t0).max(1e-6);
    let line: Vec<egui::Pos2> = points
        .iter()
        .map(|&(t, f)| {
            egui::pos2(
                rect.left() + ((t - t0) / span) as f32 * rect.width(),
                rect.bottom() - f.clamp(0.0, 1.0) * rect.height(),
            )
        })
        .collect();
    painter.add(egui::Shape::line(
        line,
        egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 140, 40)),
    ));
    painter.text(
        rect.left_top() + egui::vec2(4.0, 2.0),
        egui::Align2::LEFT_TOP,
        format!("burnt {:.0}% at {t1:.1} s", last * 100.0),
        egui::FontId::proportional(12.0),
        visuals.text_color(),
    );
    response.on_hover_text("Mean burnt fraction of the built surfaces over fire time");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_history_thins_in_place_and_a_clock_going_back_restarts_it() {
        let mut h = History::default();
        // 500 s of fire, offered every eighth of a second: points a quarter second apart
        // at first, thinned at 128 s (512 points) and at 256 s.
        for k in 0..4000 {
            h.record(f64::from(k) * 0.125, k as f32);
        }
        assert!(h.points.len() <= HISTORY_POINTS);
        assert_eq!(h.points[0], (0.0, 0.0));
        assert!(h.points.windows(2).all(|w| w[1].0 > w[0].0));
        assert_eq!(h.spacing, 4.0 * HISTORY_SPACING);
        assert!(!h.due(h.points.last().unwrap().0 + HISTORY_SPACING));
        h.record(1.0, 0.5);
        assert_eq!(
            (h.points.as_slice(), h.spacing),
            (&[(1.0, 0.5)][..], HISTORY_SPACING)
        );
    }
}
