//! OpenDRIVE routes as planner roads: a [`RouteLine`] (lane-centre samples every <= 0.25 m
//! from the `tractrix-opendrive` reader, with the record boundaries it crossed) is handed to
//! the clothoid fit of [`crate::road::fit`], which every map source shares.

use super::super::fit::{fit_road, CentreJoint, CentreLine, CentreSample, FitOptions, FittedRoad};
use crate::error::Result;
use tractrix_opendrive::RouteLine;

/// Builds a planner road from a route's lane-centre samples ([`fit_road`]). Errors when the
/// route has fewer than two distinct samples or non-finite values.
pub fn road_from_route(route: &RouteLine, opts: &FitOptions) -> Result<FittedRoad> {
    fit_road(&centre_line(route), opts)
}

/// The route's samples and record boundaries as the fit takes them.
pub fn centre_line(route: &RouteLine) -> CentreLine {
    CentreLine {
        samples: route
            .samples
            .iter()
            .map(|p| CentreSample {
                s: p.s,
                x: p.x,
                y: p.y,
                heading: p.heading,
                curvature: p.curvature,
                left_width: p.left_width,
                right_width: p.right_width,
            })
            .collect(),
        joints: route
            .joints
            .iter()
            .map(|j| CentreJoint {
                index: j.index,
                gap: j.gap,
                heading_jump: j.heading_jump,
            })
            .collect(),
    }
}
