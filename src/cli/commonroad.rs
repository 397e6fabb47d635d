//! `tractrix commonroad info | svg | route`: inspect CommonRoad files.

use super::{write, ScenarioArgs};
use anyhow::{anyhow, Context, Result};
use clap::Subcommand;
use std::io::Write;
use std::path::{Path, PathBuf};
use tractrix_commonroad::{parse_file, scenario_info, scenario_svg, CommonRoad};

#[derive(Subcommand, Clone, Debug)]
pub enum Action {
    /// Summarise a file: lanelets (length, vertices, widths, minimum centre-line radius,
    /// predecessors, successors, neighbours), static and dynamic obstacles, planning
    /// problems.
    Info {
        /// The CommonRoad .xml file.
        file: PathBuf,
    },
    /// Draw the lanelets (with ids), obstacles and initial states as SVG.
    Svg {
        /// The CommonRoad .xml file.
        file: PathBuf,
        /// Output file (default: FILE's name with .svg, in the working directory).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Build a route and print its lanelets, how the reference line was fitted to it and
    /// which obstacles are on it.
    Route {
        /// The CommonRoad .xml file.
        file: PathBuf,
        /// Lanelet ids, comma-separated: successive lanelets, or one to follow.
        #[arg(long)]
        lanelets: String,
        /// Drivable area: lane (default) or road.
        #[arg(long)]
        edges: Option<String>,
        /// The file's static obstacles: static (default) or none.
        #[arg(long)]
        obstacles: Option<String>,
    },
}

fn load(file: &Path) -> Result<CommonRoad> {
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
        Action::Info { file } => print(&scenario_info(&load(file)?).to_string()),
        Action::Svg { file, out } => {
            let map = load(file)?;
            let stem = file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into());
            let out = out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("{stem}.svg")));
            write(&out, &scenario_svg(&map, &stem))?;
            println!("wrote {}", out.display());
            Ok(())
        }
        Action::Route {
            file,
            lanelets,
            edges,
            obstacles,
        } => {
            let args = ScenarioArgs {
                commonroad: Some(file.clone()),
                lanelets: Some(lanelets.clone()),
                edges: edges.clone(),
                obstacles: obstacles.clone(),
                ..Default::default()
            };
            let (_, sc) = args.load()?;
            let c = sc.commonroad_road()?;
            let mut text = String::new();
            for line in c.notes() {
                text.push_str(&line);
                text.push('\n');
            }
            for leg in &c.route.legs {
                text.push_str(&format!(
                    "  lanelet {:>6}: {} centre vertices, neighbours left [{}] right [{}]\n",
                    leg.lanelet,
                    leg.centre.len(),
                    ids(&leg.left_neighbours),
                    ids(&leg.right_neighbours)
                ));
            }
            print(&text)
        }
    }
}

fn ids(v: &[i64]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
