//! Subcommands of the binary.

pub mod bench;
pub mod check;
pub mod node;
pub mod plan;
pub mod retime;
