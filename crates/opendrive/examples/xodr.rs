//! Small inspection tool:
//!
//! ```text
//! cargo run -p tractrix-opendrive --example xodr -- info FILE
//! cargo run -p tractrix-opendrive --example xodr -- svg FILE OUT.svg
//! cargo run -p tractrix-opendrive --example xodr -- route FILE ROAD LANE [ROAD ...]
//! ```
use tractrix_opendrive::{
    build_route, network_info, network_svg, parse_file, LaneRef, RouteOptions, RouteSpec,
};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: xodr info FILE | svg FILE OUT | route FILE ROAD LANE [ROAD ...]";
    let (Some(cmd), Some(file)) = (args.first(), args.get(1)) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    let net = match parse_file(file) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    match cmd.as_str() {
        "info" => print!("{}", network_info(&net)),
        "svg" => {
            let out = args.get(2).expect("output file");
            std::fs::write(out, network_svg(&net)).expect("write svg");
        }
        "route" => {
            let road = args.get(2).expect("road id").clone();
            let lane: i32 = args.get(3).and_then(|l| l.parse().ok()).expect("lane id");
            let rest: Vec<String> = args[4..].to_vec();
            let spec = if rest.is_empty() {
                RouteSpec::Follow(LaneRef::new(road, lane))
            } else {
                RouteSpec::Roads {
                    start: LaneRef::new(road, lane),
                    roads: rest,
                }
            };
            match build_route(&net, &spec, &RouteOptions::default()) {
                Ok(r) => {
                    println!(
                        "length {:.3} m, min radius {:.3} m, {} samples, end {:?}, joint gap {:.2e}",
                        r.length(),
                        r.min_radius(),
                        r.samples.len(),
                        r.end,
                        r.max_joint_gap
                    );
                    for l in &r.legs {
                        println!(
                            "  road {} lanes {:?} {} s {:.2}->{:.2} route {:.2}..{:.2}",
                            l.road_id,
                            l.lanes,
                            if l.forward { "fwd" } else { "bwd" },
                            l.s_from,
                            l.s_to,
                            l.route_s_start,
                            l.route_s_end
                        );
                    }
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    std::process::exit(1);
                }
            }
        }
        _ => {
            eprintln!("{usage}");
            std::process::exit(2);
        }
    }
}
