//! Subcommands of the binary.

pub mod bench;
pub mod check;
pub mod plan;
pub mod retime;
