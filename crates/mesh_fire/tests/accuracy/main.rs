//! Fronts against exact geodesic distance on many mesh families (the accuracy matrix).
//!
//! Every case lights a calm fire (speed 1, no wind or slope) and compares each vertex's
//! arrival time with the polyhedral geodesic distance from the sources, computed by an
//! independent Steiner-graph oracle (`geodesic_oracle`, its own error in `oracle.rs`).
//! Sources are fixed per family plus drawn at random: from a fixed seed in the quick matrix
//! (`cargo test`), and in the larger sweep from `MESH_FIRE_SEED` (CI fixes it; unset, each
//! run draws a new seed and prints it). The sweep and the table:
//! `cargo test --release -p mesh_fire --test accuracy -- --ignored --nocapture`;
//! `MESH_FIRE_SCALE`, `MESH_FIRE_FAMILY` and `MESH_FIRE_SITE` narrow the table (a site
//! name after `=` matches exactly), and
//! `MESH_FIRE_DUMP=file` writes each case's per-vertex `x y z arrival distance`, and
//! `MESH_FIRE_TRACE=file` every live sample after each step (`step x y z dx dz id`);
//! `MESH_FIRE_DT=f` runs the table at `f` times the automatic time step.

mod cases;
mod harness;
mod oracle;

use cases::Limits;
use glam::Vec3;
use harness::Outcome;
use mesh_fire::FireSimSettings;

fn seed() -> u64 {
    match std::env::var("MESH_FIRE_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        Some(seed) => seed,
        None => {
            let seed = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(1, |d| d.as_secs());
            println!("accuracy matrix: MESH_FIRE_SEED={seed}");
            seed
        }
    }
}

fn row(family: &str, site: &str, o: &Outcome) -> String {
    format!(
        "| {family} | {site} | {}/{} | {:.2}% | {:+.2}% | {:.2}% | {:.2} | {:.1}% | {} | {}+{} |",
        o.unburnt,
        o.reachable,
        100.0 * o.mean_error,
        100.0 * o.bias,
        100.0 * o.max_error,
        o.max_over_tolerance,
        100.0 * o.wrong_region,
        o.steps,
        o.relaxed.0,
        o.relaxed.1
    )
}

const HEADER: &str = "| family | lit | unburnt | mean | bias | max | max/tol | wrong region | steps | relaxed+corrected |\n|---|---|---|---|---|---|---|---|---|---|";

/// What is wrong with an outcome, if anything.
fn failures(o: &Outcome, limits: Limits) -> Vec<String> {
    let mut out = Vec::new();
    if o.unburnt > 0 {
        out.push(format!("{} reachable vertices never burnt", o.unburnt));
    }
    if o.burnt_unreachable > 0 {
        out.push(format!(
            "{} unreachable vertices burnt",
            o.burnt_unreachable
        ));
    }
    if o.mean_error > limits.mean {
        out.push(format!("mean error {:.3}%", 100.0 * o.mean_error));
    }
    if o.max_over_tolerance > limits.max_over_tolerance {
        out.push(format!(
            "max error {:.2} of the tolerance",
            o.max_over_tolerance
        ));
    }
    if o.wrong_region > limits.wrong_region {
        out.push(format!(
            "{:.2}% of the area burnt by another source's front",
            100.0 * o.wrong_region
        ));
    }
    out
}

/// The seed of the quick matrix's random sites.
const QUICK_SEED: u64 = 1;

/// Runs the cases `pick` selects at `scale`, and panics with the table of every failure.
fn run_matrix(scale: u32, seed: u64, pick: impl Fn(&str) -> bool) {
    let mut bad = Vec::new();
    for family in cases::families(seed, true, scale) {
        for (site, sites) in family.sites.iter().filter(|(s, _)| pick(s)) {
            let o = family.case.burn(sites, None);
            let f = failures(&o, cases::TARGET);
            if !f.is_empty() {
                bad.push(format!(
                    "{} ({})",
                    row(&family.case.name, site, &o),
                    f.join("; ")
                ));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "cases off target:\n{HEADER}\n{}",
        bad.join("\n")
    );
}

#[test]
fn every_family_burns_where_it_can_at_geodesic_distance() {
    // The fixed sites, one random point and two random points per family, from a fixed
    // seed: `cargo test` gives the same answer everywhere (the sweep draws new ones).
    run_matrix(1, QUICK_SEED, |site| {
        site.starts_with("vertex") || site == "random point" || site == "2 random points"
    });
}

#[test]
fn halving_the_step_converges() {
    for family in cases::families(QUICK_SEED, false, 1) {
        let (site, sites) = &family.sites[0];
        // Each finer step is held to the default step's outcome (the worst vertex moves by
        // a few tenths of the tolerance from one step size to the next with where samples
        // happen to fall, up and down: 0.71, 0.45, 0.80, 0.43 on the terrain).
        let mut first: Option<Outcome> = None;
        let fire = mesh_fire::FireSim::new(family.case.surface.clone(), FireSimSettings::default())
            .unwrap();
        for dt in [None, Some(0.5), Some(0.25)] {
            let dt = dt.map(|f| f * fire.dt());
            let o = family.case.burn(sites, dt);
            let name = format!("{} / {site} dt {dt:?}", family.case.name);
            assert_eq!(o.unburnt, 0, "{name}: {o:?}");
            if let Some(default) = &first {
                // Not larger, up to the noise of where samples happen to fall: a quarter of
                // the tolerance for the worst vertex, a tenth of a spacing on average.
                let spacing = f64::from(fire.spacing().1) / o.largest;
                assert!(
                    o.max_over_tolerance <= default.max_over_tolerance + 0.25,
                    "{name}: max {} of the tolerance, {} at the default step",
                    o.max_over_tolerance,
                    default.max_over_tolerance
                );
                assert!(
                    o.mean_error <= default.mean_error + 0.1 * spacing,
                    "{name}: mean {}, {} at the default step",
                    o.mean_error,
                    default.mean_error
                );
            }
            first.get_or_insert(o);
        }
    }
}

#[test]
fn windy_and_sloped_fires_burn_everything_they_reach_and_calm_is_their_limit() {
    for family in cases::families(QUICK_SEED, false, 1) {
        let (site, sites) = &family.sites[0];
        let calm = FireSimSettings {
            k_wind: 0.0,
            ..FireSimSettings::default()
        };
        let (_, calm_arrivals) = family.case.burn_with(sites, calm.clone(), Vec3::ZERO);
        // Strong wind: upwind the speed is clamped to a quarter; and a steep slope law.
        let windy = FireSimSettings {
            k_wind: 0.5,
            k_slope: 0.3,
            ..FireSimSettings::default()
        };
        let (o, _) = family
            .case
            .burn_with(sites, windy, Vec3::new(1.5, 0.0, 0.5));
        let name = format!("{} / {site}", family.case.name);
        assert_eq!(
            (o.unburnt, o.burnt_unreachable),
            (0, 0),
            "{name} in wind: {o:?}"
        );
        // A breath of wind changes the calm burn by no more than the accuracy allowed (where
        // samples fall and which swallow tails are cut may change; the burn may not).
        let breath = FireSimSettings {
            k_wind: 0.5,
            ..FireSimSettings::default()
        };
        let (o, breeze) = family
            .case
            .burn_with(sites, breath, Vec3::new(1e-3, 0.0, 0.0));
        assert_eq!(o.unburnt, 0, "{name} in a breath of wind");
        let worst = calm_arrivals
            .iter()
            .zip(&breeze)
            .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).abs()))
            .fold(0.0f32, f32::max);
        assert!(
            f64::from(worst) <= o.tolerance,
            "{name}: a breath of wind moved an arrival by {worst} (tolerance {})",
            o.tolerance
        );
    }
}

#[test]
#[ignore = "the larger sweep: every site, twice the resolution, release (CI runs it)"]
fn sweep_at_twice_the_resolution() {
    run_matrix(2, seed(), |_| true);
}

#[test]
#[ignore = "prints the whole table"]
fn table() {
    let scale = std::env::var("MESH_FIRE_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let only = std::env::var("MESH_FIRE_FAMILY").unwrap_or_default();
    println!("{HEADER}");
    for family in cases::families(seed(), true, scale) {
        if !family.case.name.contains(only.as_str()) {
            continue;
        }
        let only_site = std::env::var("MESH_FIRE_SITE").unwrap_or_default();
        for (site, sites) in
            family
                .sites
                .iter()
                .filter(|(s, _)| match only_site.strip_prefix('=') {
                    Some(exact) => s == exact,
                    None => s.contains(only_site.as_str()),
                })
        {
            // `MESH_FIRE_DT=f`: the automatic time step times `f`.
            let dt = std::env::var("MESH_FIRE_DT")
                .ok()
                .and_then(|f| f.parse::<f32>().ok())
                .map(|f| {
                    let fire = mesh_fire::FireSim::new(
                        family.case.surface.clone(),
                        FireSimSettings::default(),
                    );
                    f * fire.map_or(0.0, |f| f.dt())
                });
            let o = family.case.burn(sites, dt);
            println!("{}", row(&family.case.name, site, &o));
        }
    }
}
