//! Subcommands of the binary.

pub mod bench;
pub mod check;
pub mod node;
pub mod plan;
pub mod regions;
pub mod regions_carve;
mod regions_svg;
pub mod retime;
pub mod robot;
pub mod view;

/// The one-line message of a problem or trajectory file error: read errors name the file
/// themselves, the others get it in front.
pub fn file_error(path: &std::path::Path, e: &gcs_planner::io::ProblemError) -> String {
    match e {
        gcs_planner::io::ProblemError::Read { .. } => e.to_string(),
        _ => format!("{}: {e}", path.display()),
    }
}
