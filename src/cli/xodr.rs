//! `tractrix xodr info | svg | route`: inspect OpenDRIVE files.

use super::write;
use anyhow::{anyhow, Context, Result};
use clap::Subcommand;
use std::io::Write;
use std::path::{Path, PathBuf};
use tractrix::road::fit::FitOptions;
use tractrix::road::source::opendrive::road_from_route;
use tractrix::scenario::{parse_edges, parse_route};
use tractrix_opendrive::{
    build_route, network_info, network_svg, parse_file, Network, RouteOptions,
};

#[derive(Subcommand, Clone, Debug)]
pub enum Action {
    /// Summarise a file: roads (length, lanes per section, links, minimum reference-line
    /// radius), junctions and their connections.
    Info {
        /// The .xodr file.
        file: PathBuf,
    },
    /// Draw the network (lanes, reference lines, road ids) as SVG.
    Svg {
        /// The .xodr file.
        file: PathBuf,
        /// Output file (default: FILE's name with .svg, in the working directory).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Build a route and print its roads, lanes, length, radii and how the planner's
    /// reference line was fitted to it.
    Route {
        /// The .xodr file.
        file: PathBuf,
        /// ROAD:LANE[,ROAD[:LANE]...]: a start to follow, or the roads / lanes to drive.
        #[arg(long)]
        route: String,
        /// Drivable area: lane, carriageway (default) or road.
        #[arg(long, default_value = "carriageway")]
        edges: String,
        /// Road s on the first road where the route starts, m.
        #[arg(long)]
        start_s: Option<f64>,
        /// Route length, m.
        #[arg(long)]
        length: Option<f64>,
    },
}

fn load(file: &Path) -> Result<Network> {
    parse_file(file).map_err(|e| anyhow!("{}: {e}", file.display()))
}

/// Prints to stdout; a closed pipe (`| head`) ends the output quietly.
fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(e).context("cannot write to stdout"),
    }
}

pub fn run(action: &Action) -> Result<()> {
    match action {
        Action::Info { file } => {
            let net = load(file)?;
            print(&network_info(&net).to_string())
        }
        Action::Svg { file, out } => {
            let net = load(file)?;
            let out = out.clone().unwrap_or_else(|| {
                let stem = file
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "network".into());
                PathBuf::from(format!("{stem}.svg"))
            });
            write(&out, &network_svg(&net))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        Action::Route {
            file,
            route,
            edges,
            start_s,
            length,
        } => {
            let net = load(file)?;
            let items: Vec<String> = route.split(',').map(|s| s.trim().to_string()).collect();
            let spec = parse_route(&items, "--route")?;
            let opts = RouteOptions {
                edges: parse_edges(edges, "--edges")?,
                start_s: *start_s,
                max_length: *length,
                ..RouteOptions::default()
            };
            let line =
                build_route(&net, &spec, &opts).map_err(|e| anyhow!("--route {route}: {e}"))?;
            let fit = road_from_route(&line, &FitOptions::default())?;
            let mut s = format!(
                "length {:.3} m, {} samples, lane-centre min radius {:.2} m, ends: {:?}, largest joint gap {:.2e} m\n",
                line.length(),
                line.samples.len(),
                line.min_radius(),
                line.end,
                line.max_joint_gap
            );
            for l in &line.legs {
                let (mut lmin, mut rmin) = (f64::INFINITY, f64::INFINITY);
                let mut kmax: f64 = 0.0;
                for p in line.samples.iter().filter(|p| {
                    p.road_id == l.road_id && p.s >= l.route_s_start && p.s <= l.route_s_end
                }) {
                    lmin = lmin.min(p.left_width);
                    rmin = rmin.min(p.right_width);
                    kmax = kmax.max(p.curvature.abs());
                }
                s.push_str(&format!(
                    "  road {:>6} lanes {:?} {} s {:7.2} -> {:7.2}  route s {:7.2} .. {:7.2}  min radius {}  min widths left {:.2} right {:.2} m\n",
                    l.road_id,
                    l.lanes,
                    if l.forward { "fwd" } else { "bwd" },
                    l.s_from,
                    l.s_to,
                    l.route_s_start,
                    l.route_s_end,
                    if kmax > 0.0 { format!("{:7.2} m", 1.0 / kmax) } else { "   straight".into() },
                    lmin,
                    rmin
                ));
            }
            s.push_str(&format!(
                "reference line: {} clothoid pieces, {} width stations, length {:.3} m; piece ends within {:.1e} m / {:.1e} rad of their samples; off the file's lane centre by at most {:.3} m\n",
                fit.pieces,
                fit.stations,
                fit.road.length(),
                fit.max_end_position_error,
                fit.max_end_heading_error,
                fit.max_offset
            ));
            for j in fit
                .smoothed
                .iter()
                .filter(|j| j.step.abs() >= 1e-4 || j.kink.abs() >= 1e-4)
            {
                s.push_str(&format!(
                    "  smoothed at s {:8.2}: step {:+.4} m, kink {:+.4} rad, over +-{:.2} m\n",
                    j.s, j.step, j.kink, j.half_length
                ));
            }
            let narrowed = [
                ("ramped", " (a step of the drivable area)", &fit.ramped),
                ("clipped", "", &fit.clipped),
            ];
            for (what, why, list) in narrowed {
                for c in list {
                    s.push_str(&format!(
                        "  {what} {} width{why} over s {:.2} .. {:.2} by up to {:.2} m\n",
                        c.side.name(),
                        c.s_start,
                        c.s_end,
                        c.max_cut
                    ));
                }
            }
            print(&s)
        }
    }
}
