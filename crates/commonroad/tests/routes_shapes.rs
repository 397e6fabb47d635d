//! Routes (following successors, adjacency over both directions) and shapes on small
//! hand-made maps whose answers are known.

mod common;

use approx::assert_relative_eq;
use common::{doc, straight_lanelet};
use tractrix_commonroad::{build_route, parse_str, Pose, RouteEnd, Shape, CIRCLE_SIDES};

/// Lanelet `id` from x0 to x1 driven backwards (towards -x), between y0 and y0 + w.
fn backward_lanelet(id: i64, x0: f64, x1: f64, y0: f64, w: f64, extra: &str) -> String {
    format!(
        "<lanelet id=\"{id}\"><leftBound><point><x>{x1}</x><y>{y0}</y></point><point><x>{x0}</x><y>{y0}</y></point></leftBound><rightBound><point><x>{x1}</x><y>{yl}</y></point><point><x>{x0}</x><y>{yl}</y></point></rightBound>{extra}</lanelet>",
        yl = y0 + w
    )
}

#[test]
fn road_edges_cross_opposite_and_same_direction_neighbours() {
    // 1 (forward, y 0..3.5), left neighbour 2 driven backwards (y 3.5..7), beyond it
    // lanelet 4 driven backwards too (y 7..10); right neighbour 3 forward (y -3..0).
    let xml = doc(&[
        straight_lanelet(
            1,
            0.0,
            10.0,
            0.0,
            3.5,
            r#"<adjacentLeft ref="2" drivingDir="opposite"/><adjacentRight ref="3" drivingDir="same"/>"#,
        ),
        // seen from 2 (driven backwards), lanelet 1 is on its left, lanelet 4 on its right
        backward_lanelet(
            2,
            0.0,
            10.0,
            3.5,
            3.5,
            r#"<adjacentLeft ref="1" drivingDir="opposite"/><adjacentRight ref="4" drivingDir="same"/>"#,
        ),
        straight_lanelet(3, 0.0, 10.0, -3.0, 3.0, r#"<adjacentLeft ref="1" drivingDir="same"/>"#),
        backward_lanelet(4, 0.0, 10.0, 7.0, 3.0, r#"<adjacentLeft ref="2" drivingDir="same"/>"#),
    ]
    .concat());
    let map = parse_str(&xml).unwrap();
    let r = build_route(&map, &[1]).unwrap();
    let leg = &r.legs[0];
    assert_eq!(leg.left_neighbours, vec![2, 4]);
    assert_eq!(leg.right_neighbours, vec![3]);
    // in the route's direction (+x), at y = 10 and y = -3
    assert_eq!(leg.road_left, vec![[0.0, 10.0], [10.0, 10.0]]);
    assert_eq!(leg.road_right, vec![[0.0, -3.0], [10.0, -3.0]]);
    assert_eq!(leg.left, vec![[0.0, 3.5], [10.0, 3.5]]);
    assert_eq!(leg.bounds(true).0, leg.road_left.as_slice());
    // seen from 2, driven backwards: its road reaches lanelet 3's right bound on its left
    let r = build_route(&map, &[2]).unwrap();
    assert_eq!(r.legs[0].left_neighbours, vec![1, 3]);
    assert_eq!(r.legs[0].road_left, vec![[10.0, -3.0], [0.0, -3.0]]);
    assert_eq!(r.legs[0].centre, vec![[10.0, 5.25], [0.0, 5.25]]);
}

#[test]
fn following_stops_at_forks_dead_ends_and_loops() {
    let xml = doc(&[
        straight_lanelet(1, 0.0, 10.0, 0.0, 3.0, r#"<successor ref="2"/>"#),
        straight_lanelet(
            2,
            10.0,
            20.0,
            0.0,
            3.0,
            r#"<successor ref="3"/><successor ref="4"/>"#,
        ),
        straight_lanelet(3, 20.0, 30.0, 0.0, 3.0, r#"<successor ref="5"/>"#),
        straight_lanelet(4, 20.0, 30.0, 0.0, 3.0, ""),
        straight_lanelet(5, 30.0, 40.0, 0.0, 3.0, r#"<successor ref="3"/>"#),
    ]
    .concat());
    let map = parse_str(&xml).unwrap();
    let r = build_route(&map, &[1]).unwrap();
    assert_eq!(
        (r.lanelets(), r.end),
        (vec![1, 2], RouteEnd::Fork(vec![3, 4]))
    );
    let r = build_route(&map, &[4]).unwrap();
    assert_eq!(r.end, RouteEnd::DeadEnd);
    let r = build_route(&map, &[3]).unwrap();
    assert_eq!((r.lanelets(), r.end), (vec![3, 5], RouteEnd::LoopClosed(3)));
    let r = build_route(&map, &[1, 2, 4]).unwrap();
    assert_eq!(
        (r.lanelets(), r.end.clone()),
        (vec![1, 2, 4], RouteEnd::Complete)
    );
    // shared joint vertices appear once: 3 lanelets of 2 vertices give 4 centre vertices
    assert_eq!(
        r.centre(),
        vec![[0.0, 1.5], [10.0, 1.5], [20.0, 1.5], [30.0, 1.5]]
    );
    assert_relative_eq!(r.length(), 30.0);
    let e = build_route(&map, &[3, 5, 3]).unwrap_err().to_string();
    assert!(e.contains("lanelet 3 appears twice"), "{e}");
}

#[test]
fn shapes_are_placed_by_the_initial_pose() {
    let pose = Pose {
        position: [10.0, 5.0],
        orientation: std::f64::consts::FRAC_PI_2,
    };
    // a rectangle whose centre is offset in the obstacle frame: rotated with it
    let r = Shape::Rectangle {
        length: 4.0,
        width: 2.0,
        center: [1.0, 0.0],
        orientation: 0.1,
    }
    .placed(&pose);
    let Shape::Rectangle {
        center,
        orientation,
        ..
    } = r
    else {
        panic!()
    };
    assert_relative_eq!(center[0], 10.0, epsilon = 1e-12);
    assert_relative_eq!(center[1], 6.0, epsilon = 1e-12);
    assert_relative_eq!(orientation, 0.1 + std::f64::consts::FRAC_PI_2);
    // a circle's outline covers the circle: every side is tangent to it
    let c = Shape::Circle {
        radius: 2.0,
        center: [0.0, 0.0],
    };
    let o = &c.outlines()[0];
    assert_eq!(o.len(), CIRCLE_SIDES);
    for j in 0..o.len() {
        let (a, b) = (o[j], o[(j + 1) % o.len()]);
        let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        assert_relative_eq!(mid[0].hypot(mid[1]), 2.0, epsilon = 1e-12);
    }
    // a group gives one outline per member; a clockwise polygon comes out counter-clockwise
    let g = Shape::Group(vec![
        c,
        Shape::Polygon(vec![
            [0.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0],
            [1.0, 0.0],
            [0.0, 0.0],
        ]),
    ]);
    let outlines = g.placed(&pose).outlines();
    assert_eq!(outlines.len(), 2);
    assert_eq!(outlines[1].len(), 4);
    assert!(tractrix_commonroad::signed_area(&outlines[1]) > 0.0);
    assert_eq!(g.kind(), "shapeGroup");
}

#[test]
fn shape_groups_are_read_from_one_shape_element() {
    let xml = doc("<staticObstacle id=\"1\"><type>unknown</type><shape><rectangle><length>2</length><width>1</width></rectangle><circle><radius>0.5</radius><center><x>3</x><y>0</y></center></circle></shape><initialState><position><point><x>0</x><y>0</y></point></position><orientation><exact>0</exact></orientation></initialState></staticObstacle>");
    let map = parse_str(&xml).unwrap();
    let Shape::Group(g) = &map.static_obstacles[0].shape else {
        panic!("a group")
    };
    assert_eq!(g.len(), 2);
    assert_eq!(
        g[1],
        Shape::Circle {
            radius: 0.5,
            center: [3.0, 0.0]
        }
    );
}
