//! Helpers shared by the integration tests.
#![allow(dead_code)]

/// Parses the SVG, checks the root element, and returns (width, height).
pub fn check_svg(svg: &str) -> (f64, f64) {
    let doc = roxmltree::Document::parse(svg)
        .unwrap_or_else(|e| panic!("not well-formed XML: {e}\n{svg}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    let num = |name: &str| -> f64 {
        root.attribute(name)
            .unwrap_or_else(|| panic!("missing {name}"))
            .parse()
            .unwrap_or_else(|_| panic!("bad {name}"))
    };
    let (w, h) = (num("width"), num("height"));
    assert!(
        w.is_finite() && w > 0.0 && h.is_finite() && h > 0.0,
        "size {w} x {h}"
    );
    let vb: Vec<f64> = root
        .attribute("viewBox")
        .expect("viewBox")
        .split(' ')
        .map(|v| v.parse().expect("viewBox number"))
        .collect();
    assert_eq!(vb, vec![0.0, 0.0, w, h]);
    let ids: Vec<&str> = doc
        .descendants()
        .filter_map(|n| n.attribute("id"))
        .collect();
    for node in doc.descendants().filter(|n| n.is_element()) {
        if let Some(url) = node.attribute("clip-path") {
            let id = url.trim_start_matches("url(#").trim_end_matches(')');
            assert!(ids.contains(&id), "clip-path {url} refers to no element");
        }
        for a in node.attributes() {
            let v = a.value();
            assert!(
                !v.contains("NaN") && !v.contains("inf"),
                "non-finite number in {}={v}",
                a.name()
            );
        }
    }
    (w, h)
}

/// Absolute points of the path data written by the library (`M x y`,
/// relative `l dx dy ...`, `z`).
pub fn path_points(d: &str) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    let mut nums: Vec<f64> = Vec::new();
    let mut cmd = ' ';
    let mut cur = (0.0, 0.0);
    let mut start = (0.0, 0.0);
    let mut flush =
        |cmd: char, nums: &mut Vec<f64>, cur: &mut (f64, f64), start: &mut (f64, f64)| {
            for (i, pair) in nums.chunks(2).enumerate() {
                assert_eq!(pair.len(), 2, "odd number count in {d}");
                match cmd {
                    'M' if i == 0 => {
                        *cur = (pair[0], pair[1]);
                        *start = *cur;
                    }
                    'M' => *cur = (pair[0], pair[1]),
                    'l' => *cur = (cur.0 + pair[0], cur.1 + pair[1]),
                    other => panic!("unexpected command {other} in {d}"),
                }
                pts.push(*cur);
            }
            nums.clear();
        };
    let mut token = String::new();
    let push_token = |token: &mut String, nums: &mut Vec<f64>| {
        if !token.is_empty() {
            nums.push(
                token
                    .parse()
                    .unwrap_or_else(|_| panic!("bad number {token}")),
            );
            token.clear();
        }
    };
    for c in d.chars() {
        match c {
            'M' | 'l' | 'z' => {
                push_token(&mut token, &mut nums);
                flush(cmd, &mut nums, &mut cur, &mut start);
                if c == 'z' {
                    cur = start;
                }
                cmd = c;
            }
            ' ' => push_token(&mut token, &mut nums),
            '-' => {
                push_token(&mut token, &mut nums);
                token.push(c);
            }
            _ => token.push(c),
        }
    }
    push_token(&mut token, &mut nums);
    flush(cmd, &mut nums, &mut cur, &mut start);
    pts
}

/// All points of all `<path>` elements inside `<g class="{class}">` groups.
pub fn points_in_group(svg: &str, class: &str) -> Vec<(f64, f64)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let mut pts = Vec::new();
    for g in doc
        .descendants()
        .filter(|n| n.has_tag_name("g") && n.attribute("class") == Some(class))
    {
        for p in g.descendants().filter(|n| n.has_tag_name("path")) {
            pts.extend(path_points(p.attribute("d").unwrap()));
        }
    }
    pts
}

/// The text content of every `<text>` element.
pub fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").to_string())
        .collect()
}
