//! Reading a CommonRoad XML file (version 2020a) with roxmltree.

use std::collections::HashMap;
use std::path::Path;

use roxmltree::{Document, Node};

use crate::error::{Error, Location, Result};
use crate::map::{
    Adjacent, CommonRoad, Direction, DynamicObstacle, InitialState, Lanelet, PlanningProblem,
    Point, Pose, StaticObstacle,
};
use crate::shape::Shape;

/// The CommonRoad XML versions read.
pub const VERSIONS: &[&str] = &["2020a"];

/// Reads and parses a file.
pub fn parse_file(path: impl AsRef<Path>) -> Result<CommonRoad> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        source: e,
    })?;
    parse_str(&text)
}

/// Parses CommonRoad XML text.
pub fn parse_str(text: &str) -> Result<CommonRoad> {
    let doc = Document::parse(text).map_err(|e| Error::Xml(e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "commonRoad" {
        return Err(Error::NotCommonRoad(root.tag_name().name().to_string()));
    }
    let rd = Reader { doc: &doc };
    let version = rd.attr(root, "commonRoadVersion")?;
    if !VERSIONS.contains(&version) {
        return Err(Error::InvalidAttribute {
            at: rd.loc(root),
            attribute: "commonRoadVersion".into(),
            value: version.into(),
            expected: format!("a version this reader knows: {}", VERSIONS.join(", ")),
        });
    }
    let mut map = CommonRoad {
        version: version.to_string(),
        benchmark_id: root.attribute("benchmarkID").unwrap_or("").to_string(),
        lanelets: Vec::new(),
        static_obstacles: Vec::new(),
        dynamic_obstacles: Vec::new(),
        planning_problems: Vec::new(),
        lanelet_index: HashMap::new(),
    };
    // CommonRoad ids are unique over all elements of a scenario.
    let mut ids: HashMap<i64, String> = HashMap::new();
    let mut refs: Vec<(i64, Box<Location>)> = Vec::new();
    for node in root.children().filter(Node::is_element) {
        let tag = node.tag_name().name();
        if !matches!(
            tag,
            "lanelet" | "staticObstacle" | "dynamicObstacle" | "planningProblem"
        ) {
            continue;
        }
        let id = rd.id(node, "id")?;
        let here = format!("{tag} {id} (line {})", rd.line(node));
        if let Some(first) = ids.insert(id, here) {
            return Err(Error::Invalid {
                at: rd.loc(node),
                message: format!("id {id} is already used by {first}"),
            });
        }
        match tag {
            "lanelet" => {
                let l = rd.lanelet(node, id, &mut refs)?;
                map.lanelet_index.insert(id, map.lanelets.len());
                map.lanelets.push(l);
            }
            "staticObstacle" => map.static_obstacles.push(rd.static_obstacle(node, id)?),
            "dynamicObstacle" => map.dynamic_obstacles.push(rd.dynamic_obstacle(node, id)?),
            _ => map.planning_problems.push(rd.planning_problem(node, id)?),
        }
    }
    for (id, at) in refs {
        if !map.lanelet_index.contains_key(&id) {
            return Err(Error::Invalid {
                at,
                message: format!("refers to lanelet {id}, which does not exist"),
            });
        }
    }
    Ok(map)
}

struct Reader<'a, 'i> {
    doc: &'a Document<'i>,
}

impl<'a, 'i> Reader<'a, 'i> {
    fn line(&self, node: Node) -> u32 {
        self.doc.text_pos_at(node.range().start).row
    }

    /// Where `node` is: its tag, the tags between it and the top-level element holding it,
    /// and that element with its id.
    fn loc(&self, node: Node) -> Box<Location> {
        // Ancestors below the root, nearest first; the last is the top-level element.
        let mut chain = Vec::new();
        let mut top = node;
        while let Some(p) = top.parent_element() {
            if p.parent_element().is_none() {
                break;
            }
            chain.push(p);
            top = p;
        }
        let owner = top.parent_element().map(|_| {
            let tag = top.tag_name().name();
            match top.attribute("id") {
                Some(id) => format!("{tag} {id}"),
                None => tag.to_string(),
            }
        });
        chain.pop();
        let path: Vec<&str> = chain.iter().rev().map(|n| n.tag_name().name()).collect();
        Box::new(Location {
            element: node.tag_name().name().to_string(),
            path: path.join("/"),
            owner,
            line: self.line(node),
        })
    }

    fn attr(&self, node: Node<'a, 'i>, name: &str) -> Result<&'a str> {
        node.attribute(name).ok_or_else(|| Error::MissingAttribute {
            at: self.loc(node),
            attribute: name.into(),
        })
    }

    fn id(&self, node: Node, name: &str) -> Result<i64> {
        let v = self.attr(node, name)?;
        v.trim().parse().map_err(|_| Error::InvalidAttribute {
            at: self.loc(node),
            attribute: name.into(),
            value: v.into(),
            expected: "an integer id".into(),
        })
    }

    fn child(&self, node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == tag)
    }

    fn children<'n>(
        &self,
        node: Node<'a, 'i>,
        tag: &'n str,
    ) -> impl Iterator<Item = Node<'a, 'i>> + 'n
    where
        'a: 'n,
        'i: 'n,
    {
        node.children()
            .filter(move |c| c.is_element() && c.tag_name().name() == tag)
    }

    fn required(&self, node: Node<'a, 'i>, tag: &str) -> Result<Node<'a, 'i>> {
        self.child(node, tag).ok_or_else(|| Error::MissingElement {
            at: self.loc(node),
            child: tag.into(),
        })
    }

    /// The finite number in the text of `node`.
    fn number(&self, node: Node) -> Result<f64> {
        let text = node.text().unwrap_or("").trim();
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(Error::InvalidValue {
                at: self.loc(node),
                value: text.into(),
                expected: "a finite number".into(),
            }),
        }
    }

    fn child_number(&self, node: Node<'a, 'i>, tag: &str) -> Result<f64> {
        self.number(self.required(node, tag)?)
    }

    fn positive(&self, node: Node<'a, 'i>, tag: &str) -> Result<f64> {
        let c = self.required(node, tag)?;
        let v = self.number(c)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(Error::InvalidValue {
                at: self.loc(c),
                value: c.text().unwrap_or("").trim().into(),
                expected: "a positive length".into(),
            })
        }
    }

    fn point(&self, node: Node<'a, 'i>) -> Result<Point> {
        Ok([self.child_number(node, "x")?, self.child_number(node, "y")?])
    }

    /// An `<exact>` value (an interval is not a value the planner can use).
    fn exact(&self, node: Node<'a, 'i>) -> Result<f64> {
        match self.child(node, "exact") {
            Some(e) => self.number(e),
            None if self.child(node, "intervalStart").is_some() => Err(Error::Invalid {
                at: self.loc(node),
                message: "is an interval; an exact value (<exact>) is needed".into(),
            }),
            None => Err(Error::MissingElement {
                at: self.loc(node),
                child: "exact".into(),
            }),
        }
    }

    fn polyline(&self, node: Node<'a, 'i>) -> Result<Vec<Point>> {
        self.children(node, "point")
            .map(|p| self.point(p))
            .collect()
    }

    fn lanelet(
        &self,
        node: Node<'a, 'i>,
        id: i64,
        refs: &mut Vec<(i64, Box<Location>)>,
    ) -> Result<Lanelet> {
        let lb = self.required(node, "leftBound")?;
        let rb = self.required(node, "rightBound")?;
        let left = self.polyline(lb)?;
        let right = self.polyline(rb)?;
        for (b, pts) in [(lb, &left), (rb, &right)] {
            if pts.len() < 2 {
                return Err(Error::Invalid {
                    at: self.loc(b),
                    message: format!("needs at least 2 <point>s, has {}", pts.len()),
                });
            }
        }
        if left.len() != right.len() {
            return Err(Error::Invalid {
                at: self.loc(rb),
                message: format!(
                    "has {} points but <leftBound> has {}: the bounds' vertices must pair up",
                    right.len(),
                    left.len()
                ),
            });
        }
        let mut links = |tag: &str| -> Result<Vec<i64>> {
            self.children(node, tag)
                .map(|c| {
                    let r = self.id(c, "ref")?;
                    refs.push((r, self.loc(c)));
                    Ok(r)
                })
                .collect()
        };
        let predecessors = links("predecessor")?;
        let successors = links("successor")?;
        let mut adjacent = |tag: &str| -> Result<Option<Adjacent>> {
            let Some(c) = self.child(node, tag) else {
                return Ok(None);
            };
            let r = self.id(c, "ref")?;
            refs.push((r, self.loc(c)));
            let dir = self.attr(c, "drivingDir")?;
            let direction = match dir {
                "same" => Direction::Same,
                "opposite" => Direction::Opposite,
                other => {
                    return Err(Error::InvalidAttribute {
                        at: self.loc(c),
                        attribute: "drivingDir".into(),
                        value: other.into(),
                        expected: "same or opposite".into(),
                    })
                }
            };
            if r == id {
                return Err(Error::Invalid {
                    at: self.loc(c),
                    message: "a lanelet cannot be adjacent to itself".into(),
                });
            }
            Ok(Some(Adjacent {
                lanelet: r,
                direction,
            }))
        };
        let adjacent_left = adjacent("adjacentLeft")?;
        let adjacent_right = adjacent("adjacentRight")?;
        let types = self
            .children(node, "laneletType")
            .map(|c| c.text().unwrap_or("").trim().to_string())
            .collect();
        Ok(Lanelet {
            id,
            left,
            right,
            predecessors,
            successors,
            adjacent_left,
            adjacent_right,
            types,
            line: self.line(node),
        })
    }

    /// A `<shape>`: one rectangle, circle or polygon, or several (a group).
    fn shape(&self, node: Node<'a, 'i>) -> Result<Shape> {
        let mut shapes = Vec::new();
        for c in node.children().filter(Node::is_element) {
            shapes.push(match c.tag_name().name() {
                "rectangle" => Shape::Rectangle {
                    length: self.positive(c, "length")?,
                    width: self.positive(c, "width")?,
                    center: self.optional_point(c, "center")?,
                    orientation: self.optional_number(c, "orientation")?,
                },
                "circle" => Shape::Circle {
                    radius: self.positive(c, "radius")?,
                    center: self.optional_point(c, "center")?,
                },
                "polygon" => {
                    let v = self.polyline(c)?;
                    if v.len() < 3 {
                        return Err(Error::Invalid {
                            at: self.loc(c),
                            message: format!("needs at least 3 <point>s, has {}", v.len()),
                        });
                    }
                    Shape::Polygon(v)
                }
                other => {
                    return Err(Error::Invalid {
                        at: self.loc(c),
                        message: format!(
                            "unknown shape <{other}> (expected rectangle, circle or polygon)"
                        ),
                    })
                }
            });
        }
        match shapes.len() {
            0 => Err(Error::MissingElement {
                at: self.loc(node),
                child: "rectangle".into(),
            }),
            1 => Ok(shapes.remove(0)),
            _ => Ok(Shape::Group(shapes)),
        }
    }

    fn optional_point(&self, node: Node<'a, 'i>, tag: &str) -> Result<Point> {
        self.child(node, tag)
            .map_or(Ok([0.0, 0.0]), |c| self.point(c))
    }

    fn optional_number(&self, node: Node<'a, 'i>, tag: &str) -> Result<f64> {
        self.child(node, tag).map_or(Ok(0.0), |c| self.number(c))
    }

    /// Position (an exact `<point>`) and orientation (`<exact>`) of an `<initialState>`.
    fn pose(&self, state: Node<'a, 'i>) -> Result<Pose> {
        let pos = self.required(state, "position")?;
        let Some(point) = self.child(pos, "point") else {
            return Err(Error::Invalid {
                at: self.loc(pos),
                message: "is not an exact <point> (uncertain positions are not supported)".into(),
            });
        };
        Ok(Pose {
            position: self.point(point)?,
            orientation: self.exact(self.required(state, "orientation")?)?,
        })
    }

    fn obstacle_type(&self, node: Node<'a, 'i>) -> Result<String> {
        Ok(self
            .required(node, "type")?
            .text()
            .unwrap_or("")
            .trim()
            .to_string())
    }

    fn static_obstacle(&self, node: Node<'a, 'i>, id: i64) -> Result<StaticObstacle> {
        Ok(StaticObstacle {
            id,
            kind: self.obstacle_type(node)?,
            shape: self.shape(self.required(node, "shape")?)?,
            initial: self.pose(self.required(node, "initialState")?)?,
        })
    }

    /// Only what is listed: the planner ignores dynamic obstacles, so their shapes and
    /// trajectories are not read.
    fn dynamic_obstacle(&self, node: Node<'a, 'i>, id: i64) -> Result<DynamicObstacle> {
        let position = self
            .child(node, "initialState")
            .and_then(|s| self.child(s, "position"))
            .and_then(|p| self.child(p, "point"))
            .map(|p| self.point(p))
            .transpose()?;
        Ok(DynamicObstacle {
            id,
            kind: self.obstacle_type(node)?,
            position,
        })
    }

    fn planning_problem(&self, node: Node<'a, 'i>, id: i64) -> Result<PlanningProblem> {
        let state = self.required(node, "initialState")?;
        let optional = |tag: &str| -> Result<Option<f64>> {
            self.child(state, tag).map(|c| self.exact(c)).transpose()
        };
        Ok(PlanningProblem {
            id,
            initial: InitialState {
                pose: self.pose(state)?,
                velocity: optional("velocity")?,
                time: optional("time")?,
            },
            goals: self.children(node, "goalState").count(),
        })
    }
}
