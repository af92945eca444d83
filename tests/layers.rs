//! The layers of `src/lib.rs` hold: `.ci/layers.py` finds no upward import in the source, and
//! it does find one planted in a copy of the source (in code, not in a comment).

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the layer check on `src`; returns (success, stderr).
fn check(src: &Path) -> (bool, String) {
    let out = Command::new("python3")
        .arg(repo().join(".ci/layers.py"))
        .args(["--quiet", "--src"])
        .arg(src)
        .output()
        .expect("python3 runs .ci/layers.py");
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// A copy of `src/` with `line` put at the top of `file` (above any test module, which the
/// check skips).
fn planted(name: &str, file: &str, line: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gcs_layers_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&repo().join("src"), &dir);
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, format!("{line}\n{text}")).unwrap();
    dir
}

#[test]
fn no_module_imports_from_a_layer_above_it() {
    let (ok, err) = check(&repo().join("src"));
    assert!(ok, "{err}");
}

#[test]
fn an_upward_import_is_found() {
    let dir = planted("up", "nonlinear/scp.rs", "\n#[allow(unused_imports)]\nuse crate::trajopt::Problem;\n");
    let (ok, err) = check(&dir);
    assert!(!ok, "the planted import went unnoticed");
    assert!(err.contains("nonlinear (layer 3) -> trajopt (layer 5)"), "{err}");
    let dir =
        planted("group", "robot/model.rs", "\nuse crate::{conic::ConicProgram, regions::RegionGraph};\n");
    let (ok, err) = check(&dir);
    assert!(!ok && err.contains("robot (layer 4) -> regions (layer 6)"), "{err}");
}

#[test]
fn a_robot_import_outside_the_adapter_is_found() {
    let dir = planted("adapter", "trajopt/check.rs", "\nuse crate::robot::RobotScene;\n");
    let (ok, err) = check(&dir);
    assert!(!ok && err.contains("trajopt -> robot outside trajopt/robot_adapter.rs"), "{err}");
}

#[test]
fn an_import_in_test_code_is_not_one() {
    let dir = planted("test_code", "nonlinear/scp.rs", "");
    let path = dir.join("nonlinear/scp.rs");
    let text = std::fs::read_to_string(&path).unwrap();
    let at = text.find("#[cfg(test)]\nmod tests {").expect("scp.rs has a test module");
    let (head, tail) = text.split_at(at);
    let tail = tail.replacen("mod tests {", "mod tests {\n    use crate::trajopt::Problem;", 1);
    std::fs::write(&path, format!("{head}{tail}")).unwrap();
    let (ok, err) = check(&dir);
    assert!(ok, "{err}");
}

#[test]
fn an_import_in_a_comment_is_not_one() {
    let dir =
        planted("comment", "nonlinear/scp.rs", "\n// use crate::trajopt::Problem;\n/* crate::ros::Node */\n");
    let (ok, err) = check(&dir);
    assert!(ok, "{err}");
}
