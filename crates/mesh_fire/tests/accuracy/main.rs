//! Fronts against exact geodesic distance on many mesh families (the accuracy matrix).
//!
//! Every case lights a calm fire (speed 1, no wind or slope) and compares each vertex's
//! arrival time with the polyhedral geodesic distance from the sources, computed by an
//! independent Steiner-graph oracle (`geodesic_oracle`). Run `cargo test --test accuracy --
//! --ignored --nocapture` for the larger sweep and the table.

mod cases;
mod debug;
mod harness;
mod oracle;

use harness::Outcome;

fn row(family: &str, site: &str, o: &Outcome) -> String {
    format!(
        "| {family} | {site} | {}/{} | {:.2}% | {:.2}% | {:.2} | {:.1}% | {} | {}+{} |",
        o.unburnt,
        o.reachable,
        100.0 * o.mean_error,
        100.0 * o.max_error,
        o.max_over_tolerance,
        100.0 * o.wrong_region,
        o.steps,
        o.relaxed.0,
        o.relaxed.1
    )
}

#[test]
#[ignore = "prints the whole table; slow in debug"]
fn table() {
    let seed = std::env::var("MESH_FIRE_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    println!("| family | lit | unburnt | mean | max | max/tol | wrong region | steps | relaxed |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let scale = std::env::var("MESH_FIRE_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let only = std::env::var("MESH_FIRE_FAMILY").unwrap_or_default();
    for family in cases::families(seed, true, scale) {
        if !family.case.name.contains(only.as_str()) {
            continue;
        }
        for (site, sites) in &family.sites {
            let o = family.case.burn(sites, None);
            println!("{}", row(&family.case.name, site, &o));
        }
    }
}
