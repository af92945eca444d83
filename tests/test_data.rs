//! The tests own their data: every file a test reads is in this repository (`tests/data`, or
//! the bundled `config/`, `urdf/` and `examples/`), so a clone alone runs every test. Here: no
//! test source names the data directory that used to sit beside the checkout.

use std::path::{Path, PathBuf};

/// The old location of the benchmark problems and reference data, beside the checkout.
const OUTSIDE: &str = concat!("..", "/shared");

fn files(dir: &Path, ext: &[&str], out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).flatten() {
        let p = entry.path();
        if p.is_dir() {
            files(&p, ext, out);
        } else if p.extension().and_then(|x| x.to_str()).is_some_and(|x| ext.contains(&x)) {
            out.push(p);
        }
    }
}

/// The file of `mod name;` declared in `parent`.
fn module_file(parent: &Path, name: &str) -> PathBuf {
    let dir = parent.parent().expect("a directory");
    let stem = parent.file_stem().and_then(|s| s.to_str()).expect("a file name");
    let base = if matches!(stem, "mod" | "lib" | "main") { dir.to_path_buf() } else { dir.join(stem) };
    let flat = base.join(format!("{name}.rs"));
    if flat.exists() {
        flat
    } else {
        base.join(name).join("mod.rs")
    }
}

/// The test code of `src/`: files of `#[cfg(test)] mod x;` and everything from the first
/// inline `#[cfg(test)]` to the end of a file (where the `tests` modules are).
fn test_code_in_src(root: &Path) -> Vec<(PathBuf, String)> {
    let mut all = Vec::new();
    files(&root.join("src"), &["rs"], &mut all);
    let mut test_only = Vec::new();
    let mut out = Vec::new();
    for f in &all {
        let text = std::fs::read_to_string(f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let mut tail = None;
        for (i, line) in lines.iter().enumerate() {
            if line.trim() != "#[cfg(test)]" {
                continue;
            }
            let next = lines[i + 1..].iter().map(|l| l.trim()).find(|l| !l.starts_with("#["));
            let decl =
                next.and_then(|l| l.strip_prefix("pub ").or(Some(l))).and_then(|l| l.strip_prefix("mod "));
            match decl.and_then(|d| d.strip_suffix(';')) {
                Some(name) => test_only.push(module_file(f, name.trim())),
                None => tail = tail.or(Some(i)),
            }
        }
        if let Some(i) = tail {
            out.push((f.clone(), lines[i..].join("\n")));
        }
    }
    for f in test_only {
        let text = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        out.push((f, text));
    }
    out
}

#[test]
fn no_test_reads_data_from_beside_the_checkout() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sources = Vec::new();
    files(&root.join("tests"), &["rs", "py", "sh"], &mut sources);
    let data = root.join("tests/data");
    let mut checked: Vec<(PathBuf, String)> = sources
        .into_iter()
        .filter(|p| !p.starts_with(&data))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect();
    checked.extend(test_code_in_src(root));
    assert!(
        checked.iter().any(|(p, _)| p.ends_with("src/geometry/benchmark_tests.rs")),
        "the test modules of src/ were not found"
    );
    let offenders: Vec<String> = checked
        .iter()
        .flat_map(|(p, text)| {
            text.lines()
                .filter(|l| l.contains(OUTSIDE))
                .map(move |l| format!("{}: {}", p.strip_prefix(root).unwrap_or(p).display(), l.trim()))
        })
        .collect();
    println!("{} test sources checked", checked.len());
    assert!(offenders.is_empty(), "test sources name {OUTSIDE} (use tests/data):\n{}", offenders.join("\n"));
}
