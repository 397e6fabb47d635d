//! s-dependent road widths in the scenario file (DESIGN "Scenario file": `left_width =
//! [[s, w], ...]`): their interpolation, the TOML round trip, and a corner widening that the
//! planner uses and the checker verifies against exactly the widened edges.

use geo::{Distance, Euclidean, Intersects, LineString, Polygon};
use tractrix::pipeline::{self, PlanStatus};
use tractrix::plan::Plan;
use tractrix::scenario::{Scenario, WidthSpec};
use tractrix::sqp::Settings;
use tractrix::verify;

/// The built-in `narrow-curve` road (cebon-17m, 60 degrees at radius 20 m, 1.8 m each side),
/// with the given widths.
fn curve(left: &str, right: &str) -> String {
    format!(
        r#"name = "corner-widening"
[vehicle]
preset = "cebon-17m"
[road]
left_width = {left}
right_width = {right}
segments = [
  {{ kind = "line", length = 5.0 }},
  {{ kind = "arc", length = 20.943951023931955, curvature = 0.05 }},
  {{ kind = "line", length = 5.0 }},
]
[planner]
ds = 0.5
"#
    )
}

/// Widening inside the curve (left) to 4 m and outside to 2.6 m, ramped in and out.
const LEFT: &str = "[[0.0, 1.8], [5.0, 1.8], [10.0, 4.0], [26.0, 4.0], [32.0, 1.8]]";
const RIGHT: &str = "[[0.0, 1.8], [8.0, 1.8], [14.0, 2.6], [24.0, 2.6], [30.0, 1.8]]";

/// Piecewise-linear interpolation with constant ends, written here from the DESIGN text.
fn station_width(st: &[(f64, f64)], s: f64) -> f64 {
    if s <= st[0].0 {
        return st[0].1;
    }
    for w in st.windows(2) {
        let ((s0, w0), (s1, w1)) = (w[0], w[1]);
        if s <= s1 {
            return w0 + (w1 - w0) * (s - s0) / (s1 - s0);
        }
    }
    st[st.len() - 1].1
}

const LEFT_ST: [(f64, f64); 5] = [
    (0.0, 1.8),
    (5.0, 1.8),
    (10.0, 4.0),
    (26.0, 4.0),
    (32.0, 1.8),
];
const RIGHT_ST: [(f64, f64); 5] = [
    (0.0, 1.8),
    (8.0, 1.8),
    (14.0, 2.6),
    (24.0, 2.6),
    (30.0, 1.8),
];

#[test]
fn stations_are_linear_between_and_constant_beyond() {
    let sc = Scenario::from_toml(&curve(LEFT, RIGHT), "test").expect("parse");
    let road = sc.road().expect("road");
    // The two sides have different stations; both must hold exactly, on and off stations,
    // before the first and after the last.
    for j in -40..=400 {
        let s = j as f64 * 0.1;
        for (side, st, got) in [
            ("left", &LEFT_ST, road.left_width(s)),
            ("right", &RIGHT_ST, road.right_width(s)),
        ] {
            let want = station_width(st, s);
            assert!(
                (got - want).abs() < 1e-12,
                "{side} width at s = {s}: {got} vs {want}"
            );
        }
    }
    // A number is still a constant width; integers are numbers too.
    let sc = Scenario::from_toml(&curve("3", "2.5"), "test").expect("parse");
    let road = sc.road().expect("road");
    assert_eq!((road.left_width(-5.0), road.right_width(100.0)), (3.0, 2.5));
    // One station is a constant width.
    let sc = Scenario::from_toml(&curve("[[12.0, 3.0]]", "2.5"), "test").expect("parse");
    let road = sc.road().expect("road");
    assert_eq!((road.left_width(-5.0), road.left_width(50.0)), (3.0, 3.0));
}

#[test]
fn stations_round_trip_through_to_toml() {
    let sc = Scenario::from_toml(&curve(LEFT, "2.0"), "test").expect("parse");
    assert_eq!(
        sc.road.left_width,
        Some(WidthSpec::stations(LEFT_ST)),
        "stations as written"
    );
    let text = sc.to_toml();
    assert!(
        text.contains("left_width = [\n") || text.contains("left_width = [["),
        "stations are written as a table: {text}"
    );
    assert!(text.contains("right_width = 2.0"), "{text}");
    let back = Scenario::from_toml(&text, "round trip").expect("re-parse");
    assert_eq!(back, sc);
    assert_eq!(back.road().unwrap().widths, sc.road().unwrap().widths);
}

/// Body rectangles of a path.csv row, built here from the cebon-17m dimensions (DESIGN
/// Table 2) and the row's poses.
fn rectangles(plan: &Plan) -> Vec<Polygon<f64>> {
    let (l1, l1f, l1r, w, l2r) = (3.47, 1.16, 1.34, 2.54, 3.03);
    let l2 = 9.40;
    let rect = |x: f64, y: f64, th: f64, back: f64, front: f64| {
        let (c, s) = (th.cos(), th.sin());
        let p = |a: f64, b: f64| (x + a * c - b * s, y + a * s + b * c);
        Polygon::new(
            LineString::from(vec![
                p(-back, -w / 2.0),
                p(front, -w / 2.0),
                p(front, w / 2.0),
                p(-back, w / 2.0),
            ]),
            vec![],
        )
    };
    plan.samples
        .iter()
        .flat_map(|p| {
            [
                rect(
                    p.tractor().x,
                    p.tractor().y,
                    p.tractor().theta,
                    l1r,
                    l1 + l1f,
                ),
                rect(p.trailer().x, p.trailer().y, p.trailer().theta, l2r, l2),
            ]
        })
        .collect()
}

/// The road edges as Cartesian polylines from the reference line and the station widths
/// interpolated here (every 5 cm, stations included).
fn edges(sc: &Scenario, left: &[(f64, f64)], right: &[(f64, f64)]) -> [LineString<f64>; 2] {
    let road = sc.road().expect("road");
    let mut s: Vec<f64> = (-400..=800).map(|j| j as f64 * 0.05).collect();
    s.extend(left.iter().chain(right).map(|p| p.0));
    s.sort_by(f64::total_cmp);
    let line = |st: &[(f64, f64)], sign: f64| {
        LineString::from(
            s.iter()
                .map(|&x| {
                    let p = road.frame(x).offset(sign * station_width(st, x));
                    (p[0], p[1])
                })
                .collect::<Vec<_>>(),
        )
    };
    [line(left, 1.0), line(right, -1.0)]
}

#[test]
fn corner_widening_plans_and_is_checked_against_the_widened_edges() {
    let narrow = Scenario::from_toml(&curve("1.8", "1.8"), "narrow").expect("parse");
    let out = pipeline::run(&narrow.problem().expect("problem"), &Settings::default());
    assert_ne!(
        out.checked.status,
        PlanStatus::Optimal,
        "the unwidened curve is infeasible"
    );

    let wide = Scenario::from_toml(&curve(LEFT, RIGHT), "widened").expect("parse");
    let problem = wide.problem().expect("problem");
    let out = pipeline::run(&problem, &Settings::default());
    assert_eq!(out.checked.status, PlanStatus::Optimal);
    assert!(out.checked.verified);

    // Independent geometry: no body rectangle at a sample touches the widened edges, and
    // some crosses the unwidened ones (the plan needs the widening on both sides).
    let rects = rectangles(&out.checked.plan);
    let [wl, wr] = edges(&wide, &LEFT_ST, &RIGHT_ST);
    let nearest = rects
        .iter()
        .map(|r| Euclidean.distance(r, &wl).min(Euclidean.distance(r, &wr)))
        .fold(f64::INFINITY, f64::min);
    assert!(nearest > 0.0, "a body touches a widened edge");
    let [nl, nr] = edges(&wide, &[(0.0, 1.8)], &[(0.0, 1.8)]);
    assert!(
        rects.iter().any(|r| r.intersects(&nl)),
        "left widening unused"
    );
    assert!(
        rects.iter().any(|r| r.intersects(&nr)),
        "right widening unused"
    );

    // Euclidean distance to an edge is at most the lateral clearance the metrics measure
    // (the edge point on the same normal is one candidate).
    let lateral = out.metrics.min_clearance_road;
    assert!(
        nearest <= lateral + 1e-4,
        "geometry {nearest} vs metrics {lateral}"
    );

    // The checker uses exactly these edges: moving every station inwards by a little less
    // than the clearance it proves keeps the plan valid; by a little more than the smallest
    // clearance over the motion makes it fail.
    let rep = verify::check_problem(&problem, &out.checked.plan);
    assert!(rep.ok);
    let (proved, least) = (rep.min_clearance_proved, rep.min_clearance);
    assert!(
        0.0 < proved && proved <= least && least <= lateral + 1e-9,
        "proved {proved}, over the motion {least}, at the samples {lateral}"
    );
    for (delta, ok) in [(proved - 0.002, true), (least + 0.002, false)] {
        let shift = |st: &[(f64, f64)]| {
            format!(
                "[{}]",
                st.iter()
                    .map(|(s, w)| format!("[{s}, {}]", w - delta))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        let sc = Scenario::from_toml(&curve(&shift(&LEFT_ST), &shift(&RIGHT_ST)), "shifted")
            .expect("parse");
        let rep = verify::check_problem(&sc.problem().expect("problem"), &out.checked.plan);
        assert_eq!(rep.ok, ok, "edges moved in by {delta} m");
    }
}
