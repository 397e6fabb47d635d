//! Routes through lanelets: the lanelets in driving order, with their centre polylines, own
//! bounds and the outer bounds of the road around them.
//!
//! A route is given by lanelet ids. One id: start there and follow successors while there
//! is exactly one (it ends at a dead end, a fork, or when it would enter a lanelet already
//! driven). Several ids: each must be a successor of the one before.
//!
//! The road around a lanelet ([`RouteLeg::road_left`] / [`RouteLeg::road_right`]) reaches
//! over its adjacent lanelets of both directions, as far as adjacency goes: on the left
//! from the lanelet to its `adjacentLeft`, then to that one's neighbour on the far side, and
//! so on. A neighbour driven the opposite way has its bounds reversed: its *right* bound is
//! the far one, and its far neighbour is its `adjacentRight`.

use crate::error::{Error, Result};
use crate::map::{polyline_length, CommonRoad, Direction, Lanelet, Point, Side};

/// Why a route ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RouteEnd {
    /// All lanelets given were used.
    Complete,
    /// The last lanelet has no successor.
    DeadEnd,
    /// The last lanelet has several successors (listed).
    Fork(Vec<i64>),
    /// The only successor was already driven by this route.
    LoopClosed(i64),
}

impl std::fmt::Display for RouteEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RouteEnd::Complete => write!(f, "route complete"),
            RouteEnd::DeadEnd => write!(f, "dead end"),
            RouteEnd::Fork(v) => write!(f, "fork ({})", join(v)),
            RouteEnd::LoopClosed(id) => write!(f, "loop closed (lanelet {id} again)"),
        }
    }
}

/// One lanelet of a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteLeg {
    /// Lanelet id.
    pub lanelet: i64,
    /// Centre vertices (midpoints of the bounds' vertices).
    pub centre: Vec<Point>,
    /// Its own left bound.
    pub left: Vec<Point>,
    /// Its own right bound.
    pub right: Vec<Point>,
    /// The outermost bound on the left over adjacent lanelets of both directions, in the
    /// route's direction (its own left bound when it has no left neighbour).
    pub road_left: Vec<Point>,
    /// The same on the right.
    pub road_right: Vec<Point>,
    /// Lanelets crossed on the left to reach `road_left`, nearest first.
    pub left_neighbours: Vec<i64>,
    /// Lanelets crossed on the right.
    pub right_neighbours: Vec<i64>,
}

impl RouteLeg {
    /// The bounds for `edges`: own (`road = false`) or of the whole road, `(left, right)`.
    pub fn bounds(&self, road: bool) -> (&[Point], &[Point]) {
        if road {
            (&self.road_left, &self.road_right)
        } else {
            (&self.left, &self.right)
        }
    }
}

/// A route through lanelets.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The lanelets in driving order.
    pub legs: Vec<RouteLeg>,
    /// Why the route ended.
    pub end: RouteEnd,
    /// Largest distance between the end of a lanelet's centre and the start of the next
    /// one's, m (0 when they join exactly).
    pub max_joint_gap: f64,
}

impl Route {
    /// Lanelet ids in order.
    pub fn lanelets(&self) -> Vec<i64> {
        self.legs.iter().map(|l| l.lanelet).collect()
    }

    /// Length of the centre polyline, m (joint gaps included).
    pub fn length(&self) -> f64 {
        polyline_length(&self.centre())
    }

    /// The centre vertices of all legs in order; where a lanelet starts exactly at the end
    /// of the one before, the shared vertex appears once.
    pub fn centre(&self) -> Vec<Point> {
        self.vertices().into_iter().map(|(p, _)| p).collect()
    }

    /// The centre vertices with the index of the leg each comes from.
    pub fn vertices(&self) -> Vec<(Point, usize)> {
        let mut out: Vec<(Point, usize)> = Vec::new();
        for (k, leg) in self.legs.iter().enumerate() {
            for (j, p) in leg.centre.iter().enumerate() {
                if j == 0 && out.last().is_some_and(|(q, _)| q == p) {
                    continue;
                }
                out.push((*p, k));
            }
        }
        out
    }
}

/// Builds the route through the lanelets `ids` (see the module documentation).
pub fn build_route(map: &CommonRoad, ids: &[i64]) -> Result<Route> {
    let Some(&first) = ids.first() else {
        return Err(Error::BadRoute("no lanelets given".into()));
    };
    let get = |id: i64| map.lanelet(id).ok_or(Error::UnknownLanelet(id));
    let mut chain = vec![get(first)?];
    let end = if ids.len() == 1 {
        follow(map, &mut chain)
    } else {
        for w in ids.windows(2) {
            let from = get(w[0])?;
            let to = get(w[1])?;
            if !from.successors.contains(&w[1]) {
                return Err(Error::NotConnected {
                    from: w[0],
                    to: w[1],
                    successors: if from.successors.is_empty() {
                        "none".into()
                    } else {
                        join(&from.successors)
                    },
                });
            }
            if chain.iter().any(|l| l.id == to.id) {
                return Err(Error::BadRoute(format!(
                    "lanelet {} appears twice; a route drives each lanelet once",
                    to.id
                )));
            }
            chain.push(to);
        }
        RouteEnd::Complete
    };
    let legs: Vec<RouteLeg> = chain.iter().map(|l| leg(map, l)).collect();
    let max_joint_gap = legs
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (w[0].centre.last()?, w[1].centre.first()?);
            Some((a[0] - b[0]).hypot(a[1] - b[1]))
        })
        .fold(0.0, f64::max);
    Ok(Route {
        legs,
        end,
        max_joint_gap,
    })
}

/// Follows unique successors from the last lanelet of `chain`.
fn follow<'a>(map: &'a CommonRoad, chain: &mut Vec<&'a Lanelet>) -> RouteEnd {
    loop {
        let last = chain[chain.len() - 1];
        match last.successors.as_slice() {
            [] => return RouteEnd::DeadEnd,
            [next] => {
                if chain.iter().any(|l| l.id == *next) {
                    return RouteEnd::LoopClosed(*next);
                }
                match map.lanelet(*next) {
                    Some(l) => chain.push(l),
                    // parse_str checks every reference, so this is a map built by hand
                    None => return RouteEnd::DeadEnd,
                }
            }
            many => return RouteEnd::Fork(many.to_vec()),
        }
    }
}

fn leg(map: &CommonRoad, l: &Lanelet) -> RouteLeg {
    let (road_left, left_neighbours) = outer_bound(map, l, Side::Left);
    let (road_right, right_neighbours) = outer_bound(map, l, Side::Right);
    RouteLeg {
        lanelet: l.id,
        centre: l.centre(),
        left: l.left.clone(),
        right: l.right.clone(),
        road_left,
        road_right,
        left_neighbours,
        right_neighbours,
    }
}

/// The far bound of the last lanelet reached from `l` over adjacency on `side`, in `l`'s
/// direction, and the lanelets crossed.
fn outer_bound(map: &CommonRoad, l: &Lanelet, side: Side) -> (Vec<Point>, Vec<i64>) {
    let mut cur = l;
    // `cur`'s own side that faces away from `l`, and whether `cur` runs against `l`.
    let mut own_side = side;
    let mut reversed = false;
    let mut crossed = Vec::new();
    while let Some(adj) = cur.adjacent(own_side) {
        let Some(next) = map.lanelet(adj.lanelet) else {
            break;
        };
        if next.id == l.id || crossed.contains(&next.id) {
            break;
        }
        if adj.direction == Direction::Opposite {
            own_side = own_side.flip();
            reversed = !reversed;
        }
        crossed.push(next.id);
        cur = next;
    }
    let mut bound = cur.bound(own_side).to_vec();
    if reversed {
        bound.reverse();
    }
    (bound, crossed)
}

fn join(v: &[i64]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
