//! Route building on a small hand-made network: junction connections
//! entered at `end` (reversed traversal), lane sections that change the lane
//! set, a lane whose width goes to 0, drivable-area modes, options and
//! errors.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use approx::assert_abs_diff_eq;
use common::{angle_diff, check_route, doc};
use tractrix_opendrive::{
    build_route, parse_str, parse_str_with, Edges, Error, LaneRef, Network, ParseOptions, RouteEnd,
    RouteOptions, RouteSpec,
};

fn lane(id: i32, ty: &str, w: &str, link: &str) -> String {
    format!(r#"<lane id="{id}" type="{ty}"><link>{link}</link>{w}</lane>"#)
}
fn width(a: f64) -> String {
    format!(r#"<width sOffset="0" a="{a}" b="0" c="0" d="0"/>"#)
}

/// A: straight 50 m east from (0,0); lane -2 tapers to 0 at s = 30 where a
/// new section starts (old -3 shoulder becomes -2). A ends in junction J:
/// C1 turns left (R 20) into B; C2 turns right into D, and both C2 and D are
/// defined in the opposite direction (entered at their `end`). E links to a
/// missing junction.
fn network(rule: &str) -> String {
    let taper = format!(
        r#"<width sOffset="0" a="3.5" b="0" c="{}" d="{}"/>"#,
        -3.0 * 3.5 / 900.0,
        2.0 * 3.5 / 27000.0
    );
    let a_sec0 = format!(
        r#"<laneSection s="0"><left>{}</left><center><lane id="0" type="driving"/></center><right>{}{}{}{}</right></laneSection>"#,
        lane(1, "driving", &width(3.5), ""),
        lane(-1, "driving", &width(3.5), r#"<successor id="-1"/>"#),
        lane(-2, "driving", &taper, ""),
        lane(-3, "shoulder", &width(1.0), r#"<successor id="-2"/>"#),
        lane(-4, "sidewalk", &width(2.0), r#"<successor id="-3"/>"#),
    );
    let a_sec1 = format!(
        r#"<laneSection s="30"><left>{}</left><right>{}{}{}</right></laneSection>"#,
        lane(1, "driving", &width(3.5), ""),
        lane(-1, "driving", &width(3.5), r#"<predecessor id="-1"/>"#),
        lane(-2, "shoulder", &width(1.0), r#"<predecessor id="-3"/>"#),
        lane(-3, "sidewalk", &width(2.0), r#"<predecessor id="-4"/>"#),
    );
    let one = |id: i32, link: &str| {
        format!(
            r#"<lanes><laneSection s="0">{}</laneSection></lanes>"#,
            if id > 0 {
                format!("<left>{}</left>", lane(id, "driving", &width(3.5), link))
            } else {
                format!("<right>{}</right>", lane(id, "driving", &width(3.5), link))
            }
        )
    };
    let quarter = FRAC_PI_2 * 20.0;
    doc(&format!(
        r#"
<road id="A" length="50" junction="-1" rule="{rule}">
  <link><successor elementType="junction" elementId="J"/></link>
  <planView><geometry s="0" x="0" y="0" hdg="0" length="50"><line/></geometry></planView>
  <lanes>{a_sec0}{a_sec1}</lanes>
</road>
<road id="C1" length="{quarter}" junction="J" rule="{rule}">
  <link><predecessor elementType="road" elementId="A" contactPoint="end"/><successor elementType="road" elementId="B" contactPoint="start"/></link>
  <planView><geometry s="0" x="50" y="0" hdg="0" length="{quarter}"><arc curvature="0.05"/></geometry></planView>
  {c1}
</road>
<road id="B" length="40" junction="-1" rule="{rule}">
  <link><predecessor elementType="junction" elementId="J"/></link>
  <planView><geometry s="0" x="70" y="20" hdg="{half_pi}" length="40"><line/></geometry></planView>
  {b}
</road>
<road id="C2" length="{quarter}" junction="J" rule="{rule}">
  <link><predecessor elementType="road" elementId="D" contactPoint="end"/><successor elementType="road" elementId="A" contactPoint="end"/></link>
  <planView><geometry s="0" x="70" y="-20" hdg="{half_pi}" length="{quarter}"><arc curvature="0.05"/></geometry></planView>
  {c2}
</road>
<road id="D" length="40" junction="-1" rule="{rule}">
  <link><successor elementType="road" elementId="C2" contactPoint="start"/></link>
  <planView><geometry s="0" x="70" y="-60" hdg="{half_pi}" length="40"><line/></geometry></planView>
  {d}
</road>
<road id="E" length="10" junction="-1" rule="{rule}">
  <link><successor elementType="junction" elementId="nope"/></link>
  <planView><geometry s="0" x="0" y="-100" hdg="0" length="10"><line/></geometry></planView>
  {e}
</road>
<junction id="J" name="junction J">
  <connection id="0" incomingRoad="A" connectingRoad="C1" contactPoint="start"><laneLink from="-1" to="-1"/></connection>
  <connection id="1" incomingRoad="A" connectingRoad="C2" contactPoint="end"><laneLink from="-1" to="1"/></connection>
</junction>"#,
        half_pi = FRAC_PI_2,
        c1 = one(-1, r#"<predecessor id="-1"/><successor id="-1"/>"#),
        b = one(-1, ""),
        c2 = one(1, r#"<predecessor id="1"/>"#),
        d = one(1, r#"<successor id="1"/>"#),
        e = one(-1, ""),
    ))
}

fn net() -> Network {
    parse_str_with(
        &network("RHT"),
        &ParseOptions {
            origin: Some((0.0, 0.0)),
        },
    )
    .unwrap()
}

fn route(net: &Network, spec: RouteSpec) -> tractrix_opendrive::RouteLine {
    let line = build_route(net, &spec, &RouteOptions::default()).unwrap();
    check_route(net, &line, 0.25, &format!("{spec:?}"));
    line
}

fn lanes(v: &[(&str, i32)]) -> RouteSpec {
    RouteSpec::Lanes(v.iter().map(|(r, l)| LaneRef::new(*r, *l)).collect())
}

#[test]
fn follow_stops_at_a_fork() {
    let net = net();
    let line = route(&net, RouteSpec::Follow(LaneRef::new("A", -1)));
    assert_eq!(line.road_ids(), vec!["A"]);
    match &line.end {
        RouteEnd::Fork(opts) => assert_eq!(opts.len(), 2, "{opts:?}"),
        e => panic!("{e:?}"),
    }
    assert_abs_diff_eq!(line.length(), 50.0, epsilon = 1e-9);
}

#[test]
fn left_turn_through_junction_by_road_list() {
    let net = net();
    let spec = RouteSpec::Roads {
        start: LaneRef::new("A", -1),
        roads: vec!["C1".into(), "B".into()],
    };
    let line = route(&net, spec);
    assert_eq!(line.road_ids(), vec!["A", "C1", "B"]);
    assert_eq!(line.end, RouteEnd::Complete);
    let want = 50.0 + 21.75 * FRAC_PI_2 + 40.0;
    assert_abs_diff_eq!(line.length(), want, epsilon = 1e-6);
    assert_abs_diff_eq!(line.min_radius(), 21.75, epsilon = 1e-9);
    let last = line.samples.last().unwrap();
    assert_abs_diff_eq!(last.heading, FRAC_PI_2, epsilon = 1e-9);
    assert_abs_diff_eq!(last.x, 71.75, epsilon = 1e-9);
    assert_abs_diff_eq!(last.y, 60.0, epsilon = 1e-9);
    assert!(line.max_joint_gap < 1e-9);
    // legs cover the route
    assert_eq!(line.legs[1].route_s_start, line.legs[0].route_s_end);
}

#[test]
fn connecting_road_entered_at_its_end_is_driven_backwards() {
    let net = net();
    let line = route(&net, lanes(&[("A", -1), ("C2", 1), ("D", 1)]));
    assert_eq!(line.road_ids(), vec!["A", "C2", "D"]);
    let fwd: Vec<bool> = line.legs.iter().map(|l| l.forward).collect();
    assert_eq!(fwd, vec![true, false, false]);
    // right turn of lane-centre radius 18.25, continuous, ending southwards
    assert_abs_diff_eq!(line.min_radius(), 18.25, epsilon = 1e-9);
    let on_c2: Vec<_> = line.samples.iter().filter(|p| p.road_id == "C2").collect();
    assert!(on_c2
        .iter()
        .all(|p| (p.curvature + 1.0 / 18.25).abs() < 1e-9));
    assert!(on_c2.windows(2).all(|w| w[1].road_s < w[0].road_s));
    let last = line.samples.last().unwrap();
    assert_abs_diff_eq!(angle_diff(last.heading, -FRAC_PI_2), 0.0, epsilon = 1e-9);
    assert_abs_diff_eq!(last.x, 68.25, epsilon = 1e-9);
    assert_abs_diff_eq!(last.y, -60.0, epsilon = 1e-9);
    assert!(line.max_joint_gap < 1e-9);
    let want = 50.0 + 18.25 * FRAC_PI_2 + 40.0;
    assert_abs_diff_eq!(line.length(), want, epsilon = 1e-6);
}

#[test]
fn backwards_start_and_reverse_direction() {
    let net = net();
    // D lane 1 from D's end... D lane 1 is driven towards s = 0, i.e. away from C2.
    let line = route(&net, RouteSpec::Follow(LaneRef::new("D", 1)));
    assert_eq!(line.road_ids(), vec!["D"]);
    assert!(!line.legs[0].forward);
    assert_eq!(line.end, RouteEnd::DeadEnd);
    assert_abs_diff_eq!(line.samples[0].road_s, 40.0, epsilon = 1e-12);
    // Lane 1 of A is driven westwards, widths swap sides.
    let line = route(&net, RouteSpec::Follow(LaneRef::new("A", 1)));
    let p = &line.samples[0];
    assert_abs_diff_eq!(angle_diff(p.heading, PI), 0.0, epsilon = 1e-12);
    assert_abs_diff_eq!(p.y, 1.75, epsilon = 1e-12);
}

#[test]
fn lane_sections_follow_lane_links_and_tapering_lane_ends() {
    let net = net();
    // The shoulder -3 becomes -2 in the second section.
    let opts = RouteOptions {
        edges: Edges::Lane,
        ..Default::default()
    };
    let line = build_route(&net, &RouteSpec::Follow(LaneRef::new("A", -3)), &opts).unwrap();
    check_route(&net, &line, 0.25, "shoulder");
    assert_eq!(line.legs[0].lanes, vec![-3, -2]);
    // Outer edge of lane -2 is at -7 at s=0, -4.5 from s=30 on: the shoulder moves in.
    let first = &line.samples[0];
    assert_abs_diff_eq!(first.y, -7.5, epsilon = 1e-12);
    let last = line.samples.last().unwrap();
    assert_abs_diff_eq!(last.y, -4.0, epsilon = 1e-12);
    // The tapering driving lane -2 ends at the section boundary.
    let line = build_route(&net, &RouteSpec::Follow(LaneRef::new("A", -2)), &opts).unwrap();
    assert_eq!(line.end, RouteEnd::LaneEnds);
    assert_abs_diff_eq!(line.samples.last().unwrap().road_s, 30.0, epsilon = 1e-12);
    // Its width goes to zero: widths shrink to 0 at the end, centre meets lane -1's edge.
    let last = line.samples.last().unwrap();
    assert!(
        last.left_width < 1e-9 && last.right_width < 1e-9,
        "{last:?}"
    );
    assert_abs_diff_eq!(last.y, -3.5, epsilon = 1e-9);
    let err = build_route(&net, &lanes(&[("A", -2), ("C1", -1)]), &opts).unwrap_err();
    assert!(matches!(err, Error::LaneEnds { .. }), "{err}");
    assert!(err.to_string().contains("lane -2 of road 'A'"), "{err}");
}

#[test]
fn drivable_area_modes() {
    let net = net();
    let at = |edges: Edges| {
        let opts = RouteOptions {
            edges,
            ..Default::default()
        };
        let line = build_route(&net, &RouteSpec::Follow(LaneRef::new("A", -1)), &opts).unwrap();
        line.sample_at(10.0).unwrap()
    };
    // width of lane -2 at s = 10
    let w2 = 3.5 - 3.0 * 3.5 * 100.0 / 900.0 + 2.0 * 3.5 * 1000.0 / 27000.0;
    let p = at(Edges::Lane);
    assert_abs_diff_eq!(p.left_width, 1.75, epsilon = 1e-9);
    assert_abs_diff_eq!(p.right_width, 1.75, epsilon = 1e-9);
    let p = at(Edges::Carriageway);
    assert_abs_diff_eq!(p.left_width, 1.75, epsilon = 1e-9);
    assert_abs_diff_eq!(p.right_width, 1.75 + w2, epsilon = 1e-9);
    let p = at(Edges::Road);
    assert_abs_diff_eq!(p.left_width, 1.75 + 3.5, epsilon = 1e-9);
    assert_abs_diff_eq!(p.right_width, 1.75 + w2 + 1.0, epsilon = 1e-9);
    assert_eq!(Edges::default(), Edges::Carriageway);
}

#[test]
fn left_hand_traffic_reverses_directions() {
    let net = parse_str(&network("LHT")).unwrap();
    let line = build_route(
        &net,
        &RouteSpec::Follow(LaneRef::new("A", 1)),
        &RouteOptions::default(),
    )
    .unwrap();
    assert!(line.legs[0].forward);
    let err = build_route(
        &net,
        &lanes(&[("A", -1), ("C1", -1)]),
        &RouteOptions::default(),
    )
    .unwrap_err();
    // A lane -1 now drives towards s = 0, where A has no link.
    assert!(matches!(err, Error::NotConnected { .. }), "{err}");
}

#[test]
fn start_s_max_length_and_step() {
    let net = net();
    let opts = RouteOptions {
        start_s: Some(10.0),
        max_length: Some(20.0),
        step: 1.0,
        ..Default::default()
    };
    let line = build_route(&net, &RouteSpec::Follow(LaneRef::new("A", -1)), &opts).unwrap();
    check_route(&net, &line, 1.0, "start_s");
    assert_eq!(line.end, RouteEnd::MaxLength);
    assert_abs_diff_eq!(line.length(), 20.0, epsilon = 1e-12);
    assert_abs_diff_eq!(line.samples[0].road_s, 10.0, epsilon = 1e-12);
    assert_abs_diff_eq!(line.samples.last().unwrap().road_s, 30.0, epsilon = 1e-9);
    assert!(line.samples.len() >= 21);
    // interpolation
    let p = line.sample_at(5.5).unwrap();
    assert_abs_diff_eq!(p.x, 15.5, epsilon = 1e-9);
    for bad in [0.0, -1.0, f64::NAN] {
        let o = RouteOptions {
            step: bad,
            ..Default::default()
        };
        assert!(matches!(
            build_route(&net, &RouteSpec::Follow(LaneRef::new("A", -1)), &o),
            Err(Error::BadRoute(_))
        ));
    }
    let o = RouteOptions {
        start_s: Some(51.0),
        ..Default::default()
    };
    assert!(build_route(&net, &RouteSpec::Follow(LaneRef::new("A", -1)), &o).is_err());
}

#[test]
fn route_errors_name_road_lane_and_junction() {
    let net = net();
    let o = RouteOptions::default();
    let msg = |spec: RouteSpec| build_route(&net, &spec, &o).unwrap_err().to_string();

    let m = msg(lanes(&[("A", -1), ("B", -1)]));
    assert!(
        m.contains("road 'A' lane -1") && m.contains("road 'B' lane -1"),
        "{m}"
    );
    assert!(
        m.contains("C1") && m.contains("C2"),
        "lists the real options: {m}"
    );

    let m = msg(RouteSpec::Roads {
        start: LaneRef::new("A", -1),
        roads: vec!["C1".into(), "A".into()],
    });
    assert!(
        m.contains("road 'C1'") && m.contains("'A'") && m.contains("road 'B' lane -1"),
        "{m}"
    );

    let m = msg(RouteSpec::Follow(LaneRef::new("nowhere", -1)));
    assert!(m.contains("road 'nowhere' does not exist"), "{m}");
    let m = msg(lanes(&[("A", -1), ("ghost", -1)]));
    assert!(m.contains("road 'ghost' does not exist"), "{m}");

    let m = msg(RouteSpec::Follow(LaneRef::new("A", -7)));
    assert!(m.contains("road 'A' has no lane -7"), "{m}");
    let m = msg(RouteSpec::Follow(LaneRef::new("A", 0)));
    assert!(m.contains("road 'A'") && m.contains("centre lane"), "{m}");

    let m = msg(RouteSpec::Follow(LaneRef::new("E", -1)));
    assert!(
        m.contains("road 'E'") && m.contains("junction 'nope'"),
        "{m}"
    );

    // B has no successor.
    let m = msg(lanes(&[("B", -1), ("A", -1)]));
    assert!(m.contains("road 'B' has no successor"), "{m}");

    assert!(matches!(
        build_route(&net, &RouteSpec::Lanes(vec![]), &o),
        Err(Error::BadRoute(_))
    ));
}

#[test]
fn ambiguous_lane_choice_is_an_error() {
    // Junction links lane -1 of A to both lanes of a two-lane connecting road.
    let xml = doc(r#"
<road id="A" length="10" junction="-1"><link><successor elementType="junction" elementId="J"/></link>
 <planView><geometry s="0" x="0" y="0" hdg="0" length="10"><line/></geometry></planView>
 <lanes><laneSection s="0"><right><lane id="-1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right></laneSection></lanes></road>
<road id="C" length="10" junction="J"><link><predecessor elementType="road" elementId="A" contactPoint="end"/></link>
 <planView><geometry s="0" x="10" y="0" hdg="0" length="10"><line/></geometry></planView>
 <lanes><laneSection s="0"><right>
  <lane id="-1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane>
  <lane id="-2" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right></laneSection></lanes></road>
<junction id="J"><connection id="0" incomingRoad="A" connectingRoad="C" contactPoint="start">
 <laneLink from="-1" to="-1"/><laneLink from="-1" to="-2"/></connection></junction>"#);
    let net = parse_str(&xml).unwrap();
    let spec = RouteSpec::Roads {
        start: LaneRef::new("A", -1),
        roads: vec!["C".into()],
    };
    let err = build_route(&net, &spec, &RouteOptions::default()).unwrap_err();
    assert!(matches!(err, Error::Ambiguous { .. }), "{err}");
    let m = err.to_string();
    assert!(
        m.contains("road 'C' lane -1") && m.contains("road 'C' lane -2"),
        "{m}"
    );
    // An explicit lane resolves it.
    let line = build_route(
        &net,
        &lanes(&[("A", -1), ("C", -2)]),
        &RouteOptions::default(),
    )
    .unwrap();
    assert_abs_diff_eq!(line.samples.last().unwrap().y, -4.5, epsilon = 1e-12);
}
