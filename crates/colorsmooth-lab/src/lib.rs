//! The colorsmooth lab: the paper's reproduction and the studies around it —
//! the experiment runner and its report (Table 1, verdicts, plots), the
//! real-scan study (§8), the lattice's accuracy, the benchmarks — and the
//! pictures they and `colorsmooth render` draw. It uses the core's public
//! API only; the CLI exposes each study as a subcommand.
#![cfg(not(target_arch = "wasm32"))]

pub mod bench;
mod entropy_study;
pub mod experiment;
pub mod image;
pub mod lattice_accuracy;
mod lattice_quality;
mod plot;
pub mod real_scans;
mod report;
mod results;
pub mod speed;

pub use bench::{BenchArgs, bench};
pub use entropy_study::{EntropyArgs, entropy};
pub use experiment::{ExperimentArgs, experiment, naive_variation};
pub use image::{Image, picture};
pub use lattice_accuracy::{LatticeAccuracyArgs, lattice_accuracy_command};
pub use real_scans::{RealArgs, real};
pub use speed::{SpeedArgs, speed_figure};
