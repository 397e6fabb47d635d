//! Network summary for `xodr info`.

use std::fmt;

use crate::geometry::GeometryKind;
use crate::network::{
    Connection, ContactPoint, ElementType, LaneType, Network, RoadLink, TrafficRule,
};

/// Number of plan-view geometries of each kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GeometryCounts {
    /// `line` records.
    pub line: usize,
    /// `arc` records.
    pub arc: usize,
    /// `spiral` records.
    pub spiral: usize,
    /// `poly3` records.
    pub poly3: usize,
    /// `paramPoly3` records.
    pub param_poly3: usize,
    /// Records shorter than [`crate::DEGENERATE_LENGTH`] (counted in their kind too).
    pub degenerate: usize,
}

impl GeometryCounts {
    /// Total number of records.
    pub fn total(&self) -> usize {
        self.line + self.arc + self.spiral + self.poly3 + self.param_poly3
    }
}

/// One lane of a lane section.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneInfo {
    /// Lane id.
    pub id: i32,
    /// Lane type.
    pub lane_type: LaneType,
    /// Width at the start of the section (metres).
    pub width_at_start: f64,
}

/// One lane section.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionInfo {
    /// Section start s.
    pub s: f64,
    /// Lanes from the leftmost to the rightmost (centre lane omitted).
    pub lanes: Vec<LaneInfo>,
}

/// Summary of one road.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadInfo {
    /// Road id.
    pub id: String,
    /// Road name.
    pub name: String,
    /// Length (metres).
    pub length: f64,
    /// Junction the road belongs to.
    pub junction: Option<String>,
    /// Geometry counts.
    pub geometries: GeometryCounts,
    /// Lane sections.
    pub sections: Vec<SectionInfo>,
    /// Smallest |radius| of the reference line (sampled; infinite if straight).
    pub min_radius: f64,
    /// Road s where it occurs.
    pub min_radius_s: f64,
    /// Predecessor link.
    pub predecessor: Option<RoadLink>,
    /// Successor link.
    pub successor: Option<RoadLink>,
}

/// Summary of one junction.
#[derive(Debug, Clone, PartialEq)]
pub struct JunctionInfo {
    /// Junction id.
    pub id: String,
    /// Junction name.
    pub name: String,
    /// Its connections.
    pub connections: Vec<Connection>,
}

/// Summary of a network.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkInfo {
    /// Header name.
    pub name: String,
    /// (revMajor, revMinor).
    pub revision: (u32, u32),
    /// Header vendor.
    pub vendor: String,
    /// Georeference text.
    pub geo_reference: Option<String>,
    /// Local origin (file coordinates).
    pub origin: (f64, f64),
    /// Traffic rule.
    pub rule: TrafficRule,
    /// Total reference-line length of all roads.
    pub total_length: f64,
    /// Per road.
    pub roads: Vec<RoadInfo>,
    /// Per junction.
    pub junctions: Vec<JunctionInfo>,
}

/// Summarises a network.
pub fn network_info(net: &Network) -> NetworkInfo {
    let roads: Vec<RoadInfo> = net
        .roads
        .iter()
        .map(|road| {
            let mut counts = GeometryCounts::default();
            let (mut min_r, mut min_s) = (f64::INFINITY, 0.0);
            let mut consider = |k: f64, s: f64| {
                if k.abs() > 0.0 && 1.0 / k.abs() < min_r {
                    min_r = 1.0 / k.abs();
                    min_s = s;
                }
            };
            for g in &road.geometries {
                match g.kind {
                    GeometryKind::Line => counts.line += 1,
                    GeometryKind::Arc { .. } => counts.arc += 1,
                    GeometryKind::Spiral { .. } => counts.spiral += 1,
                    GeometryKind::Poly3 { .. } => counts.poly3 += 1,
                    GeometryKind::ParamPoly3 { .. } => counts.param_poly3 += 1,
                }
                if g.is_degenerate() {
                    counts.degenerate += 1;
                    continue;
                }
                match g.kind {
                    GeometryKind::Line => {}
                    GeometryKind::Arc { curvature } => consider(curvature, g.s),
                    GeometryKind::Spiral {
                        curv_start,
                        curv_end,
                    } => {
                        consider(curv_start, g.s);
                        consider(curv_end, g.s_end());
                    }
                    _ => {
                        let n = ((g.length / 0.5).ceil() as usize).clamp(8, 2000);
                        for i in 0..=n {
                            let ds = g.length * i as f64 / n as f64;
                            consider(g.eval(ds).curvature, g.s + ds);
                        }
                    }
                }
            }
            let sections = road
                .sections
                .iter()
                .enumerate()
                .map(|(i, sec)| SectionInfo {
                    s: sec.s,
                    lanes: road
                        .lane_borders_in_section(i, sec.s)
                        .map(|b| {
                            b.lanes
                                .iter()
                                .map(|l| LaneInfo {
                                    id: l.id,
                                    lane_type: l.lane_type.clone(),
                                    width_at_start: l.width(),
                                })
                                .collect()
                        })
                        .unwrap_or_default(),
                })
                .collect();
            RoadInfo {
                id: road.id.clone(),
                name: road.name.clone(),
                length: road.length,
                junction: road.junction.clone(),
                geometries: counts,
                sections,
                min_radius: min_r,
                min_radius_s: min_s,
                predecessor: road.predecessor.clone(),
                successor: road.successor.clone(),
            }
        })
        .collect();
    NetworkInfo {
        name: net.header.name.clone(),
        revision: (net.header.rev_major, net.header.rev_minor),
        vendor: net.header.vendor.clone(),
        geo_reference: net.header.geo_reference.clone(),
        origin: net.origin,
        rule: net.rule,
        total_length: net.roads.iter().map(|r| r.length).sum(),
        roads,
        junctions: net
            .junctions
            .iter()
            .map(|j| JunctionInfo {
                id: j.id.clone(),
                name: j.name.clone(),
                connections: j.connections.clone(),
            })
            .collect(),
    }
}

fn link_str(l: &Option<RoadLink>) -> String {
    match l {
        None => "-".to_string(),
        Some(l) => {
            let kind = match l.element_type {
                ElementType::Road => "road",
                ElementType::Junction => "junction",
            };
            let cp = match l.contact_point {
                Some(ContactPoint::Start) => " (start)",
                Some(ContactPoint::End) => " (end)",
                None => "",
            };
            format!("{kind} {}{cp}", l.element_id)
        }
    }
}

impl fmt::Display for NetworkInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "OpenDRIVE {}.{}  name '{}'  vendor '{}'  rule {}",
            self.revision.0,
            self.revision.1,
            self.name,
            self.vendor,
            match self.rule {
                TrafficRule::Rht => "RHT",
                TrafficRule::Lht => "LHT",
            }
        )?;
        if let Some(g) = &self.geo_reference {
            writeln!(f, "geoReference: {g}")?;
        }
        writeln!(
            f,
            "local origin: ({:.3}, {:.3})  roads: {}  junctions: {}  total length: {:.1} m",
            self.origin.0,
            self.origin.1,
            self.roads.len(),
            self.junctions.len(),
            self.total_length
        )?;
        for r in &self.roads {
            let g = &r.geometries;
            let radius = if r.min_radius.is_finite() {
                format!("{:.2} m at s={:.1}", r.min_radius, r.min_radius_s)
            } else {
                "straight".to_string()
            };
            writeln!(
                f,
                "road {} '{}'  length {:.3}  junction {}  min radius {}",
                r.id,
                r.name,
                r.length,
                r.junction.as_deref().unwrap_or("-"),
                radius
            )?;
            writeln!(
                f,
                "  geometries: {} (line {}, arc {}, spiral {}, poly3 {}, paramPoly3 {}; {} degenerate)",
                g.total(),
                g.line,
                g.arc,
                g.spiral,
                g.poly3,
                g.param_poly3,
                g.degenerate
            )?;
            writeln!(
                f,
                "  predecessor: {}  successor: {}",
                link_str(&r.predecessor),
                link_str(&r.successor)
            )?;
            for sec in &r.sections {
                let lanes: Vec<String> = sec
                    .lanes
                    .iter()
                    .map(|l| format!("{}:{}:{:.2}", l.id, l.lane_type, l.width_at_start))
                    .collect();
                writeln!(f, "  section s={:.3}: {}", sec.s, lanes.join(" "))?;
            }
        }
        for j in &self.junctions {
            writeln!(
                f,
                "junction {} '{}': {} connections",
                j.id,
                j.name,
                j.connections.len()
            )?;
            for c in &j.connections {
                let links: Vec<String> = c
                    .lane_links
                    .iter()
                    .map(|l| format!("{}->{}", l.from, l.to))
                    .collect();
                let cp = match c.contact_point {
                    Some(ContactPoint::Start) => "start",
                    Some(ContactPoint::End) => "end",
                    None => "?",
                };
                writeln!(
                    f,
                    "  {}: road {} -> road {} ({})  lanes {}",
                    c.id,
                    c.incoming_road,
                    c.connecting_road,
                    cp,
                    links.join(" ")
                )?;
            }
        }
        Ok(())
    }
}
