//! The road network data model produced by the parser.

use std::collections::HashMap;

use crate::geometry::{Cubic, Geometry};

/// Traffic rule of a road: which side vehicles drive on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TrafficRule {
    /// Right-hand traffic (the OpenDRIVE default): lanes with negative ids
    /// drive in +s direction.
    #[default]
    Rht,
    /// Left-hand traffic: lanes with positive ids drive in +s direction.
    Lht,
}

/// Contents of the `<header>` element.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Header {
    /// `revMajor` (1 when absent).
    pub rev_major: u32,
    /// `revMinor` (0 when absent).
    pub rev_minor: u32,
    /// `name` (empty when absent).
    pub name: String,
    /// `vendor` (empty when absent).
    pub vendor: String,
    /// Text of `<geoReference>` (trimmed), kept as written.
    pub geo_reference: Option<String>,
}

/// Kind of element a road link points to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementType {
    /// Another road.
    Road,
    /// A junction.
    Junction,
}

/// End of a road at which a link attaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactPoint {
    /// s = 0.
    Start,
    /// s = length.
    End,
}

/// A `<predecessor>` or `<successor>` of a road's `<link>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RoadLink {
    /// What the link points to.
    pub element_type: ElementType,
    /// Id of that road or junction.
    pub element_id: String,
    /// Contact point on the linked road (only meaningful for road links).
    pub contact_point: Option<ContactPoint>,
}

/// Lane type (`type` attribute of `<lane>`).
#[derive(Debug, Clone, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum LaneType {
    None,
    Driving,
    Stop,
    Shoulder,
    Biking,
    Sidewalk,
    Border,
    Restricted,
    Parking,
    Bidirectional,
    Median,
    Curb,
    Entry,
    Exit,
    OnRamp,
    OffRamp,
    ConnectingRamp,
    Bus,
    Taxi,
    Hov,
    Tram,
    Rail,
    RoadWorks,
    /// Any other value, kept as written.
    Other(String),
}

impl LaneType {
    /// Parses a lane type keyword (case-insensitive); unknown keywords give
    /// [`LaneType::Other`].
    pub fn parse(s: &str) -> LaneType {
        match s.trim().to_ascii_lowercase().as_str() {
            "none" => LaneType::None,
            "driving" => LaneType::Driving,
            "stop" => LaneType::Stop,
            "shoulder" => LaneType::Shoulder,
            "biking" => LaneType::Biking,
            "sidewalk" | "walking" => LaneType::Sidewalk,
            "border" => LaneType::Border,
            "restricted" => LaneType::Restricted,
            "parking" => LaneType::Parking,
            "bidirectional" => LaneType::Bidirectional,
            "median" => LaneType::Median,
            "curb" => LaneType::Curb,
            "entry" => LaneType::Entry,
            "exit" => LaneType::Exit,
            "onramp" => LaneType::OnRamp,
            "offramp" => LaneType::OffRamp,
            "connectingramp" => LaneType::ConnectingRamp,
            "bus" => LaneType::Bus,
            "taxi" => LaneType::Taxi,
            "hov" => LaneType::Hov,
            "tram" => LaneType::Tram,
            "rail" => LaneType::Rail,
            "roadworks" => LaneType::RoadWorks,
            _ => LaneType::Other(s.trim().to_string()),
        }
    }

    /// The keyword as written in OpenDRIVE.
    pub fn as_str(&self) -> &str {
        match self {
            LaneType::None => "none",
            LaneType::Driving => "driving",
            LaneType::Stop => "stop",
            LaneType::Shoulder => "shoulder",
            LaneType::Biking => "biking",
            LaneType::Sidewalk => "sidewalk",
            LaneType::Border => "border",
            LaneType::Restricted => "restricted",
            LaneType::Parking => "parking",
            LaneType::Bidirectional => "bidirectional",
            LaneType::Median => "median",
            LaneType::Curb => "curb",
            LaneType::Entry => "entry",
            LaneType::Exit => "exit",
            LaneType::OnRamp => "onRamp",
            LaneType::OffRamp => "offRamp",
            LaneType::ConnectingRamp => "connectingRamp",
            LaneType::Bus => "bus",
            LaneType::Taxi => "taxi",
            LaneType::Hov => "HOV",
            LaneType::Tram => "tram",
            LaneType::Rail => "rail",
            LaneType::RoadWorks => "roadWorks",
            LaneType::Other(s) => s,
        }
    }

    /// Lane types counted as paved road surface by [`crate::Edges::Road`]:
    /// `driving`, `shoulder`, `parking`, `biking`, `restricted`, `stop`,
    /// `bidirectional`, `entry`, `exit`, `onRamp`, `offRamp`,
    /// `connectingRamp`, `bus`, `taxi`, `HOV` and `roadWorks`. Not included:
    /// `sidewalk`, `border`, `curb`, `median`, `none`, `tram`, `rail` and
    /// unknown types.
    pub fn is_paved(&self) -> bool {
        matches!(
            self,
            LaneType::Driving
                | LaneType::Shoulder
                | LaneType::Parking
                | LaneType::Biking
                | LaneType::Restricted
                | LaneType::Stop
                | LaneType::Bidirectional
                | LaneType::Entry
                | LaneType::Exit
                | LaneType::OnRamp
                | LaneType::OffRamp
                | LaneType::ConnectingRamp
                | LaneType::Bus
                | LaneType::Taxi
                | LaneType::Hov
                | LaneType::RoadWorks
        )
    }
}

impl std::fmt::Display for LaneType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A `<width>`, `<border>` or `<laneOffset>` record: a cubic in `ds`
/// measured from `start` (for width/border relative to the lane section
/// start, for laneOffset an absolute road s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolyRecord {
    /// Start of the record (`sOffset` for width/border, `s` for laneOffset).
    pub start: f64,
    /// The cubic in ds = s - start.
    pub poly: Cubic,
}

/// One `<lane>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Lane {
    /// Lane id: positive on the left, negative on the right, 0 for the centre.
    pub id: i32,
    /// Lane type.
    pub lane_type: LaneType,
    /// Lane id in the previous lane section / predecessor road.
    pub predecessor: Option<i32>,
    /// Lane id in the next lane section / successor road.
    pub successor: Option<i32>,
    /// `<width>` records, sorted by start (relative to the section start).
    pub widths: Vec<PolyRecord>,
    /// `<border>` records, sorted by start; used only if there are no widths.
    pub borders: Vec<PolyRecord>,
}

/// One `<laneSection>`.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneSection {
    /// Start s of the section.
    pub s: f64,
    /// `singleSide` attribute (informative only).
    pub single_side: bool,
    /// Left lanes, sorted by id ascending (1, 2, ...), i.e. from the centre out.
    pub left: Vec<Lane>,
    /// The centre lane (id 0), if given. Its type is ignored.
    pub center: Option<Lane>,
    /// Right lanes, sorted by id descending (-1, -2, ...), i.e. from the centre out.
    pub right: Vec<Lane>,
}

impl LaneSection {
    /// The lane with this id (0 gives the centre lane).
    pub fn lane(&self, id: i32) -> Option<&Lane> {
        match id.cmp(&0) {
            std::cmp::Ordering::Greater => self.left.iter().find(|l| l.id == id),
            std::cmp::Ordering::Less => self.right.iter().find(|l| l.id == id),
            std::cmp::Ordering::Equal => self.center.as_ref(),
        }
    }

    /// Ids of all non-centre lanes, left (outermost first) to right.
    pub fn lane_ids(&self) -> Vec<i32> {
        self.left
            .iter()
            .rev()
            .chain(self.right.iter())
            .map(|l| l.id)
            .collect()
    }
}

/// One `<road>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    /// Road id.
    pub id: String,
    /// Road name (may be empty).
    pub name: String,
    /// Length of the reference line.
    pub length: f64,
    /// Id of the junction this road belongs to (`None` for `junction="-1"`).
    pub junction: Option<String>,
    /// Traffic rule (`rule` attribute, RHT when absent).
    pub rule: TrafficRule,
    /// Predecessor link (at s = 0).
    pub predecessor: Option<RoadLink>,
    /// Successor link (at s = length).
    pub successor: Option<RoadLink>,
    /// Plan-view geometries sorted by s.
    pub geometries: Vec<Geometry>,
    /// `<laneOffset>` records sorted by s.
    pub lane_offsets: Vec<PolyRecord>,
    /// Lane sections sorted by s.
    pub sections: Vec<LaneSection>,
}

impl Road {
    /// Whether a lane with this id is driven in the +s direction under the
    /// road's traffic rule; `None` for the centre lane 0.
    pub fn drives_forward(&self, lane: i32) -> Option<bool> {
        if lane == 0 {
            return None;
        }
        Some(match self.rule {
            TrafficRule::Rht => lane < 0,
            TrafficRule::Lht => lane > 0,
        })
    }

    /// The link at one end of the road.
    pub fn link_at(&self, end: ContactPoint) -> Option<&RoadLink> {
        match end {
            ContactPoint::Start => self.predecessor.as_ref(),
            ContactPoint::End => self.successor.as_ref(),
        }
    }
}

/// A `<laneLink>` of a junction connection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaneLink {
    /// Lane on the incoming road.
    pub from: i32,
    /// Lane on the connecting road.
    pub to: i32,
}

/// A junction `<connection>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    /// Connection id.
    pub id: String,
    /// The road leading into the junction.
    pub incoming_road: String,
    /// The road inside the junction (`connectingRoad`, or `linkedRoad` of
    /// direct junctions).
    pub connecting_road: String,
    /// End of the connecting road that touches the incoming road.
    pub contact_point: Option<ContactPoint>,
    /// Lane links from incoming to connecting road.
    pub lane_links: Vec<LaneLink>,
}

/// A `<junction>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Junction {
    /// Junction id.
    pub id: String,
    /// Junction name (may be empty).
    pub name: String,
    /// Its connections.
    pub connections: Vec<Connection>,
}

/// A parsed OpenDRIVE road network.
///
/// All positions are in a local frame: file coordinates minus
/// [`Network::origin`].
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// The header.
    pub header: Header,
    /// File coordinates of the local frame's origin (by default the start
    /// point of the first geometry in the file).
    pub origin: (f64, f64),
    /// The file's traffic rule: as parsed, the `rule` of the first road that
    /// states one, RHT otherwise ([`Network::new`] takes the first road's).
    /// Routes use each road's own [`Road::rule`].
    pub rule: TrafficRule,
    /// Roads in file order.
    pub roads: Vec<Road>,
    /// Junctions in file order.
    pub junctions: Vec<Junction>,
    pub(crate) road_index: HashMap<String, usize>,
    pub(crate) junction_index: HashMap<String, usize>,
}

impl Network {
    /// Builds a network from its parts (ids must be unique; later duplicates
    /// shadow earlier ones in look-ups).
    pub fn new(
        header: Header,
        origin: (f64, f64),
        roads: Vec<Road>,
        junctions: Vec<Junction>,
    ) -> Self {
        let rule = roads.first().map(|r| r.rule).unwrap_or(TrafficRule::Rht);
        let road_index = roads
            .iter()
            .enumerate()
            .map(|(i, r)| (r.id.clone(), i))
            .collect();
        let junction_index = junctions
            .iter()
            .enumerate()
            .map(|(i, j)| (j.id.clone(), i))
            .collect();
        Network {
            header,
            origin,
            rule,
            roads,
            junctions,
            road_index,
            junction_index,
        }
    }

    /// The road with this id.
    pub fn road(&self, id: &str) -> Option<&Road> {
        self.road_index.get(id).and_then(|&i| self.roads.get(i))
    }

    /// Index of the road with this id in [`Network::roads`].
    pub fn road_idx(&self, id: &str) -> Option<usize> {
        self.road_index.get(id).copied()
    }

    /// The junction with this id.
    pub fn junction(&self, id: &str) -> Option<&Junction> {
        self.junction_index
            .get(id)
            .and_then(|&i| self.junctions.get(i))
    }

    /// Converts a local point to file coordinates.
    pub fn to_file_coords(&self, x: f64, y: f64) -> (f64, f64) {
        (x + self.origin.0, y + self.origin.1)
    }

    /// Converts file coordinates to the local frame.
    pub fn to_local_coords(&self, x: f64, y: f64) -> (f64, f64) {
        (x - self.origin.0, y - self.origin.1)
    }
}
