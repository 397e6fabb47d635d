//! Lane routes through the network and their sampled lane-centre lines.
//!
//! # Driving direction
//!
//! Under right-hand traffic (RHT, the default) lanes with negative ids are
//! driven in the road's +s direction and lanes with positive ids against it
//! (the road is traversed backwards); under left-hand traffic (LHT) the
//! opposite. The rule is taken per road (`rule` attribute).
//!
//! # How a route continues
//!
//! * Inside a road, from one lane section to the next, the lane's
//!   `successor` link (or `predecessor` when traversing backwards) is used;
//!   if the lane has no such link, a lane of the next section that links back
//!   to it, or else the lane with the same id, is taken.
//! * At the end of a road whose link is a road: the lane link of the lane (or
//!   a lane on the other road linking back to it) gives the lane on the next
//!   road; the next road is entered at the link's contact point (`end`
//!   means it is traversed backwards).
//! * At the end of a road whose link is a junction: every `connection` of the
//!   junction with this road as `incomingRoad` and a `laneLink` from the lane
//!   is a candidate; the connecting road is entered at the connection's
//!   `contactPoint`.
//!
//! Candidates whose lane does not exist or would be driven against its
//! direction are dropped.

use std::collections::HashSet;
use std::f64::consts::PI;

use crate::error::{Error, Result};
use crate::geometry::gl_integrate;
use crate::network::{ContactPoint, ElementType, LaneType, Network, Road};
use crate::road::{offset_curve_curvature, offset_curve_speed, LaneBorders, Lateral};

/// Which lateral extent a route's `left_width` / `right_width` describe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Edges {
    /// Only the chosen lane.
    Lane,
    /// The chosen lane plus all adjacent (contiguous) lanes of type
    /// `driving` on the same side of the road, i.e. going the same way.
    #[default]
    Carriageway,
    /// The chosen lane plus all contiguous lanes, on both sides of the
    /// centre lane, whose type is paved road surface (see
    /// [`LaneType::is_paved`]: driving, shoulder, parking, biking, restricted
    /// and similar; not sidewalk, border, curb, median or none).
    Road,
}

/// A lane of a road, named by ids.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct LaneRef {
    /// Road id.
    pub road: String,
    /// Lane id (at the end of the road where the route enters it).
    pub lane: i32,
}

impl LaneRef {
    /// Builds a lane reference.
    pub fn new(road: impl Into<String>, lane: i32) -> Self {
        Self {
            road: road.into(),
            lane,
        }
    }
}

impl std::fmt::Display for LaneRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "road '{}' lane {}", self.road, self.lane)
    }
}

/// What to route along.
#[derive(Debug, Clone, PartialEq)]
pub enum RouteSpec {
    /// An explicit list of lanes; each must connect to the next. The lane id
    /// of each element is the lane at the end where the route enters the road.
    Lanes(Vec<LaneRef>),
    /// Start at a lane and follow the network as long as the way is unique
    /// (stops at a dead end, a fork, when the route would revisit a lane it
    /// already drove, or at [`RouteOptions::max_length`]).
    Follow(LaneRef),
    /// Start at a lane and go through the given roads in order; lanes are
    /// chosen by the lane links (an error if a road is not reachable or the
    /// lane into it is ambiguous).
    Roads {
        /// Start lane.
        start: LaneRef,
        /// Road ids after the start road.
        roads: Vec<String>,
    },
}

/// Options of [`build_route`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteOptions {
    /// Maximum spacing of samples in lane-centre arc length (default 0.25 m).
    pub step: f64,
    /// Drivable area reported by the sample widths (default carriageway).
    pub edges: Edges,
    /// Road s on the first road at which to start (default: the end where a
    /// vehicle in that lane enters the road).
    pub start_s: Option<f64>,
    /// Stop the route at this length (lane-centre arc length).
    pub max_length: Option<f64>,
}

impl Default for RouteOptions {
    fn default() -> Self {
        Self {
            step: 0.25,
            edges: Edges::Carriageway,
            start_s: None,
            max_length: None,
        }
    }
}

/// One sample of a route's lane-centre line.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteSample {
    /// Arc length along the lane centre from the route start (monotone).
    pub s: f64,
    /// x (network local frame).
    pub x: f64,
    /// y (network local frame).
    pub y: f64,
    /// Direction of travel (radians, unwrapped: continuous along the route).
    pub heading: f64,
    /// Curvature of the lane centre in the direction of travel (1/m,
    /// positive = turning left).
    pub curvature: f64,
    /// Lateral distance (along the road's t axis) from the lane centre to the
    /// left edge of the drivable area, left as seen in the direction of travel.
    pub left_width: f64,
    /// Same to the right edge.
    pub right_width: f64,
    /// Road the sample lies on.
    pub road_id: String,
    /// Lane the sample lies on.
    pub lane: i32,
    /// s on that road's reference line.
    pub road_s: f64,
}

/// One road traversed by a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteLeg {
    /// Road id.
    pub road_id: String,
    /// Lane ids used, one per lane section traversed (in travel order).
    pub lanes: Vec<i32>,
    /// Whether the road is traversed in +s direction.
    pub forward: bool,
    /// Road s where the leg starts.
    pub s_from: f64,
    /// Road s where the leg ends.
    pub s_to: f64,
    /// Route s at the leg's start.
    pub route_s_start: f64,
    /// Route s at the leg's end.
    pub route_s_end: f64,
}

/// Why a route ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RouteEnd {
    /// All elements of an explicit route were used.
    Complete,
    /// No continuation (road or lane not linked).
    DeadEnd,
    /// Several continuations exist (listed as "road/lane").
    Fork(Vec<String>),
    /// The next lane was already driven by this route.
    LoopClosed,
    /// [`RouteOptions::max_length`] was reached.
    MaxLength,
    /// The lane ends inside a road.
    LaneEnds,
}

/// A sampled lane-centre line along a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteLine {
    /// Samples, spaced at most [`RouteOptions::step`] apart.
    pub samples: Vec<RouteSample>,
    /// Roads traversed, in order.
    pub legs: Vec<RouteLeg>,
    /// The drivable area used for the widths.
    pub edges: Edges,
    /// Largest positional jump of the lane centre (metres) between
    /// consecutive roads, lane sections, or plan-view / lane records that do
    /// not join exactly; such a jump is added to s as a straight step.
    pub max_joint_gap: f64,
    /// Why the route ended.
    pub end: RouteEnd,
    /// Every place where the lane-centre data switch records (a road, lane
    /// section, plan-view geometry, lane offset, width or border record
    /// starts), in route order. Consumers that fit curves to the samples
    /// use them to find curvature jumps, heading kinks and steps.
    pub joints: Vec<RouteJoint>,
}

/// A record boundary along a route: the lane centre is evaluated with one
/// set of records before it and another after it, and the two sides may
/// disagree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteJoint {
    /// Index of the first sample evaluated with the records after the
    /// joint. When the two sides meet (`gap` below 1e-6 m) they share this
    /// sample, which carries the values from before the joint (heading and
    /// curvature), so `heading_jump` and `curvature_after` say what changes
    /// there. Otherwise the sample before it ends the records before the
    /// joint, and the two are joined by a straight step of length `gap`.
    pub index: usize,
    /// Route s of the sample at `index`.
    pub s: f64,
    /// Distance between the lane centres on both sides, m.
    pub gap: f64,
    /// Heading after minus heading before (direction of travel), rad.
    pub heading_jump: f64,
    /// Curvature just before the joint (direction of travel), 1/m.
    pub curvature_before: f64,
    /// Curvature just after the joint, 1/m.
    pub curvature_after: f64,
}

impl RouteLine {
    /// Total length (s of the last sample).
    pub fn length(&self) -> f64 {
        self.samples.last().map_or(0.0, |p| p.s)
    }

    /// Smallest |radius| of the lane centre (infinite when straight).
    pub fn min_radius(&self) -> f64 {
        let kmax = self
            .samples
            .iter()
            .map(|p| p.curvature.abs())
            .fold(0.0, f64::max);
        if kmax > 0.0 {
            1.0 / kmax
        } else {
            f64::INFINITY
        }
    }

    /// Road ids of the legs, in order.
    pub fn road_ids(&self) -> Vec<&str> {
        self.legs.iter().map(|l| l.road_id.as_str()).collect()
    }

    /// Sample linearly interpolated at route arc length `s` (clamped to the
    /// route); road id, lane and road s are those of the sample before.
    pub fn sample_at(&self, s: f64) -> Option<RouteSample> {
        let first = self.samples.first()?;
        let i = self.samples.partition_point(|p| p.s <= s);
        if i == 0 {
            return Some(first.clone());
        }
        if i >= self.samples.len() {
            return self.samples.last().cloned();
        }
        let (a, b) = (&self.samples[i - 1], &self.samples[i]);
        let ds = b.s - a.s;
        let f = if ds > 0.0 { (s - a.s) / ds } else { 0.0 };
        let lerp = |x: f64, y: f64| x + f * (y - x);
        Some(RouteSample {
            s,
            x: lerp(a.x, b.x),
            y: lerp(a.y, b.y),
            heading: lerp(a.heading, b.heading),
            curvature: lerp(a.curvature, b.curvature),
            left_width: lerp(a.left_width, b.left_width),
            right_width: lerp(a.right_width, b.right_width),
            road_id: a.road_id.clone(),
            lane: a.lane,
            road_s: lerp(a.road_s, b.road_s),
        })
    }
}

/// Hard limit on the number of samples of a route.
const MAX_SAMPLES: usize = 5_000_000;

/// A lane traversed over one lane section.
#[derive(Debug, Clone, Copy)]
struct Piece {
    section: usize,
    lane: i32,
    s0: f64,
    s1: f64,
}

enum RoadEnd {
    Exit(i32),
    LaneEnds { lane: i32, s: f64 },
}

/// A way to continue after a road.
#[derive(Debug, Clone, PartialEq)]
struct Candidate {
    road: usize,
    lane: i32,
    forward: bool,
}

fn describe(net: &Network, c: &Candidate) -> String {
    format!("road '{}' lane {}", net.roads[c.road].id, c.lane)
}

fn entry_section(road: &Road, forward: bool) -> Option<usize> {
    if road.sections.is_empty() {
        None
    } else if forward {
        Some(0)
    } else {
        Some(road.sections.len() - 1)
    }
}

/// Lane that continues `lane` from section `sec` into the adjacent section
/// (`sec + 1` when forward, `sec - 1` otherwise).
fn next_section_lane(road: &Road, sec: usize, lane: i32, forward: bool) -> Option<i32> {
    let cur = road.sections.get(sec)?.lane(lane)?;
    let nsec = if forward {
        road.sections.get(sec + 1)?
    } else {
        road.sections.get(sec.checked_sub(1)?)?
    };
    let explicit = if forward {
        cur.successor
    } else {
        cur.predecessor
    };
    let cand = match explicit {
        Some(id) if id != 0 => Some(id),
        _ => {
            let back = nsec.left.iter().chain(nsec.right.iter()).find(|l| {
                let b = if forward { l.predecessor } else { l.successor };
                b == Some(lane)
            });
            match back {
                Some(l) => Some(l.id),
                // Same id, unless that lane says it continues another one.
                None => nsec
                    .lane(lane)
                    .filter(|l| {
                        let b = if forward { l.predecessor } else { l.successor };
                        b.is_none_or(|b| b == lane || b == 0)
                    })
                    .map(|l| l.id),
            }
        }
    }?;
    nsec.lane(cand)?;
    if road.drives_forward(cand) != Some(forward) {
        return None;
    }
    Some(cand)
}

/// Walks one road from `entry_s` in the lane's direction.
fn traverse(road: &Road, lane: i32, forward: bool, entry_s: f64) -> Result<(Vec<Piece>, RoadEnd)> {
    let mut sec = road
        .section_index_at(entry_s)
        .ok_or_else(|| Error::UnknownLane {
            road: road.id.clone(),
            lane,
            s: entry_s,
        })?;
    if !forward && entry_s >= road.length {
        sec = road.sections.len() - 1;
    }
    if road.sections[sec].lane(lane).is_none() {
        return Err(Error::UnknownLane {
            road: road.id.clone(),
            lane,
            s: entry_s,
        });
    }
    let mut pieces = Vec::new();
    let mut lane = lane;
    loop {
        let (a, b) = road.section_range(sec);
        let (s0, s1) = if forward {
            (entry_s.clamp(a, b), b)
        } else {
            (entry_s.clamp(a, b), a)
        };
        pieces.push(Piece {
            section: sec,
            lane,
            s0,
            s1,
        });
        let last = if forward {
            sec + 1 >= road.sections.len()
        } else {
            sec == 0
        };
        if last {
            return Ok((pieces, RoadEnd::Exit(lane)));
        }
        match next_section_lane(road, sec, lane, forward) {
            Some(l) => lane = l,
            None => {
                return Ok((
                    pieces,
                    RoadEnd::LaneEnds {
                        lane,
                        s: if forward { b } else { a },
                    },
                ))
            }
        }
        sec = if forward { sec + 1 } else { sec - 1 };
    }
}

/// Which end of `road` links to the road with id `other` (for a missing
/// contact point).
fn infer_contact(road: &Road, other: &str) -> ContactPoint {
    let links_to = |cp: ContactPoint| {
        road.link_at(cp)
            .is_some_and(|l| l.element_type == ElementType::Road && l.element_id == other)
    };
    if links_to(ContactPoint::Start) {
        ContactPoint::Start
    } else if links_to(ContactPoint::End) {
        ContactPoint::End
    } else {
        ContactPoint::Start
    }
}

/// All ways to continue after leaving road `ri` in lane `lane`.
fn candidates(net: &Network, ri: usize, lane: i32, forward: bool) -> Result<Vec<Candidate>> {
    let road = &net.roads[ri];
    let exit_end = if forward {
        ContactPoint::End
    } else {
        ContactPoint::Start
    };
    let Some(link) = road.link_at(exit_end) else {
        return Ok(Vec::new());
    };
    let lane_obj = entry_section(road, !forward)
        .and_then(|i| road.sections.get(i))
        .and_then(|s| s.lane(lane));
    let lane_link = lane_obj
        .and_then(|l| if forward { l.successor } else { l.predecessor })
        .filter(|&id| id != 0);
    let mut out: Vec<Candidate> = Vec::new();
    let mut push = |c: Candidate| {
        if !out.contains(&c) {
            out.push(c);
        }
    };
    // Checks that `lane2` exists at the entry end of road `r2` and is driven
    // in the entering direction.
    let valid = |r2: &Road, lane2: i32, enter_forward: bool| {
        entry_section(r2, enter_forward)
            .and_then(|i| r2.sections.get(i))
            .and_then(|s| s.lane(lane2))
            .is_some()
            && r2.drives_forward(lane2) == Some(enter_forward)
    };
    match link.element_type {
        ElementType::Road => {
            let Some(r2i) = net.road_idx(&link.element_id) else {
                return Ok(Vec::new());
            };
            let r2 = &net.roads[r2i];
            let cp = link
                .contact_point
                .unwrap_or_else(|| infer_contact(r2, &road.id));
            let enter_forward = cp == ContactPoint::Start;
            let mut lane2 = lane_link;
            if lane2.is_none() {
                // A lane of the next road that links back to ours.
                let back_links_us = r2.link_at(cp).is_some_and(|l| {
                    l.element_type == ElementType::Road && l.element_id == road.id
                });
                if back_links_us {
                    lane2 = entry_section(r2, enter_forward)
                        .and_then(|i| r2.sections.get(i))
                        .and_then(|s| {
                            s.left.iter().chain(s.right.iter()).find(|l| {
                                let b = if enter_forward {
                                    l.predecessor
                                } else {
                                    l.successor
                                };
                                b == Some(lane)
                            })
                        })
                        .map(|l| l.id);
                }
            }
            if let Some(l2) = lane2 {
                if valid(r2, l2, enter_forward) {
                    push(Candidate {
                        road: r2i,
                        lane: l2,
                        forward: enter_forward,
                    });
                }
            }
        }
        ElementType::Junction => {
            let Some(j) = net.junction(&link.element_id) else {
                return Err(Error::UnknownJunction {
                    road: road.id.clone(),
                    junction: link.element_id.clone(),
                });
            };
            for conn in j.connections.iter().filter(|c| c.incoming_road == road.id) {
                let Some(ci) = net.road_idx(&conn.connecting_road) else {
                    continue;
                };
                let c = &net.roads[ci];
                let cp = conn
                    .contact_point
                    .unwrap_or_else(|| infer_contact(c, &road.id));
                // The connecting road's link at that end must not point elsewhere.
                if let Some(l) = c.link_at(cp) {
                    if l.element_type == ElementType::Road {
                        if l.element_id != road.id {
                            continue;
                        }
                        if l.contact_point.is_some_and(|p| p != exit_end) {
                            continue;
                        }
                    }
                }
                let enter_forward = cp == ContactPoint::Start;
                for ll in conn.lane_links.iter().filter(|ll| ll.from == lane) {
                    if valid(c, ll.to, enter_forward) {
                        push(Candidate {
                            road: ci,
                            lane: ll.to,
                            forward: enter_forward,
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}

/// Builds the lane-centre line of a route.
///
/// Errors: unknown road / lane / junction, a lane that cannot be driven (the
/// centre lane), consecutive elements that do not connect, ambiguous
/// continuations in [`RouteSpec::Roads`], a lane ending inside a road before
/// an explicit route is complete, and bad options.
pub fn build_route(net: &Network, spec: &RouteSpec, opts: &RouteOptions) -> Result<RouteLine> {
    if !(opts.step.is_finite() && opts.step >= 1e-3) {
        return Err(Error::BadRoute(format!(
            "sample step {} must be a finite number >= 0.001 m",
            opts.step
        )));
    }
    if let Some(m) = opts.max_length {
        if m.is_nan() || m <= 0.0 {
            return Err(Error::BadRoute(format!("max_length {m} must be > 0")));
        }
    }
    let (start, explicit): (&LaneRef, Vec<(String, Option<i32>)>) = match spec {
        RouteSpec::Lanes(v) => {
            let Some(first) = v.first() else {
                return Err(Error::BadRoute("empty lane list".into()));
            };
            (
                first,
                v[1..]
                    .iter()
                    .map(|l| (l.road.clone(), Some(l.lane)))
                    .collect(),
            )
        }
        RouteSpec::Follow(start) => (start, Vec::new()),
        RouteSpec::Roads { start, roads } => {
            (start, roads.iter().map(|r| (r.clone(), None)).collect())
        }
    };
    let follow = matches!(spec, RouteSpec::Follow(_));

    let ri = net
        .road_idx(&start.road)
        .ok_or_else(|| Error::UnknownRoad {
            road: start.road.clone(),
        })?;
    let road = &net.roads[ri];
    let forward = road
        .drives_forward(start.lane)
        .ok_or_else(|| Error::NotDrivable {
            road: road.id.clone(),
            lane: 0,
            reason: "the centre lane has no width".into(),
        })?;
    let entry_s = match opts.start_s {
        Some(s) if s.is_finite() && (0.0..=road.length).contains(&s) => s,
        Some(s) => {
            return Err(Error::BadRoute(format!(
                "start_s {s} is outside road '{}' (length {:.3})",
                road.id, road.length
            )))
        }
        None => {
            if forward {
                0.0
            } else {
                road.length
            }
        }
    };

    let mut b = Builder {
        net,
        opts,
        samples: Vec::new(),
        legs: Vec::new(),
        max_joint_gap: 0.0,
        joints: Vec::new(),
        limit: opts.max_length.unwrap_or(f64::INFINITY),
    };
    let mut visited: HashSet<(usize, i32, bool)> = HashSet::new();
    let mut cur = Candidate {
        road: ri,
        lane: start.lane,
        forward,
    };
    let mut cur_entry = entry_s;
    let mut next_idx = 0usize;
    let end;
    loop {
        visited.insert((cur.road, cur.lane, cur.forward));
        let road = &net.roads[cur.road];
        let (pieces, road_end) = traverse(road, cur.lane, cur.forward, cur_entry)?;
        b.add_leg(cur.road, cur.forward, &pieces)?;
        if opts.max_length.is_some_and(|m| b.length() >= m) {
            end = RouteEnd::MaxLength;
            break;
        }
        let exit_lane = match road_end {
            RoadEnd::Exit(l) => l,
            RoadEnd::LaneEnds { lane, s } => {
                if next_idx < explicit.len() {
                    return Err(Error::LaneEnds {
                        road: road.id.clone(),
                        lane,
                        s,
                    });
                }
                end = RouteEnd::LaneEnds;
                break;
            }
        };
        if !follow && next_idx >= explicit.len() {
            end = RouteEnd::Complete;
            break;
        }
        let cands = candidates(net, cur.road, exit_lane, cur.forward)?;
        let next = if follow {
            match cands.len() {
                0 => {
                    end = RouteEnd::DeadEnd;
                    break;
                }
                1 => cands[0].clone(),
                _ => {
                    end = RouteEnd::Fork(cands.iter().map(|c| describe(net, c)).collect());
                    break;
                }
            }
        } else {
            let (want_road, want_lane) = &explicit[next_idx];
            next_idx += 1;
            let Some(wi) = net.road_idx(want_road) else {
                return Err(Error::UnknownRoad {
                    road: want_road.clone(),
                });
            };
            let matching: Vec<&Candidate> = cands
                .iter()
                .filter(|c| c.road == wi && want_lane.is_none_or(|l| l == c.lane))
                .collect();
            let to = match want_lane {
                Some(l) => format!("road '{want_road}' lane {l}"),
                None => format!("road '{want_road}'"),
            };
            match matching.len() {
                1 => matching[0].clone(),
                0 => {
                    let reason = if cands.is_empty() {
                        let end_name = if cur.forward {
                            "successor"
                        } else {
                            "predecessor"
                        };
                        match road.link_at(if cur.forward {
                            ContactPoint::End
                        } else {
                            ContactPoint::Start
                        }) {
                            None => format!("road '{}' has no {end_name}", road.id),
                            Some(l) => format!(
                                "no lane link from lane {exit_lane} via {} '{}'",
                                match l.element_type {
                                    ElementType::Road => "road",
                                    ElementType::Junction => "junction",
                                },
                                l.element_id
                            ),
                        }
                    } else {
                        format!(
                            "it continues only to {}",
                            cands
                                .iter()
                                .map(|c| describe(net, c))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    };
                    return Err(Error::NotConnected {
                        from_road: road.id.clone(),
                        from_lane: exit_lane,
                        to,
                        reason,
                    });
                }
                _ => {
                    return Err(Error::Ambiguous {
                        from_road: road.id.clone(),
                        from_lane: exit_lane,
                        options: matching
                            .iter()
                            .map(|c| describe(net, c))
                            .collect::<Vec<_>>()
                            .join(", "),
                    })
                }
            }
        };
        if follow && visited.contains(&(next.road, next.lane, next.forward)) {
            end = RouteEnd::LoopClosed;
            break;
        }
        if visited.len() > 1_000_000 {
            return Err(Error::BadRoute("route visits too many roads".into()));
        }
        let nroad = &net.roads[next.road];
        cur_entry = if next.forward { 0.0 } else { nroad.length };
        cur = next;
    }
    let mut line = RouteLine {
        samples: b.samples,
        legs: b.legs,
        edges: opts.edges,
        max_joint_gap: b.max_joint_gap,
        end,
        joints: b.joints,
    };
    if let Some(m) = opts.max_length {
        truncate(&mut line, m);
    }
    Ok(line)
}

fn truncate(line: &mut RouteLine, m: f64) {
    if line.length() <= m {
        return;
    }
    let Some(last) = line.sample_at(m) else {
        return;
    };
    let keep = line.samples.partition_point(|p| p.s < m);
    line.samples.truncate(keep);
    line.samples.push(last);
    // A joint at the new last sample has nothing after it any more.
    let n = line.samples.len();
    line.joints.retain(|j| j.index + 1 < n);
    line.legs
        .retain(|l| l.route_s_start < m || l.route_s_start == 0.0);
    if let Some(l) = line.legs.last_mut() {
        if l.route_s_end > m {
            l.route_s_end = m;
            if let Some(p) = line.samples.last() {
                l.s_to = p.road_s;
            }
        }
    }
}

struct Builder<'a> {
    net: &'a Network,
    opts: &'a RouteOptions,
    samples: Vec<RouteSample>,
    legs: Vec<RouteLeg>,
    max_joint_gap: f64,
    joints: Vec<RouteJoint>,
    /// Stop sampling once the route is this long.
    limit: f64,
}

/// Lane-centre lateral coordinate of a lane at s (in a given section).
fn center(road: &Road, section: usize, lane: i32, s: f64) -> Lateral {
    road.lane_lateral(section, lane, s)
        .map(|(a, b)| Lateral::mid(a, b))
        .unwrap_or_default()
}

impl Builder<'_> {
    fn length(&self) -> f64 {
        self.samples.last().map_or(0.0, |p| p.s)
    }

    fn add_leg(&mut self, ri: usize, forward: bool, pieces: &[Piece]) -> Result<()> {
        let road = &self.net.roads[ri];
        let route_s_start = self.length();
        let mut used = 0;
        for p in pieces {
            if self.length() >= self.limit {
                break;
            }
            self.add_piece(road, forward, p)?;
            used += 1;
        }
        let pieces = &pieces[..used.max(1).min(pieces.len())];
        let (Some(first), Some(last)) = (pieces.first(), pieces.last()) else {
            return Ok(());
        };
        let mut lanes: Vec<i32> = Vec::new();
        for p in pieces {
            if lanes.last() != Some(&p.lane) {
                lanes.push(p.lane);
            }
        }
        self.legs.push(RouteLeg {
            road_id: road.id.clone(),
            lanes,
            forward,
            s_from: first.s0,
            s_to: last.s1,
            route_s_start,
            route_s_end: self.length(),
        });
        Ok(())
    }

    fn speed(road: &Road, p: &Piece, s: f64) -> f64 {
        let r = road.reference(s);
        let c = center(road, p.section, p.lane, s);
        offset_curve_speed(r.curvature, c.t, c.dt)
    }

    fn arc(road: &Road, p: &Piece, a: f64, b: f64) -> f64 {
        gl_integrate(a.min(b), a.max(b), |s| Self::speed(road, p, s))
    }

    /// Samples one piece. The piece is cut at every s where curvature or a
    /// lane polynomial may change (geometry, lane offset, width and border
    /// record starts); each such interval is evaluated with its own records
    /// (at its upper end the limit from below is used), so discontinuities
    /// in the data show up between two samples at the same road s, which are
    /// merged when they coincide and joined by a straight step otherwise.
    fn add_piece(&mut self, road: &Road, forward: bool, p: &Piece) -> Result<()> {
        let (lo, hi) = (p.s0.min(p.s1), p.s0.max(p.s1));
        if hi - lo < 1e-9 {
            return Ok(());
        }
        let mut bps: Vec<f64> = vec![lo, hi];
        bps.extend(road.geometries.iter().map(|g| g.s));
        bps.extend(road.lane_offsets.iter().map(|r| r.start));
        if let Some(sec) = road.sections.get(p.section) {
            for l in sec.left.iter().chain(sec.right.iter()) {
                bps.extend(
                    l.widths
                        .iter()
                        .chain(l.borders.iter())
                        .map(|r| sec.s + r.start),
                );
            }
        }
        bps.retain(|&s| s >= lo && s <= hi);
        bps.sort_by(f64::total_cmp);
        let mut pts: Vec<f64> = Vec::with_capacity(bps.len());
        for s in bps {
            if pts.last().is_none_or(|&l| s - l > 1e-6) {
                pts.push(s);
            }
        }
        if let Some(l) = pts.last_mut() {
            *l = hi;
        }
        if !forward {
            pts.reverse();
        }
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            // `a` is the interval's upper end when going backwards.
            self.emit(road, forward, p, a, !forward, None)?;
            let mid = 0.5 * (a + b);
            let vmax = Self::speed(road, p, a)
                .max(Self::speed(road, p, mid))
                .max(Self::speed(road, p, b));
            let est = (b - a).abs() * vmax;
            let q = (est / self.opts.step).ceil();
            let n = if q.is_nan() {
                1
            } else {
                q.clamp(1.0, 1e7) as usize
            };
            if self.samples.len() + n > MAX_SAMPLES {
                return Err(Error::BadRoute(format!(
                    "route exceeds {MAX_SAMPLES} samples (road '{}')",
                    road.id
                )));
            }
            let mut prev = a;
            for i in 1..=n {
                let s = if i == n {
                    b
                } else {
                    a + (b - a) * i as f64 / n as f64
                };
                // The last point is the upper end when going forwards.
                let below = i == n && forward;
                self.refine(road, forward, p, prev, s, below, 0)?;
                prev = s;
                if self.length() >= self.limit {
                    return Ok(());
                }
            }
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn refine(
        &mut self,
        road: &Road,
        forward: bool,
        p: &Piece,
        a: f64,
        b: f64,
        below: bool,
        depth: u32,
    ) -> Result<()> {
        let len = Self::arc(road, p, a, b);
        if len > self.opts.step * (1.0 + 1e-9) && depth < 40 {
            let m = 0.5 * (a + b);
            self.refine(road, forward, p, a, m, false, depth + 1)?;
            return self.refine(road, forward, p, m, b, below, depth + 1);
        }
        if self.samples.len() >= MAX_SAMPLES {
            return Err(Error::BadRoute(format!(
                "route exceeds {MAX_SAMPLES} samples"
            )));
        }
        self.emit(road, forward, p, b, below, Some(len))
    }

    /// Appends the sample at road s `s` (`below`: evaluate records as the
    /// limit from below). `ds`: lane-centre arc length from the previous
    /// sample; `None` for the first sample of an interval, which is merged
    /// with the previous sample if they coincide and otherwise joined to it
    /// by a straight step.
    fn emit(
        &mut self,
        road: &Road,
        forward: bool,
        p: &Piece,
        s: f64,
        below: bool,
        ds: Option<f64>,
    ) -> Result<()> {
        let r = road.reference_side(s, below);
        let borders = road.lane_borders_side(p.section, s, below);
        let c = borders
            .as_ref()
            .and_then(|b| b.lane(p.lane))
            .map(|l| l.center())
            .unwrap_or_default();
        let k = offset_curve_curvature(r.curvature, r.dcurvature, c.t, c.dt, c.ddt);
        let a = 1.0 - r.curvature * c.t;
        let (sn, cs) = r.hdg.sin_cos();
        let x = r.x - c.t * sn;
        let y = r.y + c.t * cs;
        let mut heading = r.hdg + c.dt.atan2(a);
        let mut curvature = k;
        if !forward {
            heading += PI;
            curvature = -k;
        }
        let (tl, tr) = borders
            .as_ref()
            .map(|b| edges(b, p.lane, self.opts.edges))
            .unwrap_or((c.t, c.t));
        let (left_width, right_width) = if forward {
            ((tl - c.t).max(0.0), (c.t - tr).max(0.0))
        } else {
            ((c.t - tr).max(0.0), (tl - c.t).max(0.0))
        };
        let s_route = match (self.samples.last(), ds) {
            (None, _) => {
                heading = wrap(heading);
                0.0
            }
            (Some(prev), Some(ds)) => {
                heading = prev.heading + wrap(heading - prev.heading);
                prev.s + ds
            }
            (Some(prev), None) => {
                heading = prev.heading + wrap(heading - prev.heading);
                let gap = (x - prev.x).hypot(y - prev.y);
                let merged = gap < 1e-6;
                let index = self.samples.len() - usize::from(merged);
                self.joints.push(RouteJoint {
                    index,
                    s: if merged { prev.s } else { prev.s + gap },
                    gap: if merged { 0.0 } else { gap },
                    heading_jump: heading - prev.heading,
                    curvature_before: prev.curvature,
                    curvature_after: curvature,
                });
                if merged {
                    return Ok(());
                }
                self.max_joint_gap = self.max_joint_gap.max(gap);
                prev.s + gap
            }
        };
        self.samples.push(RouteSample {
            s: s_route,
            x,
            y,
            heading,
            curvature,
            left_width,
            right_width,
            road_id: road.id.clone(),
            lane: p.lane,
            road_s: s,
        });
        Ok(())
    }
}

/// Wraps an angle to (-pi, pi].
fn wrap(a: f64) -> f64 {
    if !a.is_finite() {
        return 0.0;
    }
    let mut r = a.rem_euclid(2.0 * PI);
    if r > PI {
        r -= 2.0 * PI;
    }
    r
}

/// t of the left and right edge of the drivable area around `lane`.
fn edges(b: &LaneBorders, lane: i32, mode: Edges) -> (f64, f64) {
    let Some(pos) = b.position(lane) else {
        return (0.0, 0.0);
    };
    let me = &b.lanes[pos];
    let include = |i: usize| -> bool {
        let l = &b.lanes[i];
        match mode {
            Edges::Lane => false,
            Edges::Carriageway => {
                l.id.signum() == lane.signum() && l.lane_type == LaneType::Driving
            }
            Edges::Road => l.lane_type.is_paved(),
        }
    };
    let (mut tl, mut tr) = (me.t_left(), me.t_right());
    let mut i = pos;
    while i > 0 && include(i - 1) {
        i -= 1;
        tl = tl.max(b.lanes[i].t_left());
        tr = tr.min(b.lanes[i].t_right());
    }
    let mut i = pos;
    while i + 1 < b.lanes.len() && include(i + 1) {
        i += 1;
        tl = tl.max(b.lanes[i].t_left());
        tr = tr.min(b.lanes[i].t_right());
    }
    (tl, tr)
}
