//! The command line: the commands and their dispatch. Every error exits
//! with status 2 and a message on stderr; Ctrl-C exits with 130 and leaves
//! no partial output (`files`).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::commands::{NoiseArgs, RenderArgs, SceneArgs, UqiArgs};
use crate::smooth::SmoothArgs;

#[derive(Parser)]
#[command(
    name = "colorsmooth",
    version,
    about = "Color smoothing for RGB-D point clouds (PLY, LAS/LAZ/COPC and PCD in, the same format out)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Smooth the colors of a cloud (PLY, LAS/LAZ or PCD).
    Smooth(SmoothArgs),
    /// Add color noise to a cloud (for test data).
    Noise(NoiseArgs),
    /// Write a synthetic Kinect-like scene with its clean colors.
    Scene(SceneArgs),
    /// Compare a cloud with a reference: UQI, per-band Q, MSE, PSNR.
    Uqi(UqiArgs),
    /// The distribution of the neighbourhood entropy of a cloud.
    Entropy(colorsmooth_lab::EntropyArgs),
    /// Picture clouds side by side as a PNG (organized: as images; else projected).
    Render(RenderArgs),
    /// Time filter × method × radius at 1 thread and all threads (Markdown and JSON).
    Bench(colorsmooth_lab::BenchArgs),
    /// The paper's experiments: the sweep, results.csv, report.md with Table 1, SVG plots.
    Experiment(colorsmooth_lab::ExperimentArgs),
    /// The paper's §8 on real scans and frames: methods against the input and the original, times, pictures.
    Real(colorsmooth_lab::RealArgs),
    /// The paper's Fig. 16: time against the radius, every filter and method, paired with the original.
    SpeedFigure(colorsmooth_lab::SpeedArgs),
    /// The lattice against the exact, uncut joint Gaussian at sampled points (JSON).
    LatticeAccuracy(colorsmooth_lab::LatticeAccuracyArgs),
    /// Write any cloud (LAS/LAZ/COPC, PLY, PCD) as a COPC: an octree of nodes of at most about 100,000 points, every point once.
    Copc(crate::commands::CopcArgs),
    /// Write a virtual point cloud (VPC, as PDAL wrench and QGIS read it) of LAS/LAZ/COPC files, from their headers.
    Vpc(crate::smooth::VpcArgs),
    /// SPEC §10's tiles as independent jobs: plan, run one, merge (for Dask, Slurm, …).
    #[command(subcommand)]
    Tiles(crate::tiles::TilesCommand),
}

pub fn main() -> ExitCode {
    crate::files::remove_on_interrupt();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Smooth(a) => {
            colorsmooth::with_threads(a.run.threads, || crate::smooth::smooth(&a))
        }
        Command::Noise(a) => crate::commands::noise(&a),
        Command::Scene(a) => crate::commands::scene(&a),
        Command::Uqi(a) => crate::commands::uqi(&a),
        Command::Entropy(a) => {
            colorsmooth::with_threads(a.threads, || colorsmooth_lab::entropy(&a))
        }
        Command::Render(a) => crate::commands::render(&a),
        Command::Bench(a) => colorsmooth_lab::bench(&a),
        Command::Experiment(a) => colorsmooth_lab::experiment(&a),
        Command::Real(a) => colorsmooth_lab::real(&a),
        Command::SpeedFigure(a) => colorsmooth_lab::speed_figure(&a),
        Command::LatticeAccuracy(a) => colorsmooth_lab::lattice_accuracy_command(&a),
        Command::Copc(a) => crate::commands::copc(&a),
        Command::Vpc(a) => crate::smooth::vpc(&a),
        Command::Tiles(a) => crate::tiles::tiles(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let message = e.naming_options(|o| format!("--{}", o.flag()));
            eprintln!("colorsmooth: error: {message}");
            ExitCode::from(2)
        }
    }
}
