//! `mesh-fire trace`: single geodesic traces with their polyline, and timed batches.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use glam::Vec3;
use mesh_fire::{Advance, Surface, SurfacePoint, SurfaceTangent, TracePath, TraceStop};
use serde::{Deserialize, Serialize};

use crate::spec::{PointSpec, Start};

/// End state of a trace, as written to JSON.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
pub struct EndJson {
    /// End face.
    pub face: u32,
    /// End barycentrics.
    pub bary: [f32; 3],
    /// Unit end direction in the end face's plane.
    pub dir: [f32; 3],
}

/// Output of a single trace.
#[derive(Debug, Serialize, Deserialize)]
pub struct SingleJson {
    /// Start, every crossing, end.
    pub points: Vec<[f32; 3]>,
    /// Face of each segment.
    pub faces: Vec<u32>,
    /// Arc length traced.
    pub length: f32,
    /// Whether a boundary stopped it.
    pub stopped_at_boundary: bool,
    /// Where it ended.
    pub end: EndJson,
}

/// One entry of a batch's STARTS.json.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchStart {
    /// Start face.
    pub face: u32,
    /// Start barycentrics.
    pub bary: [f32; 3],
    /// Start direction (3-D, projected onto the face).
    pub dir: [f32; 3],
    /// Arc length.
    pub length: f32,
}

/// One batch result.
#[derive(Debug, Serialize, Deserialize)]
pub struct BatchTraceJson {
    /// Where it ended.
    pub end: EndJson,
    /// Arc length traced.
    pub length: f32,
    /// Whether a boundary stopped it.
    pub stopped_at_boundary: bool,
    /// Edge plus vertex crossings.
    pub crossings: u32,
}

/// Output of a batch.
#[derive(Debug, Serialize, Deserialize)]
pub struct BatchJson {
    /// One result per start, in order.
    pub traces: Vec<BatchTraceJson>,
    /// Threads used for tracing.
    pub threads: usize,
    /// Seconds spent tracing (not parsing, building or I/O); only when asked for, so that
    /// output files are deterministic otherwise.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub wall_seconds: Option<f64>,
}

fn end_json(surface: &Surface, tangent: &SurfaceTangent) -> EndJson {
    EndJson {
        face: tangent.point.face,
        bary: tangent.point.bary,
        dir: surface.tangent_direction_3d(tangent).to_array(),
    }
}

fn check_length(length: f32) -> Result<()> {
    if !length.is_finite() || length < 0.0 {
        bail!("length {length} must be finite and >= 0");
    }
    Ok(())
}

/// One trace from `from` heading `dir` for `length`.
pub fn single(surface: &Surface, from: &PointSpec, dir: Vec3, length: f32) -> Result<SingleJson> {
    check_length(length)?;
    let start = from.resolve(surface)?;
    let mut tangent = match start {
        Start::Vertex(v) => surface.tangent_at_vertex(v, dir)?,
        Start::Point(p) => surface.tangent_at(p, dir)?,
    };
    let mut path = TracePath::default();
    let advance = surface.advance(&mut tangent, length, Some(&mut path));
    Ok(SingleJson {
        points: path.points.iter().map(|p| p.to_array()).collect(),
        faces: path.faces,
        length: advance.length,
        stopped_at_boundary: advance.stop == TraceStop::Boundary,
        end: end_json(surface, &tangent),
    })
}

/// Reads STARTS.json.
pub fn read_starts(path: &Path) -> Result<Vec<BatchStart>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: invalid batch file", path.display()))
}

/// Traces every start on `threads` threads; only the tracing is timed.
pub fn batch(
    surface: &Surface,
    starts: &[BatchStart],
    threads: usize,
    timings: bool,
) -> Result<BatchJson> {
    if threads == 0 {
        bail!("--threads must be at least 1");
    }
    let mut tangents = Vec::with_capacity(starts.len());
    let mut lengths = Vec::with_capacity(starts.len());
    for (i, s) in starts.iter().enumerate() {
        check_length(s.length).with_context(|| format!("batch entry {i}"))?;
        let dir = Vec3::from_array(s.dir);
        let tangent = surface
            .tangent_at(SurfacePoint::new(s.face, s.bary), dir)
            .with_context(|| format!("batch entry {i}"))?;
        tangents.push(tangent);
        lengths.push(s.length);
    }
    let mut advances = vec![
        Advance {
            length: 0.0,
            stop: TraceStop::Length,
            edge_crossings: 0,
            vertex_crossings: 0,
        };
        starts.len()
    ];
    let chunk = starts.len().div_ceil(threads).max(1);
    let clock = Instant::now();
    std::thread::scope(|scope| {
        for ((t, a), l) in tangents
            .chunks_mut(chunk)
            .zip(advances.chunks_mut(chunk))
            .zip(lengths.chunks(chunk))
        {
            scope.spawn(move || {
                for ((tangent, advance), &length) in t.iter_mut().zip(a.iter_mut()).zip(l) {
                    *advance = surface.advance(tangent, length, None);
                }
            });
        }
    });
    let wall_seconds = clock.elapsed().as_secs_f64();
    let traces = tangents
        .iter()
        .zip(&advances)
        .map(|(t, a)| BatchTraceJson {
            end: end_json(surface, t),
            length: a.length,
            stopped_at_boundary: a.stop == TraceStop::Boundary,
            crossings: a.crossings(),
        })
        .collect();
    Ok(BatchJson {
        traces,
        threads,
        wall_seconds: timings.then_some(wall_seconds),
    })
}
