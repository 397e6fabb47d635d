//! The project's three CommonRoad files load, with the contents their README describes.

mod common;

use approx::assert_relative_eq;
use common::{real_file, FILES};
use tractrix_commonroad::{build_route, parse_file, scenario_info, scenario_svg, RouteEnd, Shape};

/// Counts a tag's start tags with an id in the raw text: an independent count of the
/// top-level elements (a goal's `<lanelet ref=..>` has no id).
fn count(text: &str, tag: &str) -> usize {
    text.matches(&format!("<{tag} id=")).count()
}

#[test]
fn all_three_files_load_with_every_element() {
    for f in FILES {
        let Some(path) = real_file(f) else {
            return;
        };
        let text = std::fs::read_to_string(&path).unwrap();
        let map = parse_file(&path).unwrap();
        assert_eq!(map.version, "2020a");
        assert_eq!(map.lanelets.len(), count(&text, "lanelet"), "{f}");
        assert_eq!(
            map.static_obstacles.len(),
            count(&text, "staticObstacle"),
            "{f}"
        );
        assert_eq!(
            map.dynamic_obstacles.len(),
            count(&text, "dynamicObstacle"),
            "{f}"
        );
        assert_eq!(
            map.planning_problems.len(),
            count(&text, "planningProblem"),
            "{f}"
        );
        let points: usize = map
            .lanelets
            .iter()
            .map(|l| l.left.len() + l.right.len())
            .sum();
        let in_bounds = text
            .split("<leftBound>")
            .skip(1)
            .chain(text.split("<rightBound>").skip(1))
            .map(|part| {
                let end = part.find("Bound>").unwrap_or(part.len());
                part[..end].matches("<point>").count()
            })
            .sum::<usize>();
        assert_eq!(points, in_bounds, "{f}");
        let info = scenario_info(&map).to_string();
        assert!(info.contains(&format!("lanelets: {}", map.lanelets.len())));
        let svg = scenario_svg(&map, f);
        assert!(svg.starts_with("<?xml") && svg.trim_end().ends_with("</svg>"));
    }
}

#[test]
fn smoke_file_parked_vehicle_and_planning_problem() {
    let Some(path) = real_file("cr_smoke_straight_static_obstacle.xml") else {
        return;
    };
    let map = parse_file(path).unwrap();
    let o = &map.static_obstacles[0];
    assert_eq!((o.id, o.kind.as_str()), (43, "parkedVehicle"));
    let Shape::Rectangle {
        length,
        width,
        center,
        orientation,
    } = o.occupancy()
    else {
        panic!("a rectangle")
    };
    assert_eq!((length, width), (4.5, 2.0));
    assert_relative_eq!(center[0], 30.0);
    assert_relative_eq!(center[1], 3.5);
    assert_relative_eq!(orientation, 0.02);
    // corners by hand: centre + R(0.02) (+-2.25, +-1)
    let (s, c) = 0.02f64.sin_cos();
    let outline = &o.occupancy().outlines()[0];
    for (p, (u, v)) in outline
        .iter()
        .zip([(-2.25, -1.0), (2.25, -1.0), (2.25, 1.0), (-2.25, 1.0)])
    {
        assert_relative_eq!(p[0], 30.0 + c * u - s * v, epsilon = 1e-12);
        assert_relative_eq!(p[1], 3.5 + s * u + c * v, epsilon = 1e-12);
    }
    let p = &map.planning_problems[0];
    assert_eq!(p.id, 100);
    assert_eq!(p.initial.pose.position, [15.0, 0.0]);
    assert_eq!(p.initial.velocity, Some(22.0));
    let ids: Vec<i64> = map.dynamic_obstacles.iter().map(|o| o.id).collect();
    assert_eq!(ids, vec![42, 44]);
    // three parallel lanelets: the road over lanelet 2 reaches from lanelet 1's right bound
    // to lanelet 3's left bound
    let r = build_route(&map, &[2]).unwrap();
    assert_eq!(r.end, RouteEnd::DeadEnd);
    let leg = &r.legs[0];
    assert_eq!(
        (leg.left_neighbours.clone(), leg.right_neighbours.clone()),
        (vec![3], vec![1])
    );
    assert_eq!(leg.road_left, map.lanelet(3).unwrap().left);
    assert_eq!(leg.road_right, map.lanelet(1).unwrap().right);
    assert_relative_eq!(
        leg.road_left[0][1] - leg.road_right[0][1],
        10.5,
        epsilon = 1e-12
    );
}

#[test]
fn starnberg_routes_follow_successors_to_a_fork() {
    let Some(path) = real_file("cr_urban_sharp_corners_starnberg.xml") else {
        return;
    };
    let map = parse_file(path).unwrap();
    let r = build_route(&map, &[1]).unwrap();
    assert_eq!(r.lanelets(), vec![1, 73, 23]);
    assert_eq!(r.end, RouteEnd::Fork(vec![89, 90, 91]));
    // consecutive lanelets share their joint vertex
    assert!(r.max_joint_gap < 1e-9, "{}", r.max_joint_gap);
    // lanelet 1's left neighbour 2 runs the other way: the road's left edge is 2's right
    // bound, reversed
    let mut far = map.lanelet(2).unwrap().right.clone();
    far.reverse();
    assert_eq!(r.legs[0].road_left, far);
    assert_eq!(r.legs[0].left_neighbours, vec![2]);
    // the chicane route of docs/COMMONROAD.md is connected
    let chicane = [38, 105, 27, 95, 7, 76, 10, 79, 42];
    let r = build_route(&map, &chicane).unwrap();
    assert_eq!(r.end, RouteEnd::Complete);
    assert_eq!(r.lanelets(), chicane.to_vec());
}

#[test]
fn loading_bay_polygons_and_tapered_lanelet() {
    let Some(path) = real_file("cr_truck_loading_bay_static_obstacles.xml") else {
        return;
    };
    let map = parse_file(path).unwrap();
    assert_eq!(map.static_obstacles.len(), 67);
    assert_eq!(map.planning_problems.len(), 12);
    for o in &map.static_obstacles {
        assert_eq!(o.kind, "roadBoundary");
        let Shape::Polygon(v) = &o.shape else {
            panic!("polygons")
        };
        // the file closes its rings; the outline does not repeat the first vertex
        let outline = &o.occupancy().outlines()[0];
        assert_eq!(outline.len() + usize::from(v.first() == v.last()), v.len());
        assert!(tractrix_commonroad::signed_area(outline) > 0.0);
    }
    let (min, _, max) = map.lanelet(1002).unwrap().widths();
    assert_relative_eq!(min, 0.0, epsilon = 1e-9);
    assert_relative_eq!(max, 5.5, epsilon = 1e-9);
}
