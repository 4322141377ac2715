//! `grasp-cli`: plans grasps for a cloud file, evaluates grasps against a scene and registers
//! object models in a scene, against a running graspd, over REST or gRPC.
//!
//! The file's bytes are sent as they are (`ply_b64`, `pcd_b64`, or JSON points): the server
//! parses PLY and PCD, so the CLI and the server cannot disagree about a format.

mod access;
mod bench;
mod evaluate;
mod load;
mod output;
mod progress;
mod quality;
mod register;
mod transport;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "grasp-cli",
    version,
    about = "Client of the graspd grasp-planning service"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan grasps for a cloud file (.ply, .pcd, or .json: `[[x, y, z], ...]` or `{"points": ...}`).
    Plan(PlanArgs),
    /// Benchmarks against the running server: `latency` of one cloud, `quality` on a set.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Score grasps (a JSON list, or a `plan --json` output) against a scene file
    /// (`graspd-scene/1`, e.g. examples/scene.json) or a cloud file, with `/evaluate`.
    Evaluate(EvaluateArgs),
    /// Find an object model in a scene cloud (`/register`): a library model by id or an inline
    /// model cloud; prints its pose, fit and task frame.
    Register(register::RegisterArgs),
}

#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {
    /// The grasp file.
    #[arg(long)]
    pub grasps: PathBuf,
    /// A scene file: its objects and table are the known shapes.
    #[arg(long, conflicts_with = "cloud")]
    pub scene: Option<PathBuf>,
    /// A cloud file (.ply, .pcd, .json) when the shapes are unknown.
    #[arg(long)]
    pub cloud: Option<PathBuf>,
    /// With --cloud: the table plane `nx,ny,nz,d` (n·p + d = 0, n towards the objects).
    #[arg(long, requires = "cloud", allow_hyphen_values = true)]
    pub table: Option<String>,
    /// Success needs force closure at this μ (default 0.8).
    #[arg(long)]
    pub friction_threshold: Option<f64>,
    #[command(flatten)]
    pub server: ServerArgs,
}

/// Where graspd is, which transport to use, how to print its answer.
#[derive(Debug, clap::Args)]
pub struct ServerArgs {
    /// Server URL (default http://127.0.0.1:8080, or http://127.0.0.1:50051 with --grpc).
    #[arg(long = "server")]
    pub url: Option<String>,
    /// Use gRPC instead of REST.
    #[arg(long)]
    pub grpc: bool,
    /// Print the response as JSON (the REST shape, whichever transport).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub access: access::Access,
}

impl ServerArgs {
    /// The given URL, or the local default of the chosen transport.
    pub fn url(&self) -> &str {
        self.url.as_deref().unwrap_or(if self.grpc {
            "http://127.0.0.1:50051"
        } else {
            "http://127.0.0.1:8080"
        })
    }
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// Measure `/plan` (or gRPC `Plan`) latency: sequential requests after a warm-up, reporting
    /// client-side round-trip percentiles and the server's own pipeline time.
    Latency(BenchArgs),
    /// Plan on every render of a benchmark set, evaluate against its true shapes and ground
    /// truth, and write the quality report (Table 1, Fig. 8, Fig. 10, Table 2) with plots. The
    /// server needs the set's YCB meshes: `graspd --ycb-dir DIR`.
    Quality(quality::QualityArgs),
    /// Closed-loop load on `/plan` (or gRPC `Plan`): `--concurrency` requests in flight for
    /// `--duration` or `--requests`, reporting throughput, status counts and latency
    /// percentiles.
    Load(load::LoadArgs),
}

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub plan: PlanArgs,
    /// Measured requests.
    #[arg(long, default_value_t = 50)]
    pub requests: usize,
    /// Unmeasured requests first (connection setup, caches).
    #[arg(long, default_value_t = 5)]
    pub warmup: usize,
}

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The cloud file (.ply, .pcd, or .json points); with --request, it replaces the request's
    /// cloud.
    #[arg(long, required_unless_present = "request")]
    pub cloud: Option<PathBuf>,
    /// A whole `/plan` request body (REST JSON: table, workspace, obstacles, robot, gripper,
    /// depth input, trajectory, ...), sent as is over REST and as the same `PlanRequest` over
    /// gRPC; its `cloud` may be left out when --cloud is given.
    #[arg(long, conflicts_with_all = ["task", "planner", "max_grasps", "num_points", "seed"])]
    pub request: Option<PathBuf>,
    /// pick, door_handle, kettle_handle, drawer_pull or custom.
    #[arg(long)]
    pub task: Option<String>,
    /// auto (the server chooses), network or geometric.
    #[arg(long)]
    pub planner: Option<String>,
    #[arg(long)]
    pub max_grasps: Option<u32>,
    #[arg(long)]
    pub num_points: Option<u32>,
    #[arg(long)]
    pub seed: Option<u64>,
    #[command(flatten)]
    pub server: ServerArgs,
}

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    let cli = Cli::parse();
    let output = match cli.command {
        Command::Bench(BenchCommand::Latency(args)) => bench::run(&args).await,
        Command::Bench(BenchCommand::Quality(args)) => quality::run(&args).await,
        Command::Bench(BenchCommand::Load(args)) => load::run(&args).await,
        Command::Evaluate(args) => evaluate::run(&args)
            .await
            .and_then(|r| render(args.server.json, &r, evaluate::report)),
        Command::Plan(args) => transport::plan(&args)
            .await
            .and_then(|r| render(args.server.json, &r, output::table)),
        Command::Register(args) => register::run(&args)
            .await
            .and_then(|r| render(args.server.json, &r, register::report)),
    };
    match output {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// A response as pretty JSON (`--json`, the REST shape) or as its human-readable text.
fn render<T: serde::Serialize>(
    json: bool,
    response: &T,
    human: fn(&T) -> String,
) -> anyhow::Result<String> {
    if json {
        Ok(serde_json::to_string_pretty(response)? + "\n")
    } else {
        Ok(human(response))
    }
}
