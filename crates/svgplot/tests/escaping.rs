//! Text is XML-escaped everywhere it is written.

mod common;

use tractrix_svgplot::{escape_xml, palette, Chart, MapFigure, Style, TextStyle};

const NASTY: &str = "a & b < c > d \"e\" 'f' </text><script>x</script> \u{1} ]]> &amp;";

#[test]
fn escape_function() {
    assert_eq!(escape_xml("&<>\"'"), "&amp;&lt;&gt;&quot;&apos;");
    assert_eq!(escape_xml("plain ß β κ"), "plain ß β κ");
    assert_eq!(escape_xml("a\u{0}b\u{1f}c\td\u{FFFF}"), "abc\td");
    assert_eq!(escape_xml("&amp;"), "&amp;amp;");
}

fn expected() -> String {
    NASTY.replace('\u{1}', "")
}

#[test]
fn map_text_round_trips() {
    let mut m = MapFigure::new();
    m.set_title(NASTY)
        .add_subtitle(NASTY)
        .polyline(&[(0.0, 0.0), (10.0, 5.0)], Style::line(palette::BLUE, 1.0))
        .text((5.0, 2.0), NASTY, TextStyle::default().with_halo(true))
        .legend_line(NASTY, Style::line(palette::BLUE, 1.0));
    let svg = m.to_svg();
    common::check_svg(&svg);
    let texts = common::texts(&svg);
    // Title, subtitle, label (twice with its halo) and legend label.
    assert!(
        texts.iter().filter(|t| **t == expected()).count() >= 5,
        "{texts:?}"
    );
    assert!(!svg.contains("<script>"));
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let title = doc.descendants().find(|n| n.has_tag_name("title")).unwrap();
    assert_eq!(title.text(), Some(expected().as_str()));
}

#[test]
fn chart_text_round_trips() {
    let mut c = Chart::new();
    c.set_title(NASTY).add_subtitle(NASTY).set_x_label(NASTY);
    c.add_panel(NASTY)
        .add_series(
            NASTY,
            &[0.0, 1.0],
            &[0.0, 1.0],
            Style::line(palette::BLUE, 1.0),
        )
        .add_ref_line(0.5, NASTY, Style::line(palette::VERMILLION, 1.0));
    c.add_x_marker(0.5, NASTY, Style::line(palette::GREY, 1.0));
    let svg = c.to_svg();
    common::check_svg(&svg);
    let texts = common::texts(&svg);
    assert!(
        texts.iter().filter(|t| **t == expected()).count() >= 6,
        "{texts:?}"
    );
}

#[test]
fn font_family_is_set() {
    let svg = MapFigure::new().to_svg();
    assert!(svg.contains(r#"font-family="DejaVu Sans, Arial, Helvetica, sans-serif""#));
}
