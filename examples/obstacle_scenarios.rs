//! Writes generated scenarios with binding obstacles (`tractrix::scenario::random::obstructed`)
//! as TOML files, for the exact-geometry peer comparison (benches/peer/obstacles.py):
//! `cargo run --release --example obstacle_scenarios -- DIR [COUNT] [FIRST_SEED]`.
//! Objectives j1 and j3 only (the peer's); one file per seed, `obstructed-SEED.toml`.

use tractrix::scenario::random::{obstructed, Options};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first() else {
        return Err("usage: obstacle_scenarios DIR [COUNT] [FIRST_SEED]".into());
    };
    let count: u64 = args.get(1).map_or(Ok(20), |a| a.parse())?;
    let first: u64 = args.get(2).map_or(Ok(0), |a| a.parse())?;
    let opts = Options {
        objectives: vec!["j1".into(), "j3".into()],
        ..Options::default()
    };
    std::fs::create_dir_all(dir)?;
    for seed in first..first + count {
        let Some(mut sc) = obstructed(seed, &opts) else {
            println!("seed {seed}: no scenario");
            continue;
        };
        sc.name = Some(format!("obstructed-{seed}"));
        let path = std::path::Path::new(dir).join(format!("obstructed-{seed}.toml"));
        std::fs::write(&path, sc.to_toml())?;
        println!(
            "{}: {} obstacles, objective {}",
            path.display(),
            sc.obstacles.len(),
            sc.planner.objective
        );
    }
    Ok(())
}
