//! OpenDRIVE XML parsing (roxmltree).

use std::collections::HashSet;

use roxmltree::{Document, Node};

use crate::error::{Error, Location, Result};
use crate::geometry::{Cubic, Geometry, GeometryKind, PRange};
use crate::network::{
    Connection, ContactPoint, ElementType, Header, Junction, Lane, LaneLink, LaneSection, LaneType,
    Network, PolyRecord, Road, RoadLink, TrafficRule,
};

/// Options of [`parse_str_with`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ParseOptions {
    /// File coordinates of the local origin. `None` (the default) uses the
    /// start point of the first geometry in the file; `Some((0.0, 0.0))`
    /// keeps file coordinates.
    pub origin: Option<(f64, f64)>,
}

/// Parses an OpenDRIVE document with default options.
pub fn parse_str(xml: &str) -> Result<Network> {
    parse_str_with(xml, &ParseOptions::default())
}

/// Reads and parses an OpenDRIVE file with default options.
pub fn parse_file(path: impl AsRef<std::path::Path>) -> Result<Network> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_str(&text)
}

/// Parses an OpenDRIVE document.
pub fn parse_str_with(xml: &str, opts: &ParseOptions) -> Result<Network> {
    let popts = roxmltree::ParsingOptions {
        allow_dtd: true,
        nodes_limit: 20_000_000,
        ..Default::default()
    };
    let doc = Document::parse_with_options(xml, popts).map_err(|e| Error::Xml(e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "OpenDRIVE" {
        return Err(Error::NotOpenDrive(root.tag_name().name().to_string()));
    }
    let p = Parser { doc: &doc };
    p.network(root, opts)
}

struct Parser<'a, 'input> {
    doc: &'a Document<'input>,
}

fn elements<'a, 'input: 'a>(
    node: Node<'a, 'input>,
    tag: &'static str,
) -> impl Iterator<Item = Node<'a, 'input>> + 'a {
    node.children()
        .filter(move |n| n.is_element() && n.tag_name().name() == tag)
}

fn first<'a, 'input>(node: Node<'a, 'input>, tag: &'static str) -> Option<Node<'a, 'input>> {
    elements(node, tag).next()
}

impl<'a, 'input> Parser<'a, 'input> {
    fn loc(&self, node: Node, road: Option<&str>) -> Box<Location> {
        Box::new(Location {
            element: node.tag_name().name().to_string(),
            road: road.map(str::to_string),
            line: self.doc.text_pos_at(node.range().start).row,
        })
    }

    fn req<'n>(&self, node: Node<'n, 'input>, attr: &str, road: Option<&str>) -> Result<&'n str> {
        node.attribute(attr).ok_or_else(|| Error::MissingAttribute {
            at: self.loc(node, road),
            attribute: attr.to_string(),
        })
    }

    fn invalid(
        &self,
        node: Node,
        attr: &str,
        value: &str,
        expected: &str,
        road: Option<&str>,
    ) -> Error {
        Error::InvalidAttribute {
            at: self.loc(node, road),
            attribute: attr.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    fn num(&self, node: Node, attr: &str, value: &str, road: Option<&str>) -> Result<f64> {
        match value.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.invalid(node, attr, value, "a finite number", road)),
        }
    }

    fn req_f64(&self, node: Node, attr: &str, road: Option<&str>) -> Result<f64> {
        let v = self.req(node, attr, road)?;
        self.num(node, attr, v, road)
    }

    fn int(&self, node: Node, attr: &str, value: &str, road: Option<&str>) -> Result<i32> {
        let t = value.trim();
        if let Ok(v) = t.parse::<i32>() {
            return Ok(v);
        }
        match t.parse::<f64>() {
            Ok(f) if f.is_finite() && f.fract() == 0.0 && f.abs() < 1e9 => Ok(f as i32),
            _ => Err(self.invalid(node, attr, value, "an integer", road)),
        }
    }

    fn req_i32(&self, node: Node, attr: &str, road: Option<&str>) -> Result<i32> {
        let v = self.req(node, attr, road)?;
        self.int(node, attr, v, road)
    }

    fn cubic(&self, node: Node, road: Option<&str>, names: [&str; 4]) -> Result<Cubic> {
        Ok(Cubic::new(
            self.req_f64(node, names[0], road)?,
            self.req_f64(node, names[1], road)?,
            self.req_f64(node, names[2], road)?,
            self.req_f64(node, names[3], road)?,
        ))
    }

    fn network(&self, root: Node, opts: &ParseOptions) -> Result<Network> {
        let header = match first(root, "header") {
            Some(h) => self.header(h)?,
            None => Header {
                rev_major: 1,
                ..Header::default()
            },
        };
        let origin = match opts.origin {
            Some(o) => o,
            None => self.first_geometry_start(root),
        };
        let mut roads = Vec::new();
        let mut ids = HashSet::new();
        let mut rule = None;
        for rn in elements(root, "road") {
            let (road, explicit_rule) = self.road(rn, origin)?;
            if !ids.insert(road.id.clone()) {
                return Err(Error::Invalid {
                    at: self.loc(rn, Some(&road.id)),
                    message: format!("duplicate road id '{}'", road.id),
                });
            }
            if rule.is_none() && explicit_rule {
                rule = Some(road.rule);
            }
            roads.push(road);
        }
        let mut junctions = Vec::new();
        let mut jids = HashSet::new();
        for jn in elements(root, "junction") {
            let j = self.junction(jn)?;
            if !jids.insert(j.id.clone()) {
                return Err(Error::Invalid {
                    at: self.loc(jn, None),
                    message: format!("duplicate junction id '{}'", j.id),
                });
            }
            junctions.push(j);
        }
        let mut net = Network::new(header, origin, roads, junctions);
        net.rule = rule.unwrap_or_default();
        Ok(net)
    }

    fn first_geometry_start(&self, root: Node) -> (f64, f64) {
        for rn in elements(root, "road") {
            if let Some(g) = first(rn, "planView").and_then(|pv| first(pv, "geometry")) {
                let x = g.attribute("x").and_then(|v| v.trim().parse::<f64>().ok());
                let y = g.attribute("y").and_then(|v| v.trim().parse::<f64>().ok());
                if let (Some(x), Some(y)) = (x, y) {
                    if x.is_finite() && y.is_finite() {
                        return (x, y);
                    }
                }
                return (0.0, 0.0);
            }
        }
        (0.0, 0.0)
    }

    fn header(&self, h: Node) -> Result<Header> {
        let rev = |attr: &str, default: u32| -> Result<u32> {
            match h.attribute(attr) {
                None => Ok(default),
                Some(v) => v
                    .trim()
                    .parse::<u32>()
                    .map_err(|_| self.invalid(h, attr, v, "a non-negative integer", None)),
            }
        };
        let geo_reference = first(h, "geoReference").map(|g| {
            g.descendants()
                .filter(|n| n.is_text())
                .filter_map(|n| n.text())
                .collect::<String>()
                .trim()
                .to_string()
        });
        Ok(Header {
            rev_major: rev("revMajor", 1)?,
            rev_minor: rev("revMinor", 0)?,
            name: h.attribute("name").unwrap_or("").to_string(),
            vendor: h.attribute("vendor").unwrap_or("").to_string(),
            geo_reference,
        })
    }

    fn road(&self, rn: Node, origin: (f64, f64)) -> Result<(Road, bool)> {
        let id = self.req(rn, "id", None)?.trim().to_string();
        let rid = Some(id.as_str());
        let length = self.req_f64(rn, "length", rid)?;
        if length < 0.0 {
            return Err(self.invalid(rn, "length", &length.to_string(), "a length >= 0", rid));
        }
        let junction = match rn.attribute("junction").map(str::trim) {
            None | Some("-1") | Some("") => None,
            Some(j) => Some(j.to_string()),
        };
        let (rule, explicit_rule) = match rn.attribute("rule") {
            None => (TrafficRule::Rht, false),
            Some(v) => match v.trim().to_ascii_uppercase().as_str() {
                "RHT" => (TrafficRule::Rht, true),
                "LHT" => (TrafficRule::Lht, true),
                _ => return Err(self.invalid(rn, "rule", v, "RHT or LHT", rid)),
            },
        };
        let (mut predecessor, mut successor) = (None, None);
        if let Some(link) = first(rn, "link") {
            if let Some(p) = first(link, "predecessor") {
                predecessor = Some(self.road_link(p, rid)?);
            }
            if let Some(s) = first(link, "successor") {
                successor = Some(self.road_link(s, rid)?);
            }
        }
        let mut geometries = Vec::new();
        if let Some(pv) = first(rn, "planView") {
            for g in elements(pv, "geometry") {
                geometries.push(self.geometry(g, rid, origin)?);
            }
        }
        geometries.sort_by(|a, b| a.s.total_cmp(&b.s));
        let mut lane_offsets = Vec::new();
        let mut sections = Vec::new();
        if let Some(lanes) = first(rn, "lanes") {
            for lo in elements(lanes, "laneOffset") {
                let s = self.req_f64(lo, "s", rid)?;
                let poly = self.cubic(lo, rid, ["a", "b", "c", "d"])?;
                lane_offsets.push(PolyRecord { start: s, poly });
            }
            for sec in elements(lanes, "laneSection") {
                sections.push(self.section(sec, rid)?);
            }
        }
        lane_offsets.sort_by(|a, b| a.start.total_cmp(&b.start));
        sections.sort_by(|a, b| a.s.total_cmp(&b.s));
        Ok((
            Road {
                name: rn.attribute("name").unwrap_or("").to_string(),
                id,
                length,
                junction,
                rule,
                predecessor,
                successor,
                geometries,
                lane_offsets,
                sections,
            },
            explicit_rule,
        ))
    }

    fn contact_point(
        &self,
        n: Node,
        attr: &str,
        road: Option<&str>,
    ) -> Result<Option<ContactPoint>> {
        match n.attribute(attr) {
            None => Ok(None),
            Some(v) => match v.trim().to_ascii_lowercase().as_str() {
                "start" => Ok(Some(ContactPoint::Start)),
                "end" => Ok(Some(ContactPoint::End)),
                "" => Ok(None),
                _ => Err(self.invalid(n, attr, v, "start or end", road)),
            },
        }
    }

    fn road_link(&self, n: Node, road: Option<&str>) -> Result<RoadLink> {
        let et = self.req(n, "elementType", road)?;
        let element_type = match et.trim().to_ascii_lowercase().as_str() {
            "road" => ElementType::Road,
            "junction" => ElementType::Junction,
            _ => return Err(self.invalid(n, "elementType", et, "road or junction", road)),
        };
        let element_id = self.req(n, "elementId", road)?.trim().to_string();
        let contact_point = self.contact_point(n, "contactPoint", road)?;
        Ok(RoadLink {
            element_type,
            element_id,
            contact_point,
        })
    }

    fn geometry(&self, g: Node, road: Option<&str>, origin: (f64, f64)) -> Result<Geometry> {
        let s = self.req_f64(g, "s", road)?;
        let x = self.req_f64(g, "x", road)?;
        let y = self.req_f64(g, "y", road)?;
        let hdg = self.req_f64(g, "hdg", road)?;
        let length = self.req_f64(g, "length", road)?;
        if length < 0.0 {
            return Err(self.invalid(g, "length", &length.to_string(), "a length >= 0", road));
        }
        let child = g.children().find(|n| n.is_element());
        let Some(c) = child else {
            return Err(Error::UnknownGeometry {
                at: self.loc(g, road),
                kind: String::new(),
            });
        };
        let kind = match c.tag_name().name() {
            "line" => GeometryKind::Line,
            "arc" => GeometryKind::Arc {
                curvature: self.req_f64(c, "curvature", road)?,
            },
            "spiral" => GeometryKind::Spiral {
                curv_start: self.req_f64(c, "curvStart", road)?,
                curv_end: self.req_f64(c, "curvEnd", road)?,
            },
            "poly3" => GeometryKind::Poly3 {
                v: self.cubic(c, road, ["a", "b", "c", "d"])?,
            },
            "paramPoly3" => {
                let p_range = match c.attribute("pRange") {
                    None => PRange::Normalized,
                    Some(v) => match v.trim().to_ascii_lowercase().as_str() {
                        "arclength" => PRange::ArcLength,
                        "normalized" => PRange::Normalized,
                        _ => {
                            return Err(self.invalid(
                                c,
                                "pRange",
                                v,
                                "arcLength or normalized",
                                road,
                            ))
                        }
                    },
                };
                GeometryKind::ParamPoly3 {
                    u: self.cubic(c, road, ["aU", "bU", "cU", "dU"])?,
                    v: self.cubic(c, road, ["aV", "bV", "cV", "dV"])?,
                    p_range,
                }
            }
            other => {
                return Err(Error::UnknownGeometry {
                    at: self.loc(g, road),
                    kind: other.to_string(),
                })
            }
        };
        Ok(Geometry::new(
            s,
            x - origin.0,
            y - origin.1,
            hdg,
            length,
            kind,
        ))
    }

    fn section(&self, sec: Node, road: Option<&str>) -> Result<LaneSection> {
        let s = self.req_f64(sec, "s", road)?;
        let single_side = matches!(
            sec.attribute("singleSide").map(|v| v.trim().to_ascii_lowercase()),
            Some(ref v) if v == "true" || v == "1"
        );
        let mut left = Vec::new();
        let mut right = Vec::new();
        let mut center = None;
        let mut seen = HashSet::new();
        for (side, tag) in [(1i32, "left"), (0, "center"), (-1, "right")] {
            let Some(sn) = first(sec, tag) else { continue };
            for ln in elements(sn, "lane") {
                let lane = self.lane(ln, road)?;
                if lane.id.signum() != side {
                    return Err(Error::Invalid {
                        at: self.loc(ln, road),
                        message: format!("lane id {} is not allowed inside <{tag}>", lane.id),
                    });
                }
                if !seen.insert(lane.id) {
                    return Err(Error::Invalid {
                        at: self.loc(ln, road),
                        message: format!("duplicate lane id {} in lane section", lane.id),
                    });
                }
                match side {
                    1 => left.push(lane),
                    -1 => right.push(lane),
                    _ => center = Some(lane),
                }
            }
        }
        left.sort_by_key(|l| l.id);
        right.sort_by_key(|l| std::cmp::Reverse(l.id));
        Ok(LaneSection {
            s,
            single_side,
            left,
            center,
            right,
        })
    }

    fn lane(&self, ln: Node, road: Option<&str>) -> Result<Lane> {
        let id = self.req_i32(ln, "id", road)?;
        let lane_type = LaneType::parse(self.req(ln, "type", road)?);
        let (mut predecessor, mut successor) = (None, None);
        if let Some(link) = first(ln, "link") {
            if let Some(p) = first(link, "predecessor") {
                predecessor = Some(self.req_i32(p, "id", road)?);
            }
            if let Some(s) = first(link, "successor") {
                successor = Some(self.req_i32(s, "id", road)?);
            }
        }
        let mut widths = Vec::new();
        for w in elements(ln, "width") {
            let start = self.req_f64(w, "sOffset", road)?;
            widths.push(PolyRecord {
                start,
                poly: self.cubic(w, road, ["a", "b", "c", "d"])?,
            });
        }
        let mut borders = Vec::new();
        for b in elements(ln, "border") {
            let start = self.req_f64(b, "sOffset", road)?;
            borders.push(PolyRecord {
                start,
                poly: self.cubic(b, road, ["a", "b", "c", "d"])?,
            });
        }
        widths.sort_by(|a, b| a.start.total_cmp(&b.start));
        borders.sort_by(|a, b| a.start.total_cmp(&b.start));
        Ok(Lane {
            id,
            lane_type,
            predecessor,
            successor,
            widths,
            borders,
        })
    }

    fn junction(&self, jn: Node) -> Result<Junction> {
        let id = self.req(jn, "id", None)?.trim().to_string();
        let mut connections = Vec::new();
        for cn in elements(jn, "connection") {
            let cid = cn.attribute("id").unwrap_or("").trim().to_string();
            let incoming_road = self.req(cn, "incomingRoad", None)?.trim().to_string();
            let connecting_road = match cn
                .attribute("connectingRoad")
                .or_else(|| cn.attribute("linkedRoad"))
            {
                Some(v) => v.trim().to_string(),
                None => {
                    return Err(Error::MissingAttribute {
                        at: self.loc(cn, None),
                        attribute: "connectingRoad".to_string(),
                    })
                }
            };
            let contact_point = self.contact_point(cn, "contactPoint", None)?;
            let mut lane_links = Vec::new();
            for ll in elements(cn, "laneLink") {
                lane_links.push(LaneLink {
                    from: self.req_i32(ll, "from", None)?,
                    to: self.req_i32(ll, "to", None)?,
                });
            }
            connections.push(Connection {
                id: cid,
                incoming_road,
                connecting_road,
                contact_point,
                lane_links,
            });
        }
        Ok(Junction {
            name: jn.attribute("name").unwrap_or("").to_string(),
            id,
            connections,
        })
    }
}
