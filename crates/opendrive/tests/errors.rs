//! Clear errors for bad input, and no panic on any input.

mod common;

use common::{doc, simple_lanes};
use tractrix_opendrive::{
    build_route, network_info, network_svg, parse_file, parse_str, Error, LaneRef, LaneType,
    Network, RouteOptions, RouteSpec,
};

fn road_with_geometry(geo: &str) -> String {
    doc(&format!(
        r#"<road id="r1" length="10" junction="-1"><planView>{geo}</planView>{}</road>"#,
        simple_lanes(3.0)
    ))
}

fn err(xml: &str) -> String {
    match parse_str(xml) {
        Ok(_) => panic!("expected an error for {xml}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn truncated_and_non_opendrive_xml() {
    let xml =
        road_with_geometry(r#"<geometry s="0" x="0" y="0" hdg="0" length="10"><line/></geometry>"#);
    for cut in [10, xml.len() / 2, xml.len() - 3] {
        let e = parse_str(&xml[..cut]).unwrap_err();
        assert!(matches!(e, Error::Xml(_)), "{e}");
        assert!(e.to_string().starts_with("malformed XML"), "{e}");
    }
    let e = parse_str("<svg/>").unwrap_err();
    assert!(
        e.to_string().contains("<svg>") && e.to_string().contains("OpenDRIVE"),
        "{e}"
    );
    let e = parse_file("/nonexistent/file.xodr").unwrap_err();
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("/nonexistent/file.xodr"));
}

#[test]
fn missing_attribute_names_element_road_and_attribute() {
    let m = err(&road_with_geometry(
        r#"<geometry s="0" x="0" y="0" length="10"><line/></geometry>"#,
    ));
    assert!(
        m.contains("<geometry>") && m.contains("road 'r1'") && m.contains("'hdg'"),
        "{m}"
    );
    assert!(m.contains("line "), "has a line number: {m}");
    let m = err(&doc(r#"<road length="10"/>"#));
    assert!(m.contains("<road>") && m.contains("'id'"), "{m}");
    let m = err(&road_with_geometry(
        r#"<geometry s="0" x="0" y="0" hdg="0" length="10"><arc/></geometry>"#,
    ));
    assert!(
        m.contains("<arc>") && m.contains("'curvature'") && m.contains("road 'r1'"),
        "{m}"
    );
    let m = err(&road_with_geometry(
        r#"<geometry s="0" x="0" y="0" hdg="0" length="10"><paramPoly3 aU="0" bU="1" cU="0" dU="0" aV="0" bV="0" cV="0"/></geometry>"#,
    ));
    assert!(m.contains("<paramPoly3>") && m.contains("'dV'"), "{m}");
    let m = err(&doc(
        r#"<road id="q" length="10" junction="-1"><lanes><laneSection s="0"><right>
        <lane id="-1" type="driving"><width sOffset="0" b="0" c="0" d="0"/></lane></right></laneSection></lanes></road>"#,
    ));
    assert!(
        m.contains("<width>") && m.contains("road 'q'") && m.contains("'a'"),
        "{m}"
    );
    let m = err(&doc(
        r#"<junction id="9"><connection id="0" connectingRoad="1"/></junction>"#,
    ));
    assert!(
        m.contains("<connection>") && m.contains("'incomingRoad'"),
        "{m}"
    );
    let m = err(&doc(
        r#"<road id="q" length="1" junction="-1"><link><successor elementId="3"/></link></road>"#,
    ));
    assert!(
        m.contains("<successor>") && m.contains("'elementType'") && m.contains("road 'q'"),
        "{m}"
    );
}

#[test]
fn invalid_values_name_the_value() {
    let m = err(&road_with_geometry(
        r#"<geometry s="0" x="0" y="0" hdg="0" length="abc"><line/></geometry>"#,
    ));
    assert!(
        m.contains("'length'") && m.contains("'abc'") && m.contains("<geometry>"),
        "{m}"
    );
    for bad in ["NaN", "inf", "1e999", "", "1,5"] {
        let m = err(&road_with_geometry(&format!(
            r#"<geometry s="0" x="{bad}" y="0" hdg="0" length="1"><line/></geometry>"#
        )));
        assert!(
            m.contains("'x'") && m.contains("finite number"),
            "{bad}: {m}"
        );
    }
    let m = err(&road_with_geometry(
        r#"<geometry s="0" x="0" y="0" hdg="0" length="-1"><line/></geometry>"#,
    ));
    assert!(m.contains("'length'") && m.contains(">= 0"), "{m}");
    let m = err(&doc(
        r#"<road id="q" length="1" junction="-1"><link><successor elementType="lane" elementId="3"/></link></road>"#,
    ));
    assert!(m.contains("'elementType'") && m.contains("'lane'"), "{m}");
    let m = err(&doc(
        r#"<road id="q" length="1" junction="-1"><link><successor elementType="road" elementId="3" contactPoint="middle"/></link></road>"#,
    ));
    assert!(
        m.contains("'contactPoint'") && m.contains("start or end"),
        "{m}"
    );
    let m = err(&doc(
        r#"<road id="q" length="1" junction="-1" rule="XHT"/>"#,
    ));
    assert!(m.contains("'rule'") && m.contains("RHT or LHT"), "{m}");
    let m = err(&doc(
        r#"<road id="q" length="1" junction="-1"><lanes><laneSection s="0"><right>
        <lane id="-1.5" type="driving"/></right></laneSection></lanes></road>"#,
    ));
    assert!(
        m.contains("'id'") && m.contains("integer") && m.contains("<lane>"),
        "{m}"
    );
    let m = err(&doc(
        r#"<road id="q" length="1" junction="-1"><lanes><laneSection s="0"><right>
        <lane id="2" type="driving"/></right></laneSection></lanes></road>"#,
    ));
    assert!(m.contains("lane id 2") && m.contains("<right>"), "{m}");
    let m = err(&doc(
        r#"<road id="q" length="1" junction="-1"/><road id="q" length="2" junction="-1"/>"#,
    ));
    assert!(m.contains("duplicate road id 'q'"), "{m}");
    let m = err(r#"<OpenDRIVE><header revMajor="one"/></OpenDRIVE>"#);
    assert!(m.contains("'revMajor'") && m.contains("<header>"), "{m}");
}

#[test]
fn unknown_or_missing_geometry_kind() {
    let m = err(&road_with_geometry(
        r#"<geometry s="0" x="0" y="0" hdg="0" length="10"><clothoid/></geometry>"#,
    ));
    assert!(
        m.contains("unknown geometry kind <clothoid>") && m.contains("road 'r1'"),
        "{m}"
    );
    let m = err(&road_with_geometry(
        r#"<geometry s="0" x="0" y="0" hdg="0" length="10"></geometry>"#,
    ));
    assert!(m.contains("unknown geometry kind <>"), "{m}");
    let m = err(&road_with_geometry(
        r#"<geometry s="0" x="0" y="0" hdg="0" length="10"><paramPoly3 aU="0" bU="1" cU="0" dU="0" aV="0" bV="0" cV="0" dV="0" pRange="degrees"/></geometry>"#,
    ));
    assert!(m.contains("'pRange'") && m.contains("'degrees'"), "{m}");
}

#[test]
fn lenient_where_it_is_safe() {
    // No header, no junction attribute, unknown lane type, no lanes at all.
    let net = parse_str(r#"<OpenDRIVE><road id="1" length="5"><planView><geometry s="0" x="3" y="4" hdg="0" length="5"><line/></geometry></planView>
        <lanes><laneSection s="0"><right><lane id="-1" type="hovercraft"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right></laneSection></lanes></road>
        <road id="2" length="5"/></OpenDRIVE>"#).unwrap();
    assert_eq!(net.header.rev_major, 1);
    assert_eq!(net.roads[0].junction, None);
    assert_eq!(net.origin, (3.0, 4.0));
    assert_eq!(
        net.roads[0].sections[0].right[0].lane_type,
        LaneType::Other("hovercraft".into())
    );
    assert!(net.roads[1].sections.is_empty());
    assert!(build_route(
        &net,
        &RouteSpec::Follow(LaneRef::new("2", -1)),
        &RouteOptions::default()
    )
    .is_err());
}

/// Small deterministic PRNG (xorshift64*).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Runs everything a caller might do on a parsed network.
fn exercise(net: &Network, draw: bool) {
    let info = network_info(net);
    let _ = info.to_string();
    if draw {
        let svg = network_svg(net);
        assert!(roxmltree::Document::parse(&svg).is_ok());
    }
    let mut routes = 0;
    for road in &net.roads {
        for lane in road
            .sections
            .first()
            .map(|s| s.lane_ids())
            .unwrap_or_default()
        {
            if routes >= 6 {
                return;
            }
            routes += 1;
            let opts = RouteOptions {
                max_length: Some(40.0),
                step: 0.5,
                ..Default::default()
            };
            if let Ok(line) =
                build_route(net, &RouteSpec::Follow(LaneRef::new(&road.id, lane)), &opts)
            {
                let _ = (line.length(), line.min_radius(), line.sample_at(1.0));
            }
            let _ = road.reference(road.length * 0.5);
            let _ = road.lane_borders(road.length * 0.3);
        }
    }
}

fn mutate(rng: &mut Rng, text: &str) -> String {
    let b = text.as_bytes();
    let mut v = b.to_vec();
    match rng.below(6) {
        0 => v.truncate(rng.below(b.len())),
        1 => {
            // remove an attribute value's closing quote or an attribute
            if let Some(pos) = find_nth(b, b"=\"", rng.below(200)) {
                let end = b[pos + 2..]
                    .iter()
                    .position(|&c| c == b'"')
                    .map_or(pos + 2, |e| pos + 3 + e);
                let start = b[..pos].iter().rposition(|&c| c == b' ').unwrap_or(pos);
                v.drain(start..end.min(v.len()));
            }
        }
        2 => {
            // corrupt digits
            for _ in 0..1 + rng.below(5) {
                let i = rng.below(v.len());
                if v[i].is_ascii_digit() {
                    v[i] = b"x9e-.+0"[rng.below(7)];
                }
            }
        }
        3 => {
            // number to a huge exponent
            if let Some(pos) = find_nth(b, b"e+0", rng.below(200)) {
                v[pos + 2] = b'3';
            }
        }
        4 => {
            // duplicate or delete a chunk
            let i = rng.below(v.len());
            let j = (i + rng.below(400)).min(v.len());
            let chunk = v[i..j].to_vec();
            if rng.below(2) == 0 {
                v.drain(i..j);
            } else {
                let k = rng.below(v.len());
                v.splice(k..k, chunk);
            }
        }
        _ => {
            // swap element names
            let names: [&[u8]; 6] = [b"line", b"arc", b"spiral", b"width", b"lane", b"road"];
            let from = names[rng.below(6)];
            let to = names[rng.below(6)];
            if let Some(pos) = find_nth(b, from, rng.below(50)) {
                v.splice(pos..pos + from.len(), to.iter().copied());
            }
        }
    }
    String::from_utf8_lossy(&v).into_owned()
}

fn find_nth(hay: &[u8], needle: &[u8], n: usize) -> Option<usize> {
    let mut count = 0;
    let mut last = None;
    for i in 0..hay.len().saturating_sub(needle.len()) {
        if &hay[i..i + needle.len()] == needle {
            last = Some(i);
            if count == n {
                return last;
            }
            count += 1;
        }
    }
    last
}

#[test]
fn garbage_never_panics() {
    let garbage = [
        "",
        " ",
        "<",
        "<?xml version=\"1.0\"?>",
        "<OpenDRIVE>",
        "<OpenDRIVE/>",
        "<OpenDRIVE><road/></OpenDRIVE>",
        "<OpenDRIVE><road id=\"1\" length=\"0\"><planView><geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"0\"><spiral curvStart=\"0\" curvEnd=\"0\"/></geometry></planView></road></OpenDRIVE>",
        "<OpenDRIVE><road id=\"1\" length=\"1e300\"><planView><geometry s=\"0\" x=\"1e300\" y=\"-1e300\" hdg=\"1e300\" length=\"1e300\"><spiral curvStart=\"1e300\" curvEnd=\"-1e300\"/></geometry></planView><lanes><laneSection s=\"0\"><right><lane id=\"-2147483648\" type=\"driving\"><width sOffset=\"0\" a=\"1e300\" b=\"1e300\" c=\"0\" d=\"0\"/></lane></right></laneSection></lanes></road></OpenDRIVE>",
        "<OpenDRIVE><road id=\"1\" length=\"10\"><planView><geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><paramPoly3 aU=\"0\" bU=\"0\" cU=\"0\" dU=\"0\" aV=\"0\" bV=\"0\" cV=\"0\" dV=\"0\"/></geometry></planView><lanes><laneSection s=\"5\"><left><lane id=\"1\" type=\"driving\"><border sOffset=\"0\" a=\"-3\" b=\"0\" c=\"0\" d=\"0\"/></lane></left></laneSection><laneSection s=\"2\"/></lanes></road></OpenDRIVE>",
        "<OpenDRIVE><road id=\"1\" length=\"10\"><planView><geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><poly3 a=\"0\" b=\"1e10\" c=\"-1e10\" d=\"1e10\"/></geometry></planView></road></OpenDRIVE>",
        "<!DOCTYPE x [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;\">]><OpenDRIVE name=\"&b;\"/>",
        "\u{0}\u{1}\u{feff}<OpenDRIVE>",
    ];
    for g in garbage {
        if let Ok(net) = parse_str(g) {
            exercise(&net, true);
        }
    }
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for _ in 0..300 {
        let n = rng.below(200);
        let s: String = (0..n)
            .map(|_| char::from(b"<>/=\" abcdeOPENDRIVroadlinegeomtry0123456789.-"[rng.below(46)]))
            .collect();
        if let Ok(net) = parse_str(&s) {
            exercise(&net, true);
        }
    }
}

#[test]
fn mutated_real_files_never_panic() {
    let files = common::xodr_files();
    let mut rng = Rng(12345);
    let mut parsed_ok = 0;
    let mut total = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let big = text.len() > 500_000;
        let rounds = if big { 6 } else { 40 };
        for _ in 0..rounds {
            let m = mutate(&mut rng, &text);
            total += 1;
            match parse_str(&m) {
                Ok(net) => {
                    parsed_ok += 1;
                    exercise(&net, !big);
                }
                Err(e) => assert!(!e.to_string().is_empty()),
            }
        }
    }
    println!("{total} mutated files, {parsed_ok} still parsed");
}
