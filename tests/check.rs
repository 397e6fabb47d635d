//! `tractrix check` against plans that are wrong in known ways. The correct plans are either
//! written here from the geometry (straight driving) or produced by the planner and then
//! edited; every expected failure (where, which body, by how much) is computed here,
//! independently of the program.

use serde_json::Value;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_tractrix");
const HEADER: &str =
    "s,x,y,heading,kappa,e_y,e_psi,beta,trailer_x,trailer_y,trailer_heading,trailer_e_y";

// scania-24m (DESIGN, Table 1).
const L1: f64 = 3.78;
const L1F: f64 = 1.46;
const L1R: f64 = 1.64;
const M1: f64 = -0.30;
const W: f64 = 2.54;
const L2: f64 = 13.97;
const L2R: f64 = 4.50;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("check")
        .join(name);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(BIN).args(args).output().expect("run tractrix");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn csv(rows: &[[f64; 12]]) -> String {
    let mut s = format!("{HEADER}\n");
    for r in rows {
        let line: Vec<String> = r.iter().map(|x| format!("{x}")).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// Runs `tractrix check --json` on a scenario text and plan rows.
fn check(name: &str, scenario: &str, rows: &[[f64; 12]]) -> (i32, Value) {
    let d = dir(name);
    let sc = d.join("scenario.toml");
    let plan = d.join("path.csv");
    std::fs::write(&sc, scenario).expect("write scenario");
    std::fs::write(&plan, csv(rows)).expect("write plan");
    let (code, out, err) = run(&[
        "check",
        sc.to_str().expect("utf-8"),
        plan.to_str().expect("utf-8"),
        "--json",
    ]);
    let v: Value = serde_json::from_str(&out)
        .unwrap_or_else(|e| panic!("check --json printed no JSON ({e}): {out} {err}"));
    (code, v)
}

fn failures(v: &Value) -> Vec<(String, String, f64, f64, bool)> {
    v["failures"]
        .as_array()
        .expect("failures")
        .iter()
        .map(|f| {
            (
                f["constraint"].as_str().unwrap_or("").to_string(),
                f["body"].as_str().unwrap_or("").to_string(),
                f["s"].as_f64().unwrap_or(f64::NAN),
                f["amount"].as_f64().unwrap_or(f64::NAN),
                f["between_samples"].as_bool().unwrap_or(false),
            )
        })
        .collect()
}

const STRAIGHT: &str = r#"
[vehicle]
preset = "scania-24m"
[road]
left_width = 3.0
right_width = 3.0
segments = [ { kind = "line", length = 60.0 } ]
[planner]
ds = 0.5
"#;

/// Driving straight along the x axis: exact for kappa = 0 and zero initial state.
fn straight_rows() -> Vec<[f64; 12]> {
    (0..=120)
        .map(|i| {
            let s = i as f64 * 0.5;
            [
                s,
                s,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                s + M1 - L2,
                0.0,
                0.0,
                0.0,
            ]
        })
        .collect()
}

fn with_obstacle(polygon: &str) -> String {
    format!("{STRAIGHT}\n[[obstacles]]\npolygon = {polygon}\n")
}

#[test]
fn straight_plan_passes() {
    let (code, v) = check("straight_ok", STRAIGHT, &straight_rows());
    assert_eq!(code, 0, "{v}");
    assert_eq!(v["ok"], Value::Bool(true));
    // The sides are 3 - W/2 from the edges.
    let c = v["min_clearance"].as_f64().expect("clearance");
    assert!((c - (3.0 - 0.5 * W)).abs() < 1e-9, "{c}");
}

#[test]
fn shifted_row_is_caught() {
    for (shift, name) in [(0.05, "shift_5cm"), (1e-5, "shift_10um")] {
        let mut rows = straight_rows();
        rows[40][2] += shift; // y of the row at s = 20
        let (code, v) = check(name, STRAIGHT, &rows);
        assert_eq!(code, 1, "{v}");
        let f = failures(&v);
        assert!(
            f.iter().any(|x| x.0 == "kinematics"
                && (x.2 - 20.0).abs() < 1e-9
                && (x.3 - shift).abs() < 1e-9),
            "shift {shift}: {f:?}"
        );
    }
}

#[test]
fn kappa_over_the_limit_is_caught() {
    let mut rows = straight_rows();
    rows[60][4] = 0.1 + 0.01; // max_curvature of scania-24m is 0.1
    let (code, v) = check("kappa_over", STRAIGHT, &rows);
    assert_eq!(code, 1);
    let f = failures(&v);
    let hit: Vec<_> = f.iter().filter(|x| x.0 == "curvature").collect();
    assert_eq!(hit.len(), 1, "{f:?}");
    assert!(
        (hit[0].2 - 30.0).abs() < 1e-9 && (hit[0].3 - 0.01).abs() < 1e-9,
        "{hit:?}"
    );
    // The jump from 0 to 0.11 also breaks the rate limit 0.1 * 0.5 (by 0.06), and the rows
    // after it no longer follow from the kappa column.
    assert!(f
        .iter()
        .any(|x| x.0 == "curvature_rate" && (x.3 - 0.06).abs() < 1e-9));
    assert!(f.iter().any(|x| x.0 == "kinematics"));
}

#[test]
fn body_corner_two_cm_inside_an_obstacle_is_caught() {
    // At the last row (s = 60) the tractor's front-left corner is at (60 + L1 + L1F, W/2).
    let (cx, cy) = (60.0 + L1 + L1F, 0.5 * W);
    let inside = format!(
        "[[{}, {}], [{}, {}], [{}, {}], [{}, {}]]",
        cx - 0.02,
        cy - 0.02,
        cx + 2.0,
        cy - 0.02,
        cx + 2.0,
        cy + 1.0,
        cx - 0.02,
        cy + 1.0
    );
    let (code, v) = check("corner_inside", &with_obstacle(&inside), &straight_rows());
    assert_eq!(code, 1, "{v}");
    let f = failures(&v);
    assert_eq!(f.len(), 1, "{f:?}");
    assert_eq!(
        (f[0].0.as_str(), f[0].1.as_str()),
        ("obstacle:0", "tractor")
    );
    assert!((f[0].2 - 60.0).abs() < 1e-9, "{f:?}");
    assert!((f[0].3 - 0.02).abs() < 1e-9, "depth {}", f[0].3);

    // The same box 2 cm clear of the corner passes.
    let outside = inside.replace(&format!("{}", cx - 0.02), &format!("{}", cx + 0.02));
    let (code, v) = check("corner_outside", &with_obstacle(&outside), &straight_rows());
    assert_eq!(code, 0, "{v}");
}

#[test]
fn clearance_below_the_motion_bound_is_flagged() {
    // A box 0.1 mm beside the tractor's left side over s = 30 .. 32: no sample overlaps it,
    // but between two samples 0.5 m apart the clearances cannot bound the motion.
    let y = 0.5 * W + 1e-4;
    let x0 = 30.0 + L1 + L1F;
    let poly = format!(
        "[[{x0}, {y}], [{}, {y}], [{}, 2.5], [{x0}, 2.5]]",
        x0 + 2.0,
        x0 + 2.0
    );
    let (code, v) = check("motion_bound", &with_obstacle(&poly), &straight_rows());
    assert_eq!(code, 1, "{v}");
    let f = failures(&v);
    assert!(
        !f.is_empty() && f.iter().all(|x| x.0 == "obstacle:0" && x.4),
        "{f:?}"
    );
    // 1 cm is enough: the bisection proves it.
    let y = 0.5 * W + 1e-2;
    let poly = format!(
        "[[{x0}, {y}], [{}, {y}], [{}, 2.5], [{x0}, 2.5]]",
        x0 + 2.0,
        x0 + 2.0
    );
    let (code, v) = check("motion_bound_ok", &with_obstacle(&poly), &straight_rows());
    assert_eq!(code, 0, "{v}");
}

#[test]
fn missing_row_and_wrong_spacing_are_caught() {
    let mut rows = straight_rows();
    rows.pop();
    let (code, v) = check("missing_row", STRAIGHT, &rows);
    assert_eq!(code, 1);
    assert!(failures(&v).iter().any(|x| x.0 == "sampling"));
    let mut rows = straight_rows();
    rows[10][0] += 0.01;
    let (code, v) = check("uneven", STRAIGHT, &rows);
    assert_eq!(code, 1);
    assert!(failures(&v).iter().any(|x| x.0 == "sampling"));
}

#[test]
fn column_inconsistent_with_the_poses_is_caught() {
    let mut rows = straight_rows();
    rows[7][5] = 0.2; // e_y says 0.2 m, the pose says 0
    let (code, v) = check("e_y_column", STRAIGHT, &rows);
    assert_eq!(code, 1);
    assert!(failures(&v)
        .iter()
        .any(|x| x.0 == "kinematics" && (x.2 - 3.5).abs() < 1e-9 && (x.3 - 0.2).abs() < 1e-9));
}

// The curve: a line, a 120-degree arc of radius 1/0.065 turning left, a line.
const K: f64 = 0.065;
const LINE: f64 = 20.0;
const TURN: f64 = 2.0 * PI / 3.0;

fn curve(left: f64) -> String {
    format!(
        r#"
[vehicle]
preset = "scania-24m"
[road]
left_width = {left}
right_width = 10.0
segments = [
  {{ kind = "line", length = {LINE} }},
  {{ kind = "arc", length = {}, curvature = {K} }},
  {{ kind = "line", length = {LINE} }},
]
[planner]
objective = "j1"
ds = 0.5
"#,
        TURN / K
    )
}

/// Lateral offset of a point from the curve's reference line, from the geometry: the foot
/// point on the first line, on the arc (centre (LINE, R)) or on the last line, whichever has
/// its foot inside its piece (the first line and the tangent extensions included).
fn lateral(p: [f64; 2]) -> f64 {
    let r = 1.0 / K;
    let c = [LINE, r];
    let phi = (p[1] - c[1]).atan2(p[0] - c[0]) + 0.5 * PI; // 0 at the start of the arc
                                                           // The last line never reaches back to x <= LINE here.
    if p[0] <= LINE && p[1] < r {
        return p[1];
    }
    if (0.0..=TURN).contains(&phi) {
        return r - (p[0] - c[0]).hypot(p[1] - c[1]);
    }
    let a = TURN - 0.5 * PI;
    let end = [c[0] + r * a.cos(), c[1] + r * a.sin()];
    let n = [-TURN.sin(), TURN.cos()];
    (p[0] - end[0]) * n[0] + (p[1] - end[1]) * n[1]
}

fn pt(x: f64, y: f64, th: f64, a: f64, b: f64) -> [f64; 2] {
    [
        x + a * th.cos() - b * th.sin(),
        y + a * th.sin() + b * th.cos(),
    ]
}

#[test]
fn trailer_side_bulging_over_the_edge_between_its_corners_is_caught() {
    // A correct plan from the planner on a wide road.
    let d = dir("bulge");
    let sc = d.join("wide.toml");
    std::fs::write(&sc, curve(10.0)).expect("write");
    let out = d.join("out");
    let (code, so, se) = run(&[
        "plan",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{so} {se}");
    let text = std::fs::read_to_string(out.join("path.csv")).expect("path.csv");
    let rows: Vec<[f64; 12]> = text
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            let mut r = [0.0; 12];
            r.copy_from_slice(&v[..12]);
            r
        })
        .collect();
    let (code, v) = check("bulge_wide", &curve(10.0), &rows);
    assert_eq!(code, 0, "the planner's plan must pass: {v}");

    // Leftmost reach over all rows: of any corner of either body, of the tractor's left side,
    // and of the trailer's left side between its corners (sampled every 5 mm).
    let (mut corners, mut tractor_side, mut trailer_side) =
        (f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    let h = 0.5 * W;
    for r in &rows {
        let (x1, y1, t1, x2, y2, t2) = (r[1], r[2], r[3], r[8], r[9], r[10]);
        for (a, b) in [(-L1R, h), (-L1R, -h), (L1 + L1F, h), (L1 + L1F, -h)] {
            corners = corners.max(lateral(pt(x1, y1, t1, a, b)));
        }
        for (a, b) in [(-L2R, h), (-L2R, -h), (L2, h), (L2, -h)] {
            corners = corners.max(lateral(pt(x2, y2, t2, a, b)));
        }
        let n = 2000;
        for j in 0..=n {
            let u = j as f64 / n as f64;
            let a1 = -L1R + u * (L1 + L1F + L1R);
            tractor_side = tractor_side.max(lateral(pt(x1, y1, t1, a1, h)));
            let a2 = -L2R + u * (L2 + L2R);
            trailer_side = trailer_side.max(lateral(pt(x2, y2, t2, a2, h)));
        }
    }
    let others = corners.max(tractor_side);
    assert!(
        trailer_side > others + 0.2,
        "set-up: trailer side {trailer_side}, others {others}"
    );
    // A left edge between the two: every corner (and the tractor) stays on the road, the
    // trailer's side bulges over it between its corners.
    let left = 0.5 * (trailer_side + others);
    let (code, v) = check("bulge_narrow", &curve(left), &rows);
    assert_eq!(code, 1, "{v}");
    let f = failures(&v);
    assert!(
        f.iter().all(|x| x.0 == "road_left" && x.1 == "trailer"),
        "{f:?}"
    );
    let worst = f.iter().map(|x| x.3).fold(0.0, f64::max);
    let want = trailer_side - left;
    assert!((worst - want).abs() < 1e-4, "bulge {worst} vs {want}");
}

#[test]
fn unreadable_plans_are_errors() {
    let d = dir("unreadable");
    let sc = d.join("s.toml");
    std::fs::write(&sc, STRAIGHT).expect("write");
    let mut rows = straight_rows();
    rows[3][9] = f64::NAN;
    let plan = d.join("nan.csv");
    std::fs::write(&plan, csv(&rows)).expect("write");
    let (code, _, err) = run(&["check", sc.to_str().unwrap(), plan.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("trailer_y") && err.contains("NaN"), "{err}");
}

#[test]
fn absurd_rows_are_checked_with_bounded_work() {
    // A curvature of 1e19 sends the re-integrated vehicle anywhere; the check must still end
    // with a verdict after a bounded number of poses (rows plus the bisection budget).
    let mut rows = straight_rows();
    rows[17][4] = 1e19;
    let (code, v) = check("absurd", STRAIGHT, &rows);
    assert_eq!(code, 1);
    let instants = v["instants"].as_u64().expect("instants") as usize;
    let budget = tractrix::verify::BISECTION_BUDGET_PER_INTERVAL * (rows.len() - 1);
    assert!(instants <= rows.len() + budget, "{instants}");
    assert!(failures(&v)
        .iter()
        .any(|x| x.0 == "curvature" && (x.2 - 8.5).abs() < 1e-9));
}

/// A corner that passes an obstacle vertex between two rows comes closest like `hypot(d, t)`
/// in the distance driven `t`: a dip far sharper than the road edges' between rows. The
/// plan (`tests/data/corner_dip`, cebon-17m at ds 0.5, from the IPOPT peer of
/// `benches/peer`, whose obstacle rows hold at 5 poses between samples) passes a box 0.042 m
/// away between two rows that are both more than 0.05 m from it, on a road whose edge is
/// closer still (0.047 m). The check must report the attained minimum. The truth is
/// computed here: the tractor's rear axle driven between the rows' poses on the circular arc
/// of each row's `kappa` (its length from the chord), 2000 poses per interval, the tractor's
/// rectangle against the box by polygon distance.
#[test]
fn obstacle_clearance_between_rows_is_the_attained_minimum() {
    use geo::{Distance, Euclidean, LineString, Polygon};
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/corner_dip");
    let (code, out, err) = run(&[
        "check",
        data.join("scenario.toml").to_str().expect("utf-8"),
        data.join("path.csv").to_str().expect("utf-8"),
        "--json",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let v: Value = serde_json::from_str(&out).expect("JSON");
    let reported = v["min_clearance_obstacle"].as_f64().expect("clearance");

    // cebon-17m's tractor (DESIGN, vehicle presets) and the scenario's box.
    let vehicle = tractrix::vehicle::Vehicle::preset("cebon-17m").expect("preset");
    let (rear, front) = vehicle.body_extent(tractrix::vehicle::Body::LEAD);
    let h = 0.5 * vehicle.width;
    let sc: toml::Table = std::fs::read_to_string(data.join("scenario.toml"))
        .expect("scenario")
        .parse()
        .expect("TOML");
    let corners: Vec<(f64, f64)> = sc["obstacles"][0]["polygon"]
        .as_array()
        .expect("polygon")
        .iter()
        .map(|p| (p[0].as_float().unwrap(), p[1].as_float().unwrap()))
        .collect();
    let obstacle = Polygon::new(LineString::from(corners), vec![]);
    let rows: Vec<[f64; 4]> = std::fs::read_to_string(data.join("path.csv"))
        .expect("plan")
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [c[1], c[2], c[3], c[4]]
        })
        .collect();
    let tractor = |x: f64, y: f64, th: f64| {
        let pts: Vec<(f64, f64)> = [(rear, -h), (front, -h), (front, h), (rear, h)]
            .iter()
            .map(|&(a, b)| {
                let p = pt(x, y, th, a, b);
                (p[0], p[1])
            })
            .collect();
        Polygon::new(LineString::from(pts), vec![])
    };
    let mut truth = f64::INFINITY;
    let mut at_rows = f64::INFINITY;
    for w in rows.windows(2) {
        let ([x, y, th, k], [x1, y1, ..]) = (w[0], w[1]);
        at_rows = at_rows.min(Euclidean.distance(&tractor(x, y, th), &obstacle));
        let chord = (x1 - x).hypot(y1 - y);
        let l = if k.abs() > 1e-12 {
            2.0 * (0.5 * chord * k.abs()).asin() / k.abs()
        } else {
            chord
        };
        for m in 1..2000 {
            let t = l * m as f64 / 2000.0;
            let (dx, dy) = if k.abs() > 1e-12 {
                ((k * t).sin() / k, (1.0 - (k * t).cos()) / k)
            } else {
                (t, 0.0)
            };
            let (px, py) = (
                x + dx * th.cos() - dy * th.sin(),
                y + dx * th.sin() + dy * th.cos(),
            );
            truth = truth.min(Euclidean.distance(&tractor(px, py, th + k * t), &obstacle));
        }
    }
    assert!(
        at_rows > 0.05 && truth < 0.045,
        "rows {at_rows}, between {truth}"
    );
    assert!(
        (reported - truth).abs() <= 1e-4,
        "reported {reported} m, attained {truth} m"
    );
}
