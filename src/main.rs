use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand, ValueEnum};

/// Reproducible robot registration studies: registration strategies, their translation
/// errors, the statistics of Van Wyk & Marvel (IEEE T-ASE 2018) and a self-contained report.
#[derive(Parser)]
#[command(name = "regpipe", version, about)]
struct Cli {
    /// Print nothing but errors.
    #[arg(long, short, global = true)]
    quiet: bool,
    /// Worker threads for independent pipeline nodes (default: all cores).
    #[arg(long, short, global = true, value_name = "N")]
    jobs: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment: registrations, errors, statistics, figures and the report.
    Run {
        experiment: PathBuf,
        /// Recompute every node, ignoring the cache.
        #[arg(long)]
        force: bool,
        /// Output folder (default: reports/<id>/ under the current directory).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Also print the report to report.pdf with headless Chromium.
        #[arg(long)]
        pdf: bool,
        /// If another run of this experiment is in progress, exit with code 2 at once
        /// instead of waiting for it.
        #[arg(long)]
        no_wait: bool,
    },
    /// Validate an experiment file and its dataset; print the resolved plan.
    Check { experiment: PathBuf },
    /// Print the pipeline's nodes, their dependencies and which are stale.
    Dag {
        experiment: PathBuf,
        #[arg(long, value_enum, default_value_t = DagFormat::Text)]
        format: DagFormat,
    },
    /// Print one variant's registration for a controller: JSON, a URScript pose or ROS
    /// static_transform_publisher arguments (computed or loaded from the cache).
    Export {
        experiment: PathBuf,
        /// The variant id (one transform: not clustering or residual-field).
        #[arg(long)]
        variant: String,
        #[arg(long, value_enum, default_value_t = ExportFormatArg::Json)]
        format: ExportFormatArg,
        /// Frame names "breadboard,base" (default: the experiment file's [cell] frames).
        #[arg(long, value_name = "BREADBOARD,BASE")]
        frames: Option<String>,
        /// Export the variant even when its fit has the breadboard upside down (a warning
        /// instead of exit code 2).
        #[arg(long)]
        accept_flipped: bool,
    },
    /// Run the experiment on many simulated testbeds: how often each star and conclusion holds.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Ensemble {
        #[command(subcommand)]
        merge: Option<EnsembleCommand>,
        /// The ensemble file.
        #[arg(required = true)]
        ensemble: Option<PathBuf>,
        /// Output folder (default: reports/<id>/, for a shard reports/<id>-shard-K-of-N/).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Run only the members with index % N == K - 1, for `merge` to join.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
    },
    /// Compare the numbers of two report folders (run or ensemble); exit 0 when none differ
    /// beyond the tolerances, 1 when some do, 2 on bad input.
    Diff {
        old: PathBuf,
        new: PathBuf,
        #[arg(long, value_enum, default_value_t = DiffFormatArg::Text)]
        format: DiffFormatArg,
        /// Write the comparison to this file instead of standard output.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Absolute tolerance (default: the experiment's [check] atol, else 1e-9).
        #[arg(long, value_name = "X", allow_negative_numbers = true)]
        atol: Option<f64>,
        /// Relative tolerance (default: the experiment's [check] rtol, else 1e-9).
        #[arg(long, value_name = "Y", allow_negative_numbers = true)]
        rtol: Option<f64>,
        /// Read the tolerances from this experiment file's [check] section.
        #[arg(long, value_name = "FILE")]
        experiment: Option<PathBuf>,
    },
    /// Run an experiment into a temporary folder and diff it against the committed report;
    /// exit codes as diff.
    Verify {
        experiment: PathBuf,
        /// The committed report (default: reports/<id>/ under the current directory).
        #[arg(long, value_name = "DIR")]
        against: Option<PathBuf>,
    },
    /// Simulate a testbed and write a dataset folder.
    Simulate {
        testbed: PathBuf,
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Draft a commented experiment file from a dataset folder: phases, variants and a
    /// sweep chosen from its data, checked as `check` does.
    Init {
        dataset: PathBuf,
        /// Experiment id (default: the dataset folder's name, made a valid id).
        #[arg(long)]
        id: Option<String>,
        /// The file to write (default: experiments/<id>.toml under the current directory).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// The phase whose seatings train (when the phase names do not say).
        #[arg(long, value_name = "PHASE")]
        train_phase: Option<String>,
        /// The phase whose seatings are scored (the same phase: its first rep trains).
        #[arg(long, value_name = "PHASE")]
        eval_phase: Option<String>,
        /// Overwrite the file if it exists.
        #[arg(long)]
        force: bool,
    },
    /// Print the shell completion script for bash, zsh or fish.
    Completions {
        #[arg(value_enum)]
        shell: ShellArg,
    },
}

#[derive(Subcommand)]
enum EnsembleCommand {
    /// Join the folders of all shards of one ensemble into its report.
    Merge {
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ExportFormatArg {
    Json,
    Urscript,
    Ros,
}

#[derive(Clone, Copy, ValueEnum)]
enum DiffFormatArg {
    Text,
    Md,
    Json,
    Html,
}

#[derive(Clone, Copy, ValueEnum)]
enum ShellArg {
    Bash,
    Zsh,
    Fish,
}

#[derive(Clone, Copy, ValueEnum)]
enum DagFormat {
    Text,
    Dot,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Only the commands that write: Ctrl-C then stops cleanly and keeps the previous output.
    if matches!(cli.command, Command::Run { .. } | Command::Simulate { .. })
        && let Err(e) = regpipe::pipeline::interrupt::install()
    {
        eprintln!("warning: cannot handle Ctrl-C cleanly: {e}");
    }
    let result = match &cli.command {
        Command::Check { experiment } => regpipe::commands::check(experiment),
        Command::Dag { experiment, format } => regpipe::commands::dag(
            experiment,
            match format {
                DagFormat::Text => regpipe::commands::DagFormat::Text,
                DagFormat::Dot => regpipe::commands::DagFormat::Dot,
            },
        ),
        Command::Run { experiment, force, out, pdf, no_wait } => regpipe::commands::run(
            experiment,
            &regpipe::study::RunOptions { force: *force, out: out.clone(), pdf: *pdf, jobs: cli.jobs, quiet: cli.quiet, no_wait: *no_wait, lock_wait: None },
        ),
        Command::Export { experiment, variant, format, frames, accept_flipped } => {
            frames.as_deref().map(regpipe::study::export::parse_frames).transpose().map_err(regpipe::error::Error::from).and_then(|frames| {
                let format = match format {
                    ExportFormatArg::Json => regpipe::registration::export::ExportFormat::Json,
                    ExportFormatArg::Urscript => regpipe::registration::export::ExportFormat::Urscript,
                    ExportFormatArg::Ros => regpipe::registration::export::ExportFormat::Ros,
                };
                regpipe::commands::export(
                    experiment,
                    &regpipe::study::export::ExportOptions { variant: variant.clone(), format, frames, jobs: cli.jobs, accept_flipped: *accept_flipped },
                )
            })
        }
        Command::Ensemble { merge: Some(EnsembleCommand::Merge { shards, out }), .. } => regpipe::commands::merge(shards, out),
        Command::Ensemble { merge: None, ensemble, out, shard } => match ensemble {
            Some(file) => regpipe::commands::ensemble(file, out.clone(), shard.as_deref(), cli.jobs, cli.quiet),
            None => Err(regpipe::error::Error::Unavailable("expected an ensemble file".into())),
        },
        Command::Simulate { testbed, out } => regpipe::study::simulate::simulate(testbed, out),
        Command::Init { dataset, id, out, train_phase, eval_phase, force } => {
            let draft = regpipe::experiment::draft::DraftOptions { id: id.clone(), train_phase: train_phase.clone(), eval_phase: eval_phase.clone() };
            regpipe::commands::init(dataset, &regpipe::commands::InitOptions { draft, out: out.clone(), force: *force })
        }
        Command::Completions { shell } => {
            let shell = match shell {
                ShellArg::Bash => regpipe::commands::Shell::Bash,
                ShellArg::Zsh => regpipe::commands::Shell::Zsh,
                ShellArg::Fish => regpipe::commands::Shell::Fish,
            };
            regpipe::commands::completions(shell, &mut Cli::command())
        }
        Command::Diff { old, new, format, out, atol, rtol, experiment } => {
            let format = match format {
                DiffFormatArg::Text => regpipe::commands::DiffFormat::Text,
                DiffFormatArg::Md => regpipe::commands::DiffFormat::Markdown,
                DiffFormatArg::Json => regpipe::commands::DiffFormat::Json,
                DiffFormatArg::Html => regpipe::commands::DiffFormat::Html,
            };
            let options = regpipe::commands::DiffOptions { format, out: out.clone(), atol: *atol, rtol: *rtol, experiment: experiment.clone() };
            return diff_exit(regpipe::commands::diff(old, new, &options), cli.quiet);
        }
        Command::Verify { experiment, against } => return diff_exit(regpipe::commands::verify(experiment, against.as_deref(), cli.jobs), cli.quiet),
    };
    match result {
        Ok(text) => {
            if !cli.quiet {
                print!("{text}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            // Whatever failed after a signal (a write refused, Chromium killed with us), the
            // cause is the signal: one line, and the shell's code for it.
            regpipe::pipeline::interrupt::exit_interrupted();
            eprintln!("error: {e}");
            ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(1))
        }
    }
}

/// diff(1)'s exit codes: 0 the same within tolerance, 1 differences, 2 bad input.
fn diff_exit(result: Result<regpipe::commands::DiffOutcome, regpipe::error::Error>, quiet: bool) -> ExitCode {
    match result {
        Ok(outcome) => {
            if !quiet {
                print!("{}", outcome.output);
            }
            if outcome.differences { ExitCode::from(1) } else { ExitCode::SUCCESS }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(1))
        }
    }
}
