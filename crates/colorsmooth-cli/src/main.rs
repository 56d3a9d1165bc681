//! The colorsmooth command-line tool: a thin shell over the core for batch
//! work, and over the lab for the paper's studies and benchmarks. Every
//! error exits with status 2 and a message on stderr; a file this tool
//! writes goes to a temporary file renamed over the output, so an output is
//! never half-written (the lab writes its reports itself).
#![cfg_attr(target_arch = "wasm32", allow(unused))]

#[cfg(target_arch = "wasm32")]
fn main() {
    // Native only: on wasm32 the workspace's test run builds an empty program.
}

#[cfg(not(target_arch = "wasm32"))]
mod budget;
#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod tiles;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}
