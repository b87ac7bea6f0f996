//! The `regpipe` command line: parses the arguments, dispatches to `commands::<verb>::run`
//! and turns its result into the output and the exit code.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};
use regpipe::commands::completions::Shell;
use regpipe::commands::dag::DagFormat;
use regpipe::commands::diff::{DiffFormat, DiffOptions, DiffOutcome};
use regpipe::commands::export::Accepted;
use regpipe::commands::init::InitOptions;
use regpipe::error::Error;
use regpipe::experiment::draft::DraftOptions;
use regpipe::registration::export::ExportFormat;
use regpipe::study::RunOptions;
use regpipe::study::export::ExportTarget;
use regpipe::{commands, exit};

/// The ensemble's members allocate about ten thousand small blocks each, from both
/// threads at once: with mimalloc the ensemble takes 0.97 of its time with the system
/// allocator (README.md, "Build time"). Library code and tests keep the system allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Reproducible robot registration studies: registration strategies, their translation
/// errors, the statistics of Van Wyk & Marvel (IEEE T-ASE 2018) and a self-contained report.
#[derive(Parser)]
#[command(name = "regpipe", version, about)]
struct Cli {
    /// Silence progress bars and notes (run's summary line, what init wrote); a command's
    /// own output (check's plan, dag, export's pose, diff) and warnings still print.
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
        #[arg(long, required_unless_present = "link", conflicts_with = "link")]
        variant: Option<String>,
        /// A [[link]] id: the transform from one robot's base frame to another's.
        #[arg(long)]
        link: Option<String>,
        #[arg(long, value_enum, default_value_t = ExportFormat::Json)]
        format: ExportFormat,
        /// Frame names "breadboard,base", or "from,to" with --link (default: the
        /// experiment file's [cell] frames).
        #[arg(long, value_name = "BREADBOARD,BASE")]
        frames: Option<String>,
        /// Export the variant even when its fit has the breadboard upside down (a warning
        /// instead of exit code 2).
        #[arg(long)]
        accept_flipped: bool,
        /// Export even when the seatings fit the sites at a scale beyond [cell]
        /// scale_tolerance, as seatings in metres against sites in millimetres do (a
        /// warning instead of exit code 2).
        #[arg(long)]
        accept_scale: bool,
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
        #[arg(long, value_enum, default_value_t = DiffFormat::Text)]
        format: DiffFormat,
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
        shell: Shell,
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

impl Command {
    /// True when what the command prints is its product (a plan, a graph, a pose, a
    /// comparison, a script), which `--quiet` never silences; false for the summary
    /// notes of commands whose product is written to files.
    fn output_is_product(&self) -> bool {
        matches!(
            self,
            Command::Check { .. } | Command::Dag { .. } | Command::Export { .. } | Command::Completions { .. } | Command::Diff { .. } | Command::Verify { .. }
        )
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let silence_output = cli.quiet && !cli.command.output_is_product();
    // Only the commands that write: Ctrl-C then stops cleanly and keeps the previous output.
    if matches!(cli.command, Command::Run { .. } | Command::Simulate { .. })
        && let Err(e) = regpipe::pipeline::interrupt::install()
    {
        eprintln!("warning: cannot handle Ctrl-C cleanly: {e}");
    }
    let result = match cli.command {
        Command::Check { experiment } => commands::check::run(&experiment),
        Command::Dag { experiment, format } => commands::dag::run(&experiment, format),
        Command::Run { experiment, force, out, pdf, no_wait } => {
            let options = RunOptions { force, out, pdf, jobs: cli.jobs, quiet: cli.quiet, no_wait, lock_wait: None };
            commands::run::run(&experiment, &options)
        }
        Command::Export { experiment, variant, link, format, frames, accept_flipped, accept_scale } => {
            let accepted = Accepted { flipped: accept_flipped, scale: accept_scale };
            let target = match (variant, link) {
                (_, Some(link)) => ExportTarget::Link(link),
                (variant, None) => ExportTarget::Variant(variant.unwrap_or_default()),
            };
            commands::export::run(&experiment, target, format, frames.as_deref(), accepted, cli.jobs)
        }
        Command::Ensemble { merge: Some(EnsembleCommand::Merge { shards, out }), .. } => commands::ensemble::merge(&shards, &out),
        Command::Ensemble { merge: None, ensemble, out, shard } => match ensemble {
            Some(file) => commands::ensemble::run(&file, out, shard.as_deref(), cli.jobs, cli.quiet),
            None => Err(Error::Unavailable("expected an ensemble file".into())),
        },
        Command::Simulate { testbed, out } => commands::simulate::run(&testbed, &out),
        Command::Init { dataset, id, out, train_phase, eval_phase, force } => {
            let draft = DraftOptions { id, train_phase, eval_phase };
            commands::init::run(&dataset, &InitOptions { draft, out, force })
        }
        Command::Completions { shell } => commands::completions::run(shell, &mut Cli::command()),
        Command::Diff { old, new, format, out, atol, rtol, experiment } => {
            let options = DiffOptions { format, out, atol, rtol, experiment };
            return diff_exit(commands::diff::run(&old, &new, &options));
        }
        Command::Verify { experiment, against } => return diff_exit(commands::verify::run(&experiment, against.as_deref(), cli.jobs)),
    };
    match result {
        Ok(text) => {
            if !silence_output {
                write_stdout(&text);
            }
            exit::status(exit::SUCCESS)
        }
        Err(e) => {
            // Whatever failed after a signal (a write refused, Chromium killed with us), the
            // cause is the signal: one line, and the shell's code for it.
            regpipe::pipeline::interrupt::exit_interrupted();
            eprintln!("error: {e}");
            exit::status(e.exit_code())
        }
    }
}

/// A command's product on standard output. A reader that stops early (`regpipe diff ... |
/// head`) closes the pipe: that is no failure of the command, and no panic.
fn write_stdout(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}

/// diff(1)'s exit codes: the same within tolerance, differences, or bad input. The
/// differences are the command's product: printed under `--quiet` too.
fn diff_exit(result: Result<DiffOutcome, Error>) -> ExitCode {
    match result {
        Ok(outcome) => {
            write_stdout(&outcome.output);
            exit::status(outcome.exit_code())
        }
        Err(e) => {
            eprintln!("error: {e}");
            exit::status(e.exit_code())
        }
    }
}
