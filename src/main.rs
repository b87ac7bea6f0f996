use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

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
    },
    /// Validate an experiment file and its dataset; print the resolved plan.
    Check { experiment: PathBuf },
    /// Print the pipeline's nodes, their dependencies and which are stale.
    Dag {
        experiment: PathBuf,
        #[arg(long, value_enum, default_value_t = DagFormat::Text)]
        format: DagFormat,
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
    /// Simulate a testbed and write a dataset folder.
    Simulate {
        testbed: PathBuf,
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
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
enum DagFormat {
    Text,
    Dot,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check { experiment } => regpipe::commands::check(experiment),
        Command::Dag { experiment, format } => regpipe::commands::dag(
            experiment,
            match format {
                DagFormat::Text => regpipe::commands::DagFormat::Text,
                DagFormat::Dot => regpipe::commands::DagFormat::Dot,
            },
        ),
        Command::Run { experiment, force, out, pdf } => regpipe::commands::run(
            experiment,
            &regpipe::study::RunOptions { force: *force, out: out.clone(), pdf: *pdf, jobs: cli.jobs, quiet: cli.quiet, lock_wait: None },
        ),
        Command::Ensemble { merge: Some(EnsembleCommand::Merge { shards, out }), .. } => regpipe::commands::merge(shards, out),
        Command::Ensemble { merge: None, ensemble, out, shard } => match ensemble {
            Some(file) => regpipe::commands::ensemble(file, out.clone(), shard.as_deref(), cli.jobs, cli.quiet),
            None => Err(regpipe::error::Error::Unavailable("expected an ensemble file".into())),
        },
        Command::Simulate { testbed, out } => regpipe::study::simulate::simulate(testbed, out),
    };
    match result {
        Ok(text) => {
            if !cli.quiet {
                print!("{text}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
