//! colorsmooth's integration tests, in one binary.

mod cli;
mod hand_computed;
mod neighbors;
mod ply;
mod properties;
mod support;
