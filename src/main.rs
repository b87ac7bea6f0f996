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
    },
    /// Simulate a testbed and write a dataset folder.
    Simulate {
        testbed: PathBuf,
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
        Command::Export { experiment, variant, format, frames } => frames
            .as_deref()
            .map(regpipe::study::export::parse_frames)
            .transpose()
            .map_err(regpipe::error::Error::from)
            .and_then(|frames| {
                let format = match format {
                    ExportFormatArg::Json => regpipe::registration::export::ExportFormat::Json,
                    ExportFormatArg::Urscript => regpipe::registration::export::ExportFormat::Urscript,
                    ExportFormatArg::Ros => regpipe::registration::export::ExportFormat::Ros,
                };
                regpipe::commands::export(
                    experiment,
                    &regpipe::study::export::ExportOptions { variant: variant.clone(), format, frames, jobs: cli.jobs },
                )
            }),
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
