//! Lighting fires ([`FireSim::ignite`]) and putting them out ([`FireSim::extinguish`]).

use glam::Vec3;

use super::{FireError, FireSim, MIN_FUEL};
use crate::front::{Front, FrontId, SampleState};
use crate::geodesic::SurfaceTangent;
use crate::surface::SurfacePoint;

/// Where to light a fire.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IgnitionSite {
    /// A welded vertex; samples spread over the vertex's total angle.
    Vertex(u32),
    /// A point on the surface.
    Surface(SurfacePoint),
    /// Any 3-D point (surface-local frame), projected to the closest surface point.
    Point(Vec3),
}

/// What an ignition did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ignition {
    /// A new front started, with this id.
    Started(FrontId),
    /// The ground there has already burnt: nothing happened.
    AlreadyBurnt,
    /// The ground there has no fuel or is wet: nothing happened.
    NotFlammable,
}

impl FireSim {
    /// Lights a fire. Igniting burnt, fuel-less or wet ground does nothing and says so.
    pub fn ignite(&mut self, site: IgnitionSite) -> Result<Ignition, FireError> {
        let time = self.time as f32;
        let n = self.settings.initial_samples;
        let mut tangents = Vec::with_capacity(n as usize);
        // A surface point at a corner is that vertex: its samples spread over the fan.
        let site = match site {
            IgnitionSite::Surface(p) => {
                let p = self.surface.validate_point(p)?;
                match p
                    .bary
                    .iter()
                    .position(|&b| f64::from(b) >= 1.0 - crate::VERTEX_TOLERANCE)
                {
                    Some(c) => IgnitionSite::Vertex(self.surface.face_verts(p.face)[c]),
                    None => IgnitionSite::Surface(p),
                }
            }
            other => other,
        };
        let mut closed = true;
        let seed_vertices: Vec<u32> = match site {
            IgnitionSite::Vertex(v) => {
                let kind = self.surface.check_vertex(v)?;
                if self.burn.is_burnt(v) {
                    return Ok(Ignition::AlreadyBurnt);
                }
                if !self.burn.can_burn(v, time) {
                    return Ok(Ignition::NotFlammable);
                }
                // Spread evenly over the vertex's total angle; at a boundary vertex from one
                // boundary edge to the other, as an open chain.
                closed = kind == crate::VertexKind::Interior;
                let steps = if closed { n } else { n - 1 };
                for k in 0..n {
                    if let Ok(t) = self
                        .surface
                        .tangent_at_vertex_fan(v, k as f32 / steps as f32)
                    {
                        tangents.push(t);
                    }
                }
                vec![v]
            }
            IgnitionSite::Surface(_) | IgnitionSite::Point(_) => {
                let point = match site {
                    IgnitionSite::Surface(p) => self.surface.validate_point(p)?,
                    IgnitionSite::Point(q) => self.surface.closest_point(q)?.point,
                    IgnitionSite::Vertex(_) => unreachable!("handled above"),
                };
                if self.is_burnt(point)? {
                    return Ok(Ignition::AlreadyBurnt);
                }
                let wet = self.corner_weight(point, |v| self.burn.wet_until[v as usize] > time);
                if self.interpolate(point.face, point.bary, &self.burn.fuel) < MIN_FUEL
                    || wet >= 0.5
                {
                    return Ok(Ignition::NotFlammable);
                }
                let [ex, ey, _] = self
                    .surface
                    .face_axes(point.face as usize)
                    .map(|a| a.as_vec3());
                for k in 0..n {
                    let a = std::f32::consts::TAU * k as f32 / n as f32;
                    if let Ok(t) = self.surface.tangent_at(point, ex * a.cos() + ey * a.sin()) {
                        tangents.push(t);
                    }
                }
                Vec::from(self.surface.face_verts(point.face))
            }
        };
        let id = self.next_front_id;
        self.next_front_id += 1;
        let start = self.samples.len() as u32;
        for t in &tangents {
            let s = self.sample_from(t, self.settings.speed);
            self.samples.push(s);
        }
        self.fronts.push(Front {
            id,
            ignited_at: time,
            closed,
            start,
            len: tangents.len() as u32,
            live: tangents.len() as u32,
        });
        if let IgnitionSite::Vertex(v) = site {
            self.pending_time[v as usize] = time;
            self.pending_front[v as usize] = id;
            self.touched.push(v);
            self.commit();
        }
        self.mark_reachable(&seed_vertices);
        self.max_samples = self.max_samples.max(self.samples.len());
        Ok(Ignition::Started(id))
    }

    /// Kills the samples within `radius` of `center` and wets the vertices there for
    /// `duration` seconds (they cannot burn, and burning ones stop). Returns the samples
    /// killed.
    pub fn extinguish(&mut self, center: Vec3, radius: f32, duration: f32) -> usize {
        let time = self.time as f32;
        let r2 = radius * radius;
        let until = time + duration.max(0.0);
        for (v, p) in self.vertex_pos.iter().enumerate() {
            if p.distance_squared(center) <= r2 {
                self.burn.wet_until[v] = self.burn.wet_until[v].max(until);
                self.wet_until = self.wet_until.max(until);
                self.burn.burn_out[v] = self.burn.burn_out[v].min(time);
                self.burning_until = self.burning_until.min(time);
            }
        }
        let mut killed = 0;
        for front in &mut self.fronts {
            for i in front.range() {
                if self.samples.alive[i] && self.samples.position[i].distance_squared(center) <= r2
                {
                    self.samples.alive[i] = false;
                    front.live -= 1;
                    killed += 1;
                }
            }
        }
        killed
    }

    pub(crate) fn sample_from(&mut self, t: &SurfaceTangent, speed: f32) -> SampleState {
        let id = self.next_sample_id;
        self.next_sample_id += 1;
        SampleState {
            face: t.point.face,
            bary: t.point.bary,
            dir: t.dir,
            position: self.point_position(t.point),
            direction: self.surface.tangent_direction_3d(t),
            speed,
            id,
            alive: true,
        }
    }

    /// Flood-fills reachability from newly lit vertices through flammable vertices.
    pub(crate) fn mark_reachable(&mut self, seeds: &[u32]) {
        self.stack.clear();
        for &v in seeds {
            if !self.reachable[v as usize] && self.burn.fuel[v as usize] > 0.0 {
                self.reachable[v as usize] = true;
                self.unburnt_reachable += usize::from(!self.burn.is_burnt(v));
                self.stack.push(v);
            }
        }
        while let Some(v) = self.stack.pop() {
            for &(f, _) in self.surface.vertex_faces(v) {
                for w in self.surface.face_verts(f) {
                    if !self.reachable[w as usize] && self.burn.fuel[w as usize] > 0.0 {
                        self.reachable[w as usize] = true;
                        self.unburnt_reachable += usize::from(!self.burn.is_burnt(w));
                        self.stack.push(w);
                    }
                }
            }
        }
    }
}
