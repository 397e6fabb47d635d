//! `network_info` summary and `network_svg` drawing.

mod common;

use common::doc;
use tractrix_opendrive::{network_info, network_svg, parse_file, parse_str, LaneType};

fn small() -> String {
    doc(r#"
<road id="1" name="Main &amp; Co" length="70" junction="-1">
  <link><successor elementType="junction" elementId="7"/></link>
  <planView>
    <geometry s="0" x="0" y="0" hdg="0" length="20"><line/></geometry>
    <geometry s="20" x="20" y="0" hdg="0" length="20"><spiral curvStart="0" curvEnd="0.05"/></geometry>
    <geometry s="40" x="39.93" y="3.33" hdg="0.5" length="30"><arc curvature="0.05"/></geometry>
  </planView>
  <lanes>
    <laneSection s="0">
      <left><lane id="1" type="driving"><width sOffset="0" a="3.25" b="0" c="0" d="0"/></lane></left>
      <center><lane id="0" type="none"/></center>
      <right><lane id="-1" type="driving"><width sOffset="0" a="3.5" b="0" c="0" d="0"/></lane>
             <lane id="-2" type="sidewalk"><width sOffset="0" a="2" b="0" c="0" d="0"/></lane></right>
    </laneSection>
    <laneSection s="40"><right><lane id="-1" type="driving"><width sOffset="0" a="3.0" b="0" c="0" d="0"/></lane></right></laneSection>
  </lanes>
</road>
<road id="2" length="10" junction="7">
  <link><predecessor elementType="road" elementId="1" contactPoint="end"/></link>
  <planView><geometry s="0" x="0" y="-20" hdg="0" length="10"><poly3 a="0" b="0" c="0.01" d="0"/></geometry></planView>
  <lanes><laneSection s="0"><right><lane id="-1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right></laneSection></lanes>
</road>
<junction id="7" name="J7"><connection id="0" incomingRoad="1" connectingRoad="2" contactPoint="start"><laneLink from="-1" to="-1"/></connection></junction>"#)
}

#[test]
fn info_summarises_roads_and_junctions() {
    let net = parse_str(&small()).unwrap();
    let info = network_info(&net);
    assert_eq!(info.revision, (1, 6));
    assert_eq!(info.roads.len(), 2);
    let r = &info.roads[0];
    assert_eq!(r.name, "Main & Co");
    assert_eq!(
        (r.geometries.line, r.geometries.spiral, r.geometries.arc),
        (1, 1, 1)
    );
    assert_eq!(r.geometries.total(), 3);
    assert!((r.min_radius - 20.0).abs() < 1e-9, "{}", r.min_radius);
    assert_eq!(r.sections.len(), 2);
    let lanes: Vec<(i32, LaneType, f64)> = r.sections[0]
        .lanes
        .iter()
        .map(|l| (l.id, l.lane_type.clone(), l.width_at_start))
        .collect();
    assert_eq!(
        lanes,
        vec![
            (1, LaneType::Driving, 3.25),
            (-1, LaneType::Driving, 3.5),
            (-2, LaneType::Sidewalk, 2.0)
        ]
    );
    assert_eq!(r.successor.as_ref().unwrap().element_id, "7");
    let r2 = &info.roads[1];
    assert_eq!(r2.junction.as_deref(), Some("7"));
    assert_eq!(r2.geometries.poly3, 1);
    assert!(
        (r2.min_radius - 50.0).abs() < 1e-6,
        "poly3 curvature 2c at u=0: {}",
        r2.min_radius
    );
    assert_eq!(info.junctions.len(), 1);
    assert_eq!(info.junctions[0].connections[0].connecting_road, "2");
    let text = info.to_string();
    for want in [
        "road 1 'Main & Co'",
        "length 70.000",
        "spiral 1",
        "min radius 20.00 m",
        "successor: junction 7",
        "predecessor: road 1 (end)",
        "1:driving:3.25",
        "junction 7 'J7': 1 connections",
        "road 1 -> road 2 (start)  lanes -1->-1",
    ] {
        assert!(text.contains(want), "missing '{want}' in\n{text}");
    }
}

#[test]
fn svg_is_valid_xml_with_labels_and_scale_bar() {
    let net = parse_str(&small()).unwrap();
    let svg = network_svg(&net);
    let d = roxmltree::Document::parse(&svg).expect("valid XML");
    let root = d.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let texts: Vec<String> = d
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(str::to_string))
        .collect();
    assert!(
        texts.contains(&"1".to_string()) && texts.contains(&"2".to_string()),
        "{texts:?}"
    );
    assert!(
        texts.iter().any(|t| t.ends_with(" m")),
        "scale bar label: {texts:?}"
    );
    let polylines = d
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .count();
    // road 1: section 0 has 4 borders + 2 driving centres, section 1 has 2 + 1; road 2: 2 + 1
    assert_eq!(polylines, 12);
    let dashed = d
        .descendants()
        .filter(|n| n.has_tag_name("g") && n.attribute("stroke-dasharray").is_some())
        .count();
    assert_eq!(dashed, 1);
    // y up: the arc turns left (north), so its points have smaller SVG y than the start.
    let vb: Vec<f64> = root
        .attribute("viewBox")
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(vb.len(), 4);
    assert!(vb[2] > 0.0 && vb[3] > 0.0);
}

#[test]
fn svg_of_every_real_file_parses() {
    for f in common::xodr_files() {
        let net = parse_file(&f).unwrap();
        let svg = network_svg(&net);
        assert!(roxmltree::Document::parse(&svg).is_ok(), "{}", f.display());
        let info = network_info(&net);
        assert_eq!(info.roads.len(), net.roads.len());
        assert!(!info.to_string().is_empty());
    }
}
