//! Error type of the crate.

use thiserror::Error;

/// Where in the file an element was found: its tag, the path to it inside the top-level
/// element that holds it, that element (`lanelet 7`, `staticObstacle 43`) and the 1-based
/// line number.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// XML tag of the element, e.g. `x` or `rectangle`.
    pub element: String,
    /// Tags between the owner and the element, e.g. `leftBound/point` (empty when the element
    /// is the owner or a direct child of it).
    pub path: String,
    /// The top-level element holding it, with its id (`lanelet 7`); `None` for the root.
    pub owner: Option<String>,
    /// 1-based line number of the element's start tag.
    pub line: u32,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "<{}>", self.element)?;
        if !self.path.is_empty() {
            write!(f, " in {}", self.path)?;
        }
        if let Some(o) = &self.owner {
            write!(f, " of {o}")?;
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
    /// The document element is not `<commonRoad>`.
    #[error("root element is <{0}>, expected <commonRoad>")]
    NotCommonRoad(String),
    /// A required attribute is missing.
    #[error("{at}: missing required attribute '{attribute}'")]
    MissingAttribute {
        /// The element lacking the attribute.
        at: Box<Location>,
        /// Name of the attribute.
        attribute: String,
    },
    /// An attribute has a value that cannot be used.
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
    /// The text of a value element (`<x>`, `<length>`, `<exact>`) cannot be used.
    #[error("{at}: value '{value}' is invalid ({expected})")]
    InvalidValue {
        /// The element.
        at: Box<Location>,
        /// The text as written in the file.
        value: String,
        /// What was expected instead.
        expected: String,
    },
    /// Structural problem in the file (duplicate ids, bounds of different lengths, a
    /// reference to a lanelet that does not exist, ...).
    #[error("{at}: {message}")]
    Invalid {
        /// The element concerned.
        at: Box<Location>,
        /// Explanation.
        message: String,
    },
    /// A route names a lanelet that does not exist.
    #[error("route: lanelet {0} does not exist")]
    UnknownLanelet(i64),
    /// Two consecutive route lanelets are not connected.
    #[error(
        "route: lanelet {to} is not a successor of lanelet {from} (its successors: {successors})"
    )]
    NotConnected {
        /// The lanelet the route leaves.
        from: i64,
        /// The lanelet the route names next.
        to: i64,
        /// The successors of `from`, listed.
        successors: String,
    },
    /// The route specification itself is unusable (empty, a lanelet twice, ...).
    #[error("route: {0}")]
    BadRoute(String),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
