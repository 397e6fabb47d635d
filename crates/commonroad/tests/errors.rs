//! Clear errors for bad input, naming the element, the lanelet or obstacle and the attribute
//! or value, and no panic on any input.

mod common;

use common::{doc, straight_lanelet};
use tractrix_commonroad::{build_route, parse_file, parse_str, scenario_info, scenario_svg, Error};

fn err(xml: &str) -> String {
    match parse_str(xml) {
        Ok(_) => panic!("expected an error for {xml}"),
        Err(e) => e.to_string(),
    }
}

fn obstacle(shape: &str, state: &str) -> String {
    format!(
        "<staticObstacle id=\"9\"><type>parkedVehicle</type><shape>{shape}</shape><initialState>{state}</initialState></staticObstacle>"
    )
}

const STATE: &str = "<position><point><x>1</x><y>2</y></point></position><orientation><exact>0.5</exact></orientation><time><exact>0</exact></time>";

#[test]
fn truncated_wrong_root_wrong_version_missing_file() {
    let xml = doc(&straight_lanelet(1, 0.0, 10.0, 0.0, 3.5, ""));
    for cut in [10, xml.len() / 2, xml.len() - 3] {
        let e = parse_str(&xml[..cut]).unwrap_err();
        assert!(matches!(e, Error::Xml(_)), "{e}");
    }
    let m = err("<OpenDRIVE/>");
    assert!(
        m.contains("<OpenDRIVE>") && m.contains("<commonRoad>"),
        "{m}"
    );
    let m = err(r#"<commonRoad commonRoadVersion="2018b"/>"#);
    assert!(
        m.contains("commonRoadVersion") && m.contains("2018b") && m.contains("2020a"),
        "{m}"
    );
    let m = err("<commonRoad/>");
    assert!(m.contains("'commonRoadVersion'"), "{m}");
    let e = parse_file("/nonexistent/x.xml").unwrap_err();
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("/nonexistent/x.xml"));
}

#[test]
fn bad_numbers_name_element_path_owner_and_line() {
    let xml =
        doc(&straight_lanelet(7, 0.0, 10.0, 0.0, 3.5, "").replacen("<x>10</x>", "<x>ten</x>", 1));
    let m = err(&xml);
    assert!(
        m.contains("<x>") && m.contains("leftBound/point") && m.contains("lanelet 7"),
        "{m}"
    );
    assert!(m.contains("'ten'") && m.contains("line 4"), "{m}");
    for bad in ["NaN", "inf", ""] {
        let xml = doc(&straight_lanelet(7, 0.0, 10.0, 0.0, 3.5, "").replacen(
            "<y>0</y>",
            &format!("<y>{bad}</y>"),
            1,
        ));
        let m = err(&xml);
        assert!(
            m.contains("<y>") && m.contains("rightBound/point") && m.contains("finite"),
            "{bad}: {m}"
        );
    }
}

#[test]
fn bounds_missing_short_or_unpaired() {
    let m = err(&doc(
        r#"<lanelet id="3"><leftBound><point><x>0</x><y>0</y></point><point><x>1</x><y>0</y></point></leftBound></lanelet>"#,
    ));
    assert!(
        m.contains("<lanelet>") && m.contains("lanelet 3") && m.contains("<rightBound>"),
        "{m}"
    );
    let xml = doc(&straight_lanelet(3, 0.0, 10.0, 0.0, 3.5, "").replacen(
        "<point><x>10</x><y>3.5</y></point>",
        "",
        1,
    ));
    let m = err(&xml);
    assert!(m.contains("<leftBound>") && m.contains("at least 2"), "{m}");
    let xml = doc(&straight_lanelet(3, 0.0, 10.0, 0.0, 3.5, "").replacen(
        "</rightBound>",
        "<point><x>20</x><y>0</y></point></rightBound>",
        1,
    ));
    let m = err(&xml);
    assert!(
        m.contains("<rightBound>") && m.contains("3 points") && m.contains("has 2"),
        "{m}"
    );
    let m = err(&doc(r#"<lanelet id="x"/>"#));
    assert!(
        m.contains("'id'") && m.contains("'x'") && m.contains("integer"),
        "{m}"
    );
    let m = err(&doc("<lanelet/>"));
    assert!(m.contains("<lanelet>") && m.contains("'id'"), "{m}");
}

#[test]
fn links_name_the_attribute_and_the_missing_lanelet() {
    let m = err(&doc(&straight_lanelet(
        1,
        0.0,
        10.0,
        0.0,
        3.5,
        r#"<successor ref="5"/>"#,
    )));
    assert!(
        m.contains("<successor>") && m.contains("lanelet 1") && m.contains("lanelet 5"),
        "{m}"
    );
    let m = err(&doc(&straight_lanelet(
        1,
        0.0,
        10.0,
        0.0,
        3.5,
        "<successor/>",
    )));
    assert!(m.contains("<successor>") && m.contains("'ref'"), "{m}");
    let two = format!(
        "{}{}",
        straight_lanelet(
            1,
            0.0,
            10.0,
            0.0,
            3.5,
            r#"<adjacentLeft ref="2" drivingDir="backwards"/>"#
        ),
        straight_lanelet(2, 0.0, 10.0, 3.5, 3.5, "")
    );
    let m = err(&doc(&two));
    assert!(
        m.contains("<adjacentLeft>") && m.contains("'drivingDir'") && m.contains("'backwards'"),
        "{m}"
    );
    let m = err(&doc(&straight_lanelet(
        1,
        0.0,
        10.0,
        0.0,
        3.5,
        r#"<adjacentLeft ref="1" drivingDir="same"/>"#,
    )));
    assert!(m.contains("itself"), "{m}");
    let dup = format!(
        "{}{}",
        straight_lanelet(1, 0.0, 10.0, 0.0, 3.5, ""),
        obstacle("<circle><radius>1</radius></circle>", STATE).replace("id=\"9\"", "id=\"1\"")
    );
    let m = err(&doc(&dup));
    assert!(
        m.contains("staticObstacle 1") && m.contains("already used by lanelet 1"),
        "{m}"
    );
}

#[test]
fn obstacles_name_shape_value_and_state() {
    let m = err(&doc(&obstacle(
        "<rectangle><length>4</length><width>-2</width></rectangle>",
        STATE,
    )));
    assert!(
        m.contains("<width>")
            && m.contains("shape/rectangle")
            && m.contains("staticObstacle 9")
            && m.contains("positive"),
        "{m}"
    );
    let m = err(&doc(&obstacle("<circle/>", STATE)));
    assert!(m.contains("<circle>") && m.contains("<radius>"), "{m}");
    let m = err(&doc(&obstacle(
        "<polygon><point><x>0</x><y>0</y></point><point><x>1</x><y>0</y></point></polygon>",
        STATE,
    )));
    assert!(m.contains("<polygon>") && m.contains("at least 3"), "{m}");
    let m = err(&doc(&obstacle("<triangle/>", STATE)));
    assert!(m.contains("unknown shape <triangle>"), "{m}");
    let m = err(&doc(&obstacle("", STATE)));
    assert!(m.contains("<shape>") && m.contains("missing"), "{m}");
    let interval = STATE.replace(
        "<orientation><exact>0.5</exact></orientation>",
        "<orientation><intervalStart>0</intervalStart><intervalEnd>1</intervalEnd></orientation>",
    );
    let m = err(&doc(&obstacle(
        "<circle><radius>1</radius></circle>",
        &interval,
    )));
    assert!(
        m.contains("<orientation>") && m.contains("interval") && m.contains("staticObstacle 9"),
        "{m}"
    );
    let uncertain = STATE.replace(
        "<point><x>1</x><y>2</y></point>",
        "<rectangle><length>1</length><width>1</width></rectangle>",
    );
    let m = err(&doc(&obstacle(
        "<circle><radius>1</radius></circle>",
        &uncertain,
    )));
    assert!(
        m.contains("<position>") && m.contains("exact <point>"),
        "{m}"
    );
    let m = err(&doc(&obstacle("<circle><radius>1</radius></circle>", "")));
    assert!(
        m.contains("<initialState>") && m.contains("<position>"),
        "{m}"
    );
    let m = err(&doc(&format!(
        "<planningProblem id=\"5\"><initialState>{}</initialState></planningProblem>",
        STATE.replace("<exact>0.5</exact>", "<exact>x</exact>")
    )));
    assert!(
        m.contains("<exact>") && m.contains("orientation") && m.contains("planningProblem 5"),
        "{m}"
    );
}

#[test]
fn routes_name_the_lanelets() {
    let xml = doc(&format!(
        "{}{}{}",
        straight_lanelet(1, 0.0, 10.0, 0.0, 3.5, r#"<successor ref="2"/>"#),
        straight_lanelet(2, 10.0, 20.0, 0.0, 3.5, r#"<predecessor ref="1"/>"#),
        straight_lanelet(3, 20.0, 30.0, 0.0, 3.5, "")
    ));
    let map = parse_str(&xml).unwrap();
    let m = build_route(&map, &[4]).unwrap_err().to_string();
    assert!(m.contains("lanelet 4 does not exist"), "{m}");
    let m = build_route(&map, &[1, 3]).unwrap_err().to_string();
    assert!(
        m.contains("lanelet 3 is not a successor of lanelet 1") && m.contains("successors: 2"),
        "{m}"
    );
    let m = build_route(&map, &[2, 3]).unwrap_err().to_string();
    assert!(m.contains("successors: none"), "{m}");
    let m = build_route(&map, &[]).unwrap_err().to_string();
    assert!(m.contains("no lanelets"), "{m}");
}

/// Cuts and byte flips of a real-looking document never panic the reader, the summary,
/// the drawing or the route builder.
#[test]
fn no_panic_on_mangled_input() {
    let xml = doc(&format!(
        "{}{}{}{}",
        straight_lanelet(1, 0.0, 10.0, 0.0, 3.5, r#"<successor ref="2"/><adjacentLeft ref="3" drivingDir="opposite"/>"#),
        straight_lanelet(2, 10.0, 20.0, 0.0, 3.5, r#"<predecessor ref="1"/>"#),
        straight_lanelet(3, 0.0, 10.0, 3.5, 3.5, r#"<adjacentLeft ref="1" drivingDir="opposite"/>"#),
        obstacle("<rectangle><length>4</length><width>2</width></rectangle><circle><radius>1</radius></circle>", STATE)
    ));
    let bytes = xml.as_bytes();
    let mut seen_ok = 0;
    for i in (0..bytes.len()).step_by(7) {
        for flip in [b'0', b'-', b'<', b'"', b'x'] {
            let mut b = bytes.to_vec();
            b[i] = flip;
            let Ok(text) = String::from_utf8(b) else {
                continue;
            };
            if let Ok(map) = parse_str(&text) {
                seen_ok += 1;
                let _summary = scenario_info(&map).to_string();
                let _svg = scenario_svg(&map, "t");
                for id in [1, 2, 3] {
                    if let Ok(r) = build_route(&map, &[id]) {
                        assert!(!r.legs.is_empty());
                    }
                }
            }
        }
        let _ = parse_str(&xml[..i]);
    }
    assert!(seen_ok > 0);
}
