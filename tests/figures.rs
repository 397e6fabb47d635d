//! The plan figures answer the engineer's question (issue 16, item 4): curve labels with
//! direction and radius, one per curve; violated stretches in red only when there are any;
//! the smallest clearance marked; no timings, so the same plan gives the same figure.

use tractrix::figures::{curve_bands, plan_figure, profiles_figure};
use tractrix::pipeline;
use tractrix::scenario::{builtin, Scenario};
use tractrix::sqp::Settings;

fn road(segments: &str) -> tractrix::road::Road {
    let text = format!(
        "[vehicle]\npreset = \"cebon-17m\"\n[road]\nleft_width = 5.0\nright_width = 5.0\nsegments = {segments}\n"
    );
    Scenario::from_toml(&text, "test").unwrap().road().unwrap()
}

#[test]
fn curve_labels_give_direction_and_radius_once_per_curve() {
    // Two equal left arcs in a row are one curve; the right arc after a line is another.
    let r = road(
        "[{ kind = \"arc\", length = 10.0, curvature = 0.05 }, { kind = \"arc\", length = 10.0, curvature = 0.05 }, { kind = \"line\", length = 5.0 }, { kind = \"arc\", length = 10.0, curvature = -0.03 }]",
    );
    let bands = curve_bands(&r);
    assert_eq!(bands.len(), 2, "{bands:?}");
    assert_eq!((bands[0].0, bands[0].1), (0.0, 20.0));
    assert_eq!(bands[0].2, "left, R 20.0 m");
    assert_eq!((bands[1].0, bands[1].1), (25.0, 35.0));
    assert_eq!(bands[1].2, "right, R 33.3 m");
    // A clothoid entry into an arc is one curve, labelled with its smallest radius.
    let r = road(
        "[{ kind = \"clothoid\", length = 10.0, curvature_start = 0.0, curvature_end = 0.08 }, { kind = \"arc\", length = 10.0, curvature = 0.08 }]",
    );
    assert_eq!(
        curve_bands(&r),
        vec![(0.0, 20.0, "left, R ≥ 12.5 m".to_string())]
    );
    // The paper's U-turn: one left curve of radius 1 / 0.065.
    let sc = builtin("paper-uturn").unwrap();
    let bands = curve_bands(&sc.road().unwrap());
    assert_eq!(bands.len(), 1);
    assert_eq!(bands[0].2, "left, R 15.4 m");
}

/// The figures' SVG text of a built-in at a coarse ds.
fn svgs(name: &str, ds: f64) -> (String, String) {
    let mut sc = builtin(name).unwrap();
    sc.planner.ds = ds;
    let pb = sc.problem().unwrap();
    let o = pipeline::run(&pb, &Settings::default());
    (
        plan_figure(name, &pb, &o).to_svg(),
        profiles_figure(name, &pb, &o).to_svg(),
    )
}

#[test]
fn the_same_plan_draws_the_same_figure() {
    // Two runs take different times; nothing in the figures may show it.
    assert_eq!(svgs("paper-uturn", 0.5), svgs("paper-uturn", 0.5));
}

#[test]
fn violations_are_red_only_where_there_are_any() {
    let red = "#cc0000";
    let (plan, profiles) = svgs("narrow-curve", 0.5);
    assert!(plan.contains(red) && plan.contains("Violation"), "map");
    assert!(
        profiles.contains(red) && profiles.contains("violated"),
        "profiles"
    );
    assert!(
        plan.contains("min clearance -"),
        "negative clearance marked"
    );
    let (plan, profiles) = svgs("paper-uturn", 0.5);
    assert!(!plan.contains(red) && !profiles.contains(red));
    assert!(plan.contains("min clearance 5.") && plan.contains(">start<"));
}
