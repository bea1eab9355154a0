//! `mesh-fire`: headless traces and fire runs on mesh files. See `--help`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;

use anyhow::Result;
use clap::{Parser, Subcommand};
use glam::Vec3;
use mesh_fire_cli::progress::Progress;
use mesh_fire_cli::spec::{PointSpec, parse_vec3};
use mesh_fire_cli::{burn, load_surface, trace, write_json};

#[derive(Parser)]
#[command(
    name = "mesh-fire",
    version,
    about = "Fire spreading over triangle meshes, headless."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// No progress bar (shown on stderr only when it is a terminal).
    #[arg(long, short, global = true)]
    quiet: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Trace discrete straightest geodesics on a mesh.
    Trace(TraceArgs),
    /// Run a headless fire simulation on a mesh.
    Burn(BurnArgs),
}

#[derive(clap::Args)]
struct BurnArgs {
    /// Mesh file (.obj, .gltf, .glb, .ply).
    mesh: PathBuf,
    /// Ignition: vertex:I, face:F:B0,B1,B2 or point:X,Y,Z (repeatable; the k-th is front k-1).
    #[arg(long, required = true, allow_hyphen_values = true)]
    ignite: Vec<PointSpec>,
    /// Output JSON file (`-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Base front speed, mesh units per second.
    #[arg(long, default_value_t = 1.0)]
    speed: f32,
    /// Uniform large-scale wind X,Y,Z.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_vec3, default_value = "0,0,0")]
    wind: Vec3,
    /// Small-scale turbulence: RMS speed of a Stam–Fiume field tiling the mesh's largest
    /// extent (eddies down to 1/8 of it), repeating every 8 s.
    #[arg(long, default_value_t = 0.0)]
    turbulence: f32,
    /// Seed of the turbulence.
    #[arg(long, default_value_t = 0)]
    wind_seed: u64,
    /// Wind coefficient k_wind.
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    k_wind: f32,
    /// Slope coefficient k_slope.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    k_slope: f32,
    /// Gravity X,Y,Z.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_vec3, default_value = "0,-1,0")]
    gravity: Vec3,
    /// Fixed time step (automatic from the mesh size).
    #[arg(long)]
    dt: Option<f32>,
    /// Stop at simulated time T.
    #[arg(long)]
    until: Option<f32>,
    /// Simulation seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Enable flame particles and remote ignition.
    #[arg(long)]
    flames: bool,
    /// Threads (all cores by default; results are the same for any count).
    #[arg(long, default_value_t = available_threads())]
    threads: usize,
    /// Add the simulation's wall-clock seconds to the stats (otherwise two identical runs
    /// write identical files).
    #[arg(long)]
    timings: bool,
}

#[derive(clap::Args)]
struct TraceArgs {
    /// Mesh file (.obj, .gltf, .glb, .ply).
    mesh: PathBuf,
    /// Start: vertex:I, face:F:B0,B1,B2 or point:X,Y,Z (single trace).
    #[arg(long, allow_hyphen_values = true)]
    from: Option<PointSpec>,
    /// Start direction X,Y,Z (single trace).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_vec3)]
    dir: Option<Vec3>,
    /// Arc length (single trace).
    #[arg(long)]
    length: Option<f32>,
    /// STARTS.json with many traces: [{"face", "bary", "dir", "length"}, ...].
    #[arg(long, conflicts_with_all = ["from", "dir", "length"])]
    batch: Option<PathBuf>,
    /// Output JSON file (`-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// Threads for --batch (all cores by default; the traces are the same for any count).
    #[arg(long, default_value_t = available_threads())]
    threads: usize,
    /// Add the tracing's wall-clock seconds to a batch's output.
    #[arg(long)]
    timings: bool,
}

/// The machine's cores (the default thread count).
fn available_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// Runs a command; warnings are returned so that they are printed only on success (a
/// failed run prints exactly one line).
/// A usage error found after parsing (arguments that only make sense together): exits 2,
/// like clap's own.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct UsageError(&'static str);

fn run(cli: Cli) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    let warn = |w: &str| warnings.push(format!("mesh-fire: warning: {w}"));
    // Erased when it goes out of scope, before `main` prints warnings or the error.
    let mut progress = Progress::stderr(cli.quiet);
    match cli.command {
        Command::Burn(args) => {
            let options = burn::BurnOptions {
                ignite: args.ignite,
                speed: args.speed,
                wind: args.wind,
                turbulence: args.turbulence,
                wind_seed: args.wind_seed,
                k_wind: args.k_wind,
                k_slope: args.k_slope,
                gravity: args.gravity,
                dt: args.dt,
                until: args.until,
                seed: args.seed,
                flames: args.flames,
                threads: args.threads,
                timings: args.timings,
            };
            progress.update(None, || {
                format!("mesh-fire: building the surface of {}", args.mesh.display())
            });
            let surface = load_surface(&args.mesh, warn)?;
            let out = burn::burn_reporting(std::sync::Arc::new(surface), &options, |p| {
                progress.update(Some(p.burnt_fraction), || {
                    format!(
                        "burnt, t = {:.2} s, {} samples, {} particles",
                        p.time, p.live_samples, p.particles
                    )
                });
            })?;
            write_json(&args.out, &out)?;
        }
        Command::Trace(args) => {
            if let Some(batch) = &args.batch {
                let starts = trace::read_starts(batch)?;
                let surface = load_surface(&args.mesh, warn)?;
                let out = trace::batch(&surface, &starts, args.threads, args.timings)?;
                write_json(&args.out, &out)?;
            } else {
                let (Some(from), Some(dir), Some(length)) = (args.from, args.dir, args.length)
                else {
                    return Err(UsageError(
                        "a single trace needs --from, --dir and --length (or use --batch)",
                    )
                    .into());
                };
                let surface = load_surface(&args.mesh, warn)?;
                let out = trace::single(&surface, &from, dir, length)?;
                write_json(&args.out, &out)?;
            }
        }
    }
    Ok(warnings)
}

/// The last panic's message; the hook records it instead of printing a backtrace.
static PANIC: Mutex<Option<String>> = Mutex::new(None);

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut slot) = PANIC.lock() {
            *slot = Some(info.to_string());
        }
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                eprintln!("mesh-fire: error: a subcommand is required (try mesh-fire --help)");
                return ExitCode::from(2);
            }
            // clap's message without its usage block, on one line.
            let text = e.render().to_string();
            let message: Vec<&str> = text
                .lines()
                .take_while(|l| !l.starts_with("Usage:"))
                .filter(|l| !l.trim().is_empty() && !l.starts_with("For more information"))
                .collect();
            let message = one_line(&message.join(" "));
            let message = message.strip_prefix("error: ").unwrap_or(&message);
            eprintln!("mesh-fire: error: {message}");
            return ExitCode::from(2);
        }
    };
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(warnings)) => {
            for w in warnings {
                eprintln!("{w}");
            }
            ExitCode::SUCCESS
        }
        Ok(Err(e)) => {
            eprintln!("mesh-fire: error: {}", one_line(&format!("{e:#}")));
            if e.is::<UsageError>() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
        Err(_) => {
            let msg = PANIC
                .lock()
                .ok()
                .and_then(|m| m.clone())
                .unwrap_or_default();
            eprintln!("mesh-fire: error: internal error: {}", one_line(&msg));
            ExitCode::FAILURE
        }
    }
}
