//! Lane widths, borders and lane offset against hand-worked values.

mod common;

use approx::assert_abs_diff_eq;
use common::doc;
use tractrix_opendrive::{parse_str, LaneType, Network, TrafficRule};

fn test_road() -> Network {
    let xml = doc(r#"<road id="5" name="lanes" length="100" junction="-1">
<planView><geometry s="0" x="0" y="0" hdg="0" length="100"><line/></geometry></planView>
<lanes>
  <laneOffset s="0" a="0.5" b="0.01" c="0" d="0"/>
  <laneOffset s="50" a="1.0" b="0" c="0.001" d="-0.00001"/>
  <laneSection s="0">
    <left>
      <lane id="2" type="sidewalk"><width sOffset="0" a="2" b="0" c="0" d="0"/></lane>
      <lane id="1" type="driving"><width sOffset="0" a="3" b="0.02" c="-0.001" d="0.00001"/></lane>
    </left>
    <center><lane id="0" type="driving"/></center>
    <right>
      <lane id="-1" type="driving">
        <width sOffset="0" a="3.5" b="0" c="0" d="0"/>
        <width sOffset="20" a="3.5" b="-0.1" c="0" d="0"/>
      </lane>
      <lane id="-2" type="shoulder"><width sOffset="0" a="1" b="0" c="0" d="0"/></lane>
    </right>
  </laneSection>
  <laneSection s="60" singleSide="false">
    <left><lane id="1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></left>
    <right>
      <lane id="-1" type="driving"><border sOffset="0" a="4" b="0.01" c="0" d="0"/></lane>
      <lane id="-2" type="parking"><width sOffset="0" a="1" b="0" c="0" d="0"/></lane>
    </right>
  </laneSection>
</lanes></road>"#);
    parse_str(&xml).unwrap()
}

fn borders(net: &Network, s: f64) -> Vec<(i32, f64, f64)> {
    let b = net.roads[0].lane_borders(s).unwrap();
    b.lanes
        .iter()
        .map(|l| (l.id, l.inner.t, l.outer.t))
        .collect()
}

#[test]
fn lane_offset_cubic_records() {
    let net = test_road();
    let r = &net.roads[0];
    assert_abs_diff_eq!(r.lane_offset(0.0), 0.5, epsilon = 1e-12);
    assert_abs_diff_eq!(r.lane_offset(10.0), 0.6, epsilon = 1e-12);
    // second record: 1 + 0.001 * 5^2 - 0.00001 * 5^3
    assert_abs_diff_eq!(r.lane_offset(55.0), 1.02375, epsilon = 1e-12);
    assert_abs_diff_eq!(r.lane_offset(70.0), 1.32, epsilon = 1e-12);
    // derivatives: d/ds at 70 = 2*0.001*20 - 3e-5*400 = 0.028; second = 0.002 - 6e-5*20
    let lo = r.lane_offset_lateral(70.0);
    assert_abs_diff_eq!(lo.dt, 0.028, epsilon = 1e-12);
    assert_abs_diff_eq!(lo.ddt, 0.0008, epsilon = 1e-12);
}

#[test]
fn width_polynomials_give_borders() {
    let net = test_road();
    // s = 10: offset 0.6; lane 1 width 3 + 0.2 - 0.1 + 0.01 = 3.11.
    let b = borders(&net, 10.0);
    let want = [
        (2, 3.71, 5.71),
        (1, 0.6, 3.71),
        (-1, 0.6, -2.9),
        (-2, -2.9, -3.9),
    ];
    assert_eq!(b.len(), want.len());
    for ((id, i, o), (wid, wi, wo)) in b.iter().zip(want) {
        assert_eq!(*id, wid);
        assert_abs_diff_eq!(*i, wi, epsilon = 1e-12);
        assert_abs_diff_eq!(*o, wo, epsilon = 1e-12);
    }
    // s = 40: offset 0.9; lane -1 uses its second record at ds = 20: 1.5 wide.
    let b = borders(&net, 40.0);
    assert_abs_diff_eq!(b[2].2, 0.9 - 1.5, epsilon = 1e-12);
    assert_abs_diff_eq!(b[3].2, 0.9 - 2.5, epsilon = 1e-12);
    // lane 1 at ds = 40: 3 + 0.8 - 1.6 + 0.64 = 2.84
    assert_abs_diff_eq!(b[1].2 - b[1].1, 2.84, epsilon = 1e-12);
}

#[test]
fn width_reaching_zero_is_clamped() {
    let net = test_road();
    let r = &net.roads[0];
    // s = 55: lane -1 width 3.5 - 0.1 * 35 = 0.
    let b = r.lane_borders(55.0).unwrap();
    let l = b.lane(-1).unwrap();
    assert_abs_diff_eq!(l.width(), 0.0, epsilon = 1e-12);
    // s = 58: the polynomial is negative (-0.3): clamped to zero, not flipped.
    let b = r.lane_borders(58.0).unwrap();
    assert_eq!(b.lane(-1).unwrap().width(), 0.0);
    assert_abs_diff_eq!(b.lane(-2).unwrap().width(), 1.0, epsilon = 1e-12);
    assert_abs_diff_eq!(b.lane(-2).unwrap().inner.t, b.offset.t, epsilon = 1e-12);
}

#[test]
fn border_records_measure_from_centre_lane() {
    let net = test_road();
    // s = 70 (second section, ds = 10): offset 1.32, lane -1 border 4.1 outwards.
    let b = borders(&net, 70.0);
    assert_eq!(b.iter().map(|l| l.0).collect::<Vec<_>>(), vec![1, -1, -2]);
    assert_abs_diff_eq!(b[1].1, 1.32, epsilon = 1e-12);
    assert_abs_diff_eq!(b[1].2, 1.32 - 4.1, epsilon = 1e-12);
    assert_abs_diff_eq!(b[2].2, 1.32 - 5.1, epsilon = 1e-12);
    assert_abs_diff_eq!(b[0].2, 4.32, epsilon = 1e-12);
}

#[test]
fn lane_types_sections_and_points() {
    let net = test_road();
    let r = &net.roads[0];
    assert_eq!(r.lane_type_at(10.0, -2), Some(&LaneType::Shoulder));
    assert_eq!(r.lane_type_at(70.0, -2), Some(&LaneType::Parking));
    assert_eq!(r.lane_type_at(70.0, 2), None);
    assert_eq!(r.section_index_at(59.999), Some(0));
    assert_eq!(r.section_index_at(60.0), Some(1));
    assert_eq!(r.section_range(0), (0.0, 60.0));
    assert_eq!(r.section_range(1), (60.0, 100.0));
    assert!(r.sections[1].center.is_none());
    assert_eq!(r.sections[0].lane_ids(), vec![2, 1, -1, -2]);
    let (x, y) = r.point_at(30.0, -2.0);
    assert_abs_diff_eq!(x, 30.0, epsilon = 1e-12);
    assert_abs_diff_eq!(y, -2.0, epsilon = 1e-12);
    assert_eq!(net.rule, TrafficRule::Rht);
    assert_eq!(r.drives_forward(-1), Some(true));
    assert_eq!(r.drives_forward(1), Some(false));
    assert_eq!(r.drives_forward(0), None);
}

#[test]
fn point_at_on_an_arc() {
    let xml = doc(r#"<road id="1" length="60" junction="-1" rule="LHT">
<planView><geometry s="0" x="0" y="0" hdg="0" length="60"><arc curvature="0.02"/></geometry></planView>
<lanes><laneSection s="0"><right><lane id="-1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right></laneSection></lanes>
</road>"#);
    let net = parse_str_keep(&xml);
    let r = &net.roads[0];
    for &(s, t) in &[(0.0, 0.0), (10.0, 2.0), (45.0, -3.0)] {
        let (x, y) = r.point_at(s, t);
        let a = s / 50.0;
        let (ex, ey) = ((50.0 - t) * a.sin(), 50.0 - (50.0 - t) * a.cos());
        assert_abs_diff_eq!(x, ex, epsilon = 1e-9);
        assert_abs_diff_eq!(y, ey, epsilon = 1e-9);
    }
    assert_eq!(net.rule, TrafficRule::Lht);
    assert_eq!(r.drives_forward(-1), Some(false));
    assert_eq!(r.drives_forward(1), Some(true));
}

fn parse_str_keep(xml: &str) -> Network {
    tractrix_opendrive::parse_str_with(
        xml,
        &tractrix_opendrive::ParseOptions {
            origin: Some((0.0, 0.0)),
        },
    )
    .unwrap()
}

#[test]
fn signed_right_borders_are_accepted() {
    let xml = doc(r#"<road id="1" length="10" junction="-1">
<planView><geometry s="0" x="0" y="0" hdg="0" length="10"><line/></geometry></planView>
<lanes><laneSection s="0"><right><lane id="-1" type="driving"><border sOffset="0" a="-3" b="0" c="0" d="0"/></lane></right></laneSection></lanes>
</road>"#);
    let net = parse_str(&xml).unwrap();
    let b = net.roads[0].lane_borders(5.0).unwrap();
    assert_abs_diff_eq!(b.lane(-1).unwrap().outer.t, -3.0, epsilon = 1e-12);
}

#[test]
fn lateral_derivatives_match_finite_differences() {
    let net = test_road();
    let r = &net.roads[0];
    let h = 1e-4;
    for s in [5.0, 30.0, 52.0] {
        let sp = r.lane_borders(s + h).unwrap();
        let s0 = r.lane_borders(s).unwrap();
        let sm = r.lane_borders(s - h).unwrap();
        for i in 0..s0.lanes.len() {
            let (a, b, c) = (
                sm.lanes[i].outer.t,
                s0.lanes[i].outer.t,
                sp.lanes[i].outer.t,
            );
            assert_abs_diff_eq!(s0.lanes[i].outer.dt, (c - a) / (2.0 * h), epsilon = 1e-7);
            assert_abs_diff_eq!(
                s0.lanes[i].outer.ddt,
                (c - 2.0 * b + a) / (h * h),
                epsilon = 1e-4
            );
        }
    }
}
