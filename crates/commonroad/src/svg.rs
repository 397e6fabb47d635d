//! SVG drawing of a scenario.

use tractrix_svgplot::{palette, MapFigure, Style, TextStyle};

use crate::info::outline;
use crate::map::{CommonRoad, Point};

fn pts(v: &[Point]) -> Vec<(f64, f64)> {
    v.iter().map(|p| (p[0], p[1])).collect()
}

/// Draws the lanelets (area, bounds, centre line dashed, id at the middle of the centre
/// line), the static obstacles at their initial poses, the dynamic obstacles' initial
/// positions and the planning problems' initial states, with a scale bar; world
/// coordinates, equal aspect.
pub fn scenario_svg(map: &CommonRoad, title: &str) -> String {
    let mut fig = MapFigure::new();
    fig.set_title(title);
    fig.add_subtitle(&format!(
        "CommonRoad {}: {} lanelets, {} static and {} dynamic obstacles, {} planning problems",
        map.version,
        map.lanelets.len(),
        map.static_obstacles.len(),
        map.dynamic_obstacles.len(),
        map.planning_problems.len()
    ));
    let area = Style::area(palette::PALE_GREY, 1.0);
    let bound = Style::line(palette::GREY, 0.8);
    let centre = Style::line(palette::BLUE, 0.8).dashed();
    for l in &map.lanelets {
        fig.polygon(&pts(&outline(l)), area.clone());
    }
    for l in &map.lanelets {
        fig.polyline(&pts(&l.left), bound.clone());
        fig.polyline(&pts(&l.right), bound.clone());
        fig.polyline(&pts(&l.centre()), centre.clone());
    }
    let obstacle = Style::area(palette::DARK_GREY, 0.85).with_stroke(palette::BLACK, 1.0);
    for o in &map.static_obstacles {
        for poly in o.occupancy().outlines() {
            fig.polygon(&pts(&poly), obstacle.clone());
        }
    }
    let dynamic = Style::area(palette::ORANGE, 0.9).with_stroke(palette::BLACK, 0.5);
    for o in &map.dynamic_obstacles {
        if let Some(p) = o.position {
            fig.circle((p[0], p[1]), 1.0, dynamic.clone());
        }
    }
    let start = Style::line(palette::VERMILLION, 2.0);
    for p in &map.planning_problems {
        let q = p.initial.pose.position;
        let th = p.initial.pose.orientation;
        fig.arrow(
            (q[0], q[1]),
            (q[0] + 5.0 * th.cos(), q[1] + 5.0 * th.sin()),
            start.clone(),
        );
    }
    let label = TextStyle::new(11.0)
        .with_color(palette::BLUE)
        .centered()
        .with_halo(true);
    for l in &map.lanelets {
        let c = l.centre();
        let m = c[c.len() / 2];
        fig.text((m[0], m[1]), &l.id.to_string(), label.clone());
    }
    fig.legend_patch("Lanelet", area)
        .legend_line("Centre line (id at its middle)", centre)
        .legend_patch("Static obstacle", obstacle);
    if !map.dynamic_obstacles.is_empty() {
        fig.legend_marker("Dynamic obstacle, initial position (ignored)", dynamic);
    }
    if !map.planning_problems.is_empty() {
        fig.legend_line("Planning problem: initial state", start);
    }
    fig.to_svg()
}
