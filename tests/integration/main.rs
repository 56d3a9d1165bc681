//! colorsmooth's integration tests, in one binary.
#![cfg(not(target_arch = "wasm32"))]

mod cli;
mod color_space;
mod formats;
mod fuzz_replay;
mod hand_computed;
mod lattice;
mod malformed;
mod neighbors;
mod nothing_lost;
mod ply;
mod properties;
mod support;
