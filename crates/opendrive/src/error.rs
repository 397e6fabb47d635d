//! Error type of the crate.

use thiserror::Error;

/// Where in the input file an element was found: its tag, the enclosing road
/// (when there is one) and the 1-based line number.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// XML tag of the element, e.g. `geometry` or `width`.
    pub element: String,
    /// Id of the enclosing `<road>`, if the element is inside one (or is one).
    pub road: Option<String>,
    /// 1-based line number of the element's start tag.
    pub line: u32,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "<{}>", self.element)?;
        if let Some(r) = &self.road {
            write!(f, " of road '{r}'")?;
        }
        write!(f, " (line {})", self.line)
    }
}

/// All errors reported by this crate.
#[derive(Debug, Error)]
pub enum Error {
    /// The file could not be read.
    #[error("cannot read '{path}': {source}")]
    Io {
        /// Path that was opened.
        path: String,
        /// Underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The input is not well-formed XML (e.g. truncated).
    #[error("malformed XML: {0}")]
    Xml(String),
    /// The document element is not `<OpenDRIVE>`.
    #[error("root element is <{0}>, expected <OpenDRIVE>")]
    NotOpenDrive(String),
    /// A required attribute is missing.
    #[error("{at}: missing required attribute '{attribute}'")]
    MissingAttribute {
        /// The element lacking the attribute.
        at: Box<Location>,
        /// Name of the attribute.
        attribute: String,
    },
    /// An attribute has a value that cannot be used (not a finite number,
    /// unknown keyword, negative length, ...).
    #[error("{at}: attribute '{attribute}' has invalid value '{value}' ({expected})")]
    InvalidAttribute {
        /// The element carrying the attribute.
        at: Box<Location>,
        /// Name of the attribute.
        attribute: String,
        /// The offending value as written in the file.
        value: String,
        /// What was expected instead.
        expected: String,
    },
    /// A required child element is missing.
    #[error("{at}: missing required child element <{child}>")]
    MissingElement {
        /// The parent element.
        at: Box<Location>,
        /// Tag of the missing child.
        child: String,
    },
    /// A `<geometry>` holds no known geometry kind.
    #[error(
        "{at}: unknown geometry kind <{kind}> (expected line, arc, spiral, poly3 or paramPoly3)"
    )]
    UnknownGeometry {
        /// The `<geometry>` element.
        at: Box<Location>,
        /// Tag of the child found (empty if there is none).
        kind: String,
    },
    /// Structural problem in the file (duplicate ids, lane on the wrong side, ...).
    #[error("{at}: {message}")]
    Invalid {
        /// The element concerned.
        at: Box<Location>,
        /// Explanation.
        message: String,
    },
    /// A route names a road that does not exist.
    #[error("route: road '{road}' does not exist")]
    UnknownRoad {
        /// The road id.
        road: String,
    },
    /// A road link names a junction that does not exist.
    #[error("route: road '{road}' links to junction '{junction}', which does not exist")]
    UnknownJunction {
        /// The road with the link.
        road: String,
        /// The missing junction id.
        junction: String,
    },
    /// A route names a lane that does not exist on that road (at that s).
    #[error("route: road '{road}' has no lane {lane} at s = {s:.3}")]
    UnknownLane {
        /// The road id.
        road: String,
        /// The lane id.
        lane: i32,
        /// Road s where the lane was looked for.
        s: f64,
    },
    /// A lane cannot be driven in the direction the route needs (e.g. the
    /// centre lane, or a lane of the opposite direction).
    #[error("route: lane {lane} of road '{road}' cannot be driven: {reason}")]
    NotDrivable {
        /// The road id.
        road: String,
        /// The lane id.
        lane: i32,
        /// Explanation.
        reason: String,
    },
    /// Two consecutive route elements are not connected.
    #[error("route: road '{from_road}' lane {from_lane} does not connect to {to}: {reason}")]
    NotConnected {
        /// Road the route leaves.
        from_road: String,
        /// Lane the route leaves.
        from_lane: i32,
        /// Description of the wanted next element (road and maybe lane).
        to: String,
        /// What was found instead.
        reason: String,
    },
    /// More than one way continues and the route does not say which one.
    #[error("route: road '{from_road}' lane {from_lane} continues ambiguously to {options}")]
    Ambiguous {
        /// Road the route leaves.
        from_road: String,
        /// Lane the route leaves.
        from_lane: i32,
        /// The possible continuations.
        options: String,
    },
    /// A lane ends inside a road (no successor lane in the next lane section).
    #[error("route: lane {lane} of road '{road}' ends at s = {s:.3} (no lane link into the next lane section)")]
    LaneEnds {
        /// The road id.
        road: String,
        /// The lane id.
        lane: i32,
        /// Road s of the section boundary.
        s: f64,
    },
    /// The route specification itself is unusable (empty, bad step, ...).
    #[error("route: {0}")]
    BadRoute(String),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
