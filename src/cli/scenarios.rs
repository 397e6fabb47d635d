//! `tractrix scenarios list | export DIR`.

use super::write;
use anyhow::Result;
use clap::Subcommand;
use std::path::PathBuf;
use tractrix::scenario::{builtin, BUILTINS};

#[derive(Subcommand, Clone, Debug)]
pub enum Action {
    /// Print the built-in scenarios.
    List,
    /// Write every built-in scenario as DIR/NAME.toml.
    Export {
        /// Target directory.
        dir: PathBuf,
    },
}

pub fn run(action: &Action) -> Result<()> {
    match action {
        Action::List => {
            for (name, about) in BUILTINS {
                println!("{name:18} {about}");
            }
        }
        Action::Export { dir } => {
            for (name, about) in BUILTINS {
                let sc = builtin(name).expect("listed");
                let text = format!("# {name}: {about}\n{}", sc.to_toml());
                let path = dir.join(format!("{name}.toml"));
                write(&path, &text)?;
                println!("wrote {}", path.display());
            }
        }
    }
    Ok(())
}
