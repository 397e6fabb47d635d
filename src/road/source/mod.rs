//! Road sources: each turns its input into the planner's [`super::Road`]. A scenario's line
//! and arc pieces ([`segments`]), an OpenDRIVE lane route ([`opendrive`]) and a CommonRoad
//! lanelet route ([`commonroad`]); the two map sources share the clothoid fit of
//! [`super::fit`]. Nothing downstream of `Road` knows which one made it.

pub mod commonroad;
pub mod opendrive;
pub mod segments;
