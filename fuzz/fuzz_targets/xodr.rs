//! The OpenDRIVE reader and the route-to-road conversion on arbitrary bytes: no panic, no hang.
//! Whatever parses is summarised and drawn, and a route is followed from the first lane of
//! every road (up to 200 m) and turned into a planner road.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tractrix::road::fit::FitOptions;
use tractrix::road::source::opendrive::road_from_route;
use tractrix_opendrive::{build_route, network_info, network_svg, parse_str, LaneRef};
use tractrix_opendrive::{RouteOptions, RouteSpec};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(net) = parse_str(text) else {
        return;
    };
    let _ = network_info(&net);
    let _ = network_svg(&net);
    let opts = RouteOptions {
        max_length: Some(200.0),
        ..RouteOptions::default()
    };
    for road in net.roads.iter().take(4) {
        let Some(sec) = road.sections.first() else {
            continue;
        };
        let lanes = sec.right.iter().chain(sec.left.iter()).take(2);
        for lane in lanes {
            let spec = RouteSpec::Follow(LaneRef {
                road: road.id.clone(),
                lane: lane.id,
            });
            if let Ok(route) = build_route(&net, &spec, &opts) {
                let _ = road_from_route(&route, &FitOptions::default());
            }
        }
    }
});
