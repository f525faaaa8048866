//! `proxygi`: the inspector and the command line. A thin shell over the library crates.

use std::process::ExitCode;

use clap::Parser;

use proxygi_app::cli::{Cli, Command};
use proxygi_app::commands;
use proxygi_app::runtime_dir::RuntimeDir;

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Held until `main` returns, which removes the directory again.
    let _runtime_dir = RuntimeDir::ensure();
    let result = match cli.command {
        None => commands::inspect::run(cli.scene, &cli.inspect),
        Some(Command::Tables(args)) => commands::tables::run(&args),
        Some(Command::ShReport(args)) => commands::sh_report::run(&args),
        Some(Command::Render(args)) => commands::render::run(cli.scene.as_deref(), &args),
        Some(Command::Reference(args)) => commands::reference::run(cli.scene.as_deref(), &args),
        Some(Command::Bench(args)) => commands::load_scene(cli.scene.as_deref())
            .and_then(|scene| proxygi_eval::bench::run(&scene, &args)),
        Some(Command::Figures(args)) => commands::figures::run(&args),
        Some(Command::Accuracy(args)) => proxygi_eval::accuracy::run(&args),
        Some(Command::Compare(args)) => commands::compare::run(&args),
        Some(Command::Export(args)) => commands::export::run(cli.scene.as_deref(), &args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            // One line, each cause once (thiserror messages often repeat their source).
            eprintln!("proxygi: error: {}", proxygi_inspector::errors::chain(err.as_ref()));
            ExitCode::FAILURE
        }
    }
}
