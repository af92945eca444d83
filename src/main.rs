//! The `gcs-planner` command line: `plan`, `check`, `bench`, `node`, `retime`, `robot`, `regions`.

mod cli;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Trajectory optimization over graphs of convex sets.
#[derive(Parser, Debug)]
#[command(name = "gcs-planner", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve a problem file (format 1, JSON or YAML) and write the trajectory.
    ///
    /// On success one summary line goes to stderr: status, cost, duration, solve time and the
    /// checker's verdict.
    Plan {
        /// The problem file.
        problem: PathBuf,
        /// Where to write the trajectory (JSON); printed to stdout when absent.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Draw the problem and the trajectory into this SVG file.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Write samples of t, q, q̇, q̈ every DT seconds as CSV.
        #[arg(long, value_name = "DT", allow_negative_numbers = true)]
        samples: Option<f64>,
        /// Where the samples go (default: stdout).
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Exit with code 4 when the independent checker rejects the trajectory.
        #[arg(long)]
        strict: bool,
    },
    /// Check a trajectory file against its problem with the independent checker.
    Check {
        /// The trajectory file written by `plan`.
        trajectory: PathBuf,
        /// The problem it was planned for.
        #[arg(long)]
        problem: PathBuf,
    },
    /// Run problems and print a table of status, cost, duration and times.
    Bench {
        /// Problem files or directories of them (default: the bundled tests/data/benchmarks).
        paths: Vec<PathBuf>,
        /// Repetitions per problem; the median time is reported.
        #[arg(long, default_value_t = 3)]
        reps: usize,
        /// Also run problems whose solver section asks for nonlinear rounding.
        #[arg(long)]
        all: bool,
        /// Also write status, cost and every repetition's total time, per problem, as JSON.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Run the ROS 2 node on a configuration (see config/iiwa.yaml) until Ctrl-C.
    Node {
        /// The node configuration (YAML).
        #[arg(long)]
        config: PathBuf,
        /// A standard ROS 2 parameter file (`gcs_planner: {ros__parameters: …}`) applied over
        /// the configuration; repeatable.
        #[arg(long = "params-file", value_name = "FILE")]
        params_files: Vec<PathBuf>,
        /// A parameter override `name:=value` (e.g. `planner.time_weight:=2.0`), applied last;
        /// repeatable.
        #[arg(short = 'p', long = "param", value_name = "NAME:=VALUE")]
        params: Vec<String>,
        /// ROS arguments as `ros2 run` and launch files pass them: `--params-file FILE`,
        /// `-p NAME:=VALUE` and `-r __node:=NAME`.
        #[arg(long = "ros-args", num_args = 0.., allow_hyphen_values = true, value_name = "ARGS")]
        ros_args: Vec<String>,
    },
    /// Retime a trajectory's geometric path time-optimally (TOPP-RA) under the problem's
    /// velocity and acceleration bounds, and write the samples as JSON.
    Retime(cli::retime::RetimeArgs),
    /// Write a 3-D page of a plan (one self-contained HTML file): the robot along the
    /// trajectory, the scene, the tool's trace, a time slider, velocity and acceleration.
    View(cli::view::ViewArgs),
    /// The robot model: `check` a configuration, `bench` the queries.
    #[command(subcommand)]
    Robot(cli::robot::RobotCommand),
    /// The region graph: `build` (or load from the cache), `check` by sampling, `show` a slice.
    #[command(subcommand)]
    Regions(cli::regions::RegionsCommand),
}

fn main() -> ExitCode {
    // ros2-client warns when ROS_DISTRO is unset, which it is for users without a ROS
    // installation (the node needs none); a mismatched distribution is still an error.
    // RustDDS logs at INFO each time a wake-up socket of its event loop is full
    // (`PollEventSender.send … os error 11`). The socket carries no data: when it is full, a
    // wake-up is already pending, so nothing is lost, and under load these lines would be
    // most of the log.
    let mut filter = tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into());
    for directive in ["ros2_client::distributions=error", "rustdds::mio_source=warn"] {
        if let Ok(d) = directive.parse() {
            filter = filter.add_directive(d);
        }
    }
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).init();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e)
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
            ) =>
        {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // One line, like every other error of the tool: clap's message up to its usage part
            // (missing arguments are named on the lines after the first).
            let text = e.to_string();
            let words: Vec<&str> = text
                .lines()
                .take_while(|l| {
                    !l.trim_start().starts_with("Usage:") && !l.trim_start().starts_with("For more")
                })
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect();
            let line = words.join(" ");
            let line = line.trim_start_matches("error: ");
            eprintln!(
                "{} (see gcs-planner --help)",
                if line.is_empty() { "invalid arguments" } else { line }
            );
            return ExitCode::from(2);
        }
    };
    let code = match cli.command {
        Command::Plan { problem, out, svg, samples, csv, strict } => {
            cli::plan::run(&cli::plan::PlanArgs { problem, out, svg, samples, csv, strict })
        }
        Command::Check { trajectory, problem } => cli::check::run(&trajectory, &problem),
        Command::Bench { paths, reps, all, json } => cli::bench::run(&paths, reps, all, json.as_deref()),
        Command::Node { config, params_files, params, ros_args } => {
            cli::node::run(&cli::node::NodeArgs { config, params_files, params, ros_args })
        }
        Command::Retime(args) => cli::retime::run(&args),
        Command::View(args) => cli::view::run(&args),
        Command::Robot(cli::robot::RobotCommand::Check(a)) => cli::robot::check(&a),
        Command::Robot(cli::robot::RobotCommand::Bench(a)) => cli::robot::bench(&a),
        Command::Robot(cli::robot::RobotCommand::Clearance(a)) => cli::robot::clearance(&a),
        Command::Regions(cli::regions::RegionsCommand::Build(a)) => cli::regions::build(&a),
        Command::Regions(cli::regions::RegionsCommand::Check(a)) => cli::regions::check(&a),
        Command::Regions(cli::regions::RegionsCommand::Show(a)) => cli::regions::show(&a),
        Command::Regions(cli::regions::RegionsCommand::Carve(a)) => cli::regions_carve::run(&a),
    };
    ExitCode::from(code)
}
