//! colorsmooth's integration tests, in one binary.
#![cfg(not(target_arch = "wasm32"))]

mod color_space;
mod formats;
mod fuzz_replay;
mod hand_computed;
mod hostile;
mod lattice;
mod malformed;
mod nothing_lost;
mod plans;
mod ply;
mod properties;
mod real_lidar;
mod streamed;
mod support;
mod survey;
mod tiles;
