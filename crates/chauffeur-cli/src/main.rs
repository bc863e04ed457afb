//! `chauffeur`: the command-line program. Thin: it parses arguments, loads scenarios, calls the
//! library and writes files and figures.

mod challenge;
mod commands;
mod error;
mod figures;
mod html;
mod input;
mod output;
mod paper;
mod region;
mod run_figures;
mod runs;
mod sweep;
mod terminal;
mod traction_cmd;
mod value_cmd;
mod view;

use clap::{Parser, Subcommand};
use error::Failure;
use std::path::PathBuf;
use std::process::ExitCode;

/// Pursuit–evasion with wheeled robots whose wheels slip.
#[derive(Parser)]
#[command(name = "chauffeur", version, about = "Pursuit–evasion with wheeled robots whose wheels slip: the Homicidal Chauffeur game, the slip model, and the paper's pursuers", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Replace an existing non-empty output folder that chauffeur did not write (a folder it
    /// wrote is always replaced whole; without this flag any other one is refused).
    #[arg(long, global = true)]
    replace: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper: Table I, Figures 1 and 3–10, report.html, sensitivity table.
    #[command(after_help = "Examples:\n  chauffeur reproduce\n  chauffeur reproduce --out /tmp/paper")]
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        /// A saved classical game (`chauffeur value` writes game.npz) instead of solving it; it
        /// must be the presets' game (401² nodes, ±8 m).
        #[arg(long)]
        game: Option<PathBuf>,
        /// Print nothing but errors (no progress, no summary): for scripts.
        #[arg(long)]
        quiet: bool,
    },
    /// Run a scenario (a preset name or a TOML file) and write its outputs.
    #[command(
        after_help = "Examples:\n  chauffeur run open-loop-turn --out out/turn\n  chauffeur scenario open-loop-turn > my.toml && chauffeur run my.toml --out out/my\n  chauffeur value --out out/value && chauffeur run near-optimal --game out/value/game.npz"
    )]
    Run {
        /// Preset name or path to a scenario TOML file.
        scenario: String,
        /// Output folder (created, or replaced whole).
        #[arg(long, default_value = "out/run")]
        out: PathBuf,
        /// A saved game instead of solving it: the classical game (`chauffeur value` writes
        /// game.npz), which must match the scenario's game and solver keys, or for the
        /// traction-optimal pursuer the game under the traction limit (`chauffeur value --game
        /// traction` writes game.npz) of either variant for its robot, surface and game (it plays
        /// variant A's yaw rate or variant B's yaw acceleration).
        #[arg(long)]
        game: Option<PathBuf>,
        /// The most megabytes trajectory.csv may take (checked before the run from the time
        /// limit and the control period).
        #[arg(long, default_value_t = 2000.0, value_parser = parse_megabytes)]
        max_output_mb: f64,
    },
    /// Search for the evader that makes a pursuer's capture latest: every feedback evader, then
    /// CMA-ES over heading schedules, each run on the plant; the worst case re-played as a run.
    #[command(
        after_help = "Examples:\n  chauffeur challenge traction-optimal --mu 0.3 --out out/challenge\n  chauffeur challenge near-optimal --budget 500 --without variant-b --out out/ch-stage3"
    )]
    Challenge(challenge::ChallengeArgs),
    /// Print a preset scenario as TOML, to start a scenario file from.
    #[command(after_help = "Examples:\n  chauffeur scenario open-loop-turn\n  chauffeur scenario --list")]
    Scenario {
        /// Preset name.
        preset: Option<String>,
        /// List the presets.
        #[arg(long)]
        list: bool,
    },
    /// Solve the classical game: T on its grid (value.csv), the barrier, a heat map, value.json.
    #[command(
        after_help = "Examples:\n  chauffeur value --out out/value\n  chauffeur value --w2 0.7 --accuracy coarse --out out/v07\n  chauffeur value --at=-1,0 --out out/value   # T at the paper's start with an error estimate"
    )]
    Value(value_cmd::ValueArgs),
    /// Run a study: a base scenario with parameters varied by dotted keys, in parallel.
    #[command(
        after_help = "Examples:\n  chauffeur sweep examples/mu_speed_ratio.toml --out out/study\n  chauffeur sweep study.toml --out out/study --resume\n  chauffeur sweep study.toml --shard 3/8 --out out/part3   # one part of a job array"
    )]
    Sweep(sweep::SweepArgs),
    /// Map the capture time from a grid of evader starts in the pursuer's frame, over the classical
    /// game's iso-time contours (region.csv, region.svg/png).
    #[command(
        after_help = "Examples:\n  chauffeur region --pursuer near-optimal --mu 0.3 --out out/region\n  chauffeur region --pursuer feedback --mu 0.2 --nodes 41 --out out/region-fb"
    )]
    Region(region::RegionArgs),
    /// Write a self-contained replay page (view.html) of run folders, overlaid.
    #[command(after_help = "Examples:\n  chauffeur view out/run\n  chauffeur view out/a out/b --out out/both.html")]
    View(view::ViewArgs),
    /// Join the results files of a sharded sweep.
    #[command(after_help = "Example:\n  chauffeur merge out/part*/results.csv --out out/study/results.csv")]
    Merge(sweep::MergeArgs),
    /// Draw a figure: Fig. 3, or a sweep's results.
    #[command(subcommand)]
    Plot(PlotCommand),
}

#[derive(Subcommand)]
enum PlotCommand {
    /// Fig. 3: lateral traction against slip angle for μ = 0.7 and 0.3.
    #[command(after_help = "Example:\n  chauffeur plot traction --out out/fig3")]
    Traction {
        /// Output folder.
        #[arg(long, default_value = "out/plot")]
        out: PathBuf,
    },
    /// A sweep's results.csv as curves.
    #[command(
        after_help = "Example:\n  chauffeur plot results out/study/results.csv --x surface.mu --series pursuer.kind --out out/study"
    )]
    Results(sweep::PlotResultsArgs),
}

/// Parses `--max-output-mb`: a number in [1, 10⁹] (a petabyte).
fn parse_megabytes(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && (1.0..=1e9).contains(&x) => Ok(x),
        _ => Err(format!("`{s}` is not a number of megabytes in [1, 10⁹]")),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    output::set_replace(cli.replace);
    output::install_signal_cleanup();
    let result = match cli.command {
        Command::Reproduce { out, game, quiet } => paper::reproduce(&out, game.as_deref(), quiet),
        Command::Run { scenario, out, game, max_output_mb } => {
            runs::run(&scenario, &out, game.as_deref(), max_output_mb)
        }
        Command::Challenge(a) => challenge::challenge(&a),
        Command::Scenario { preset, list } => commands::print_scenario(preset.as_deref(), list),
        Command::Value(a) if a.game == value_cmd::GameArg::Traction => traction_cmd::value(&a),
        Command::Value(a) => value_cmd::value(&a),
        Command::Sweep(a) => sweep::sweep(&a),
        Command::Region(a) => region::region(&a),
        Command::Merge(a) => sweep::merge(&a),
        Command::View(a) => view::view(&a),
        Command::Plot(PlotCommand::Traction { out }) => commands::plot_traction(&out),
        Command::Plot(PlotCommand::Results(a)) => sweep::plot_results(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(msg)) => {
            eprintln!("error: {}", terminal::shown(&msg));
            ExitCode::from(2)
        }
        Err(Failure::Runtime(msg)) => {
            eprintln!("error: {}", terminal::shown(&msg));
            ExitCode::from(1)
        }
    }
}

/// The command line's reference page of the guide, made from the parser itself.
#[cfg(test)]
mod reference {
    use super::Cli;
    use clap::CommandFactory;
    use std::fmt::Write as _;
    use std::path::Path;

    /// Every command's `--help`, depth first, as Markdown: a heading and the help text each.
    fn page() -> String {
        let mut out = String::from(
            "# The command line\n\nMade from the program's own argument parser (`chauffeur <command> --help` prints the same; \
             regenerate with `CHAUFFEUR_WRITE_DOCS=1 cargo test -p chauffeur-cli reference`). Every option's default is shown \
             in brackets.\n",
        );
        fn visit(cmd: &mut clap::Command, path: &str, out: &mut String) {
            let name = if path.is_empty() { cmd.get_name().to_string() } else { format!("{path} {}", cmd.get_name()) };
            let help = cmd.render_long_help().to_string();
            let _ = write!(out, "\n## `{name}`\n\n```text\n{}\n```\n", help.trim_end());
            let mut subs: Vec<clap::Command> =
                cmd.get_subcommands().filter(|c| c.get_name() != "help").cloned().collect();
            for sub in &mut subs {
                visit(sub, &name, out);
            }
        }
        let mut cmd = Cli::command();
        cmd.build();
        visit(&mut cmd, "", &mut out);
        out
    }

    #[test]
    fn the_guide_s_command_line_page_is_the_parser_s_help() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/guide/src/reference/cli.md");
        let made = page();
        // Every command is on the page, each with its examples.
        for c in ["reproduce", "run", "challenge", "value", "sweep", "region", "view", "merge", "plot traction"] {
            assert!(made.contains(&format!("## `chauffeur {c}`")), "{c}");
        }
        if std::env::var_os("CHAUFFEUR_WRITE_DOCS").is_some() {
            std::fs::write(&path, &made).unwrap();
        }
        let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            on_disk == made,
            "{} is not the parser's help: regenerate it with CHAUFFEUR_WRITE_DOCS=1 cargo test -p chauffeur-cli reference",
            path.display()
        );
    }
}
