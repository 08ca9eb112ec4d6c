//! The integration tests, one binary: each module is one subject (what was one test file),
//! so that the engine's generic code is compiled once for all of them. Run one subject
//! with a filter: `cargo test --release --test suite body::`.

mod body;
mod channel;
mod command_line;
mod common;
mod kernel;
mod mesh_bodies;
mod mud_dambreaks;
mod numerics;
mod pass_clouds;
mod pass_equivalence;
mod reference_data;
mod reproduce;
mod restart_and_bad_input;
mod rheology;
mod sensors;
mod tank_and_dambreak;
mod terms;
mod three_d;
mod three_d_bodies;
mod three_d_lanes;
mod three_d_runs;
