//! End-to-end tests of the `gcs-planner` binary: exit codes, the one-line error on stderr, the
//! files written by `plan` (trajectory, SVG, CSV) and its summary line on success, `check`,
//! `--strict` (`tests/data/design/problem-format.md`, "Exit codes and errors"), and negative
//! numbers in comma-separated option values.
//!
//! Every test runs the real binary on files in its own scratch directory under the system
//! temp dir. Parser-level error messages are covered in detail by `problem_file_errors.rs`;
//! here each bad input is checked through the whole command line.

use serde_json::{json, Value};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Exit codes of `plan` / `check` (`src/cli/plan.rs`).
const EXIT_OK: i32 = 0;
const EXIT_NOT_SOLVED: i32 = 1;
const EXIT_BAD_INPUT: i32 = 2;
const EXIT_OUTPUT: i32 = 3;
const EXIT_CHECK_FAILED: i32 = 4;

/// Cost of the bundled 2-D example found by the convex pipeline (and Drake).
const EXAMPLE_COST: f64 = 16.357;

/// A scratch directory unique to one test of this process; removed when dropped.
struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("gcs_planner_cli_{test}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        Scratch { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Writes `contents` to `name` in the scratch directory and returns its path.
    fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let p = self.path(name);
        std::fs::write(&p, contents).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        p
    }

    /// Writes `v` as pretty JSON to `name`.
    fn write_json(&self, name: &str, v: &Value) -> PathBuf {
        self.write(name, serde_json::to_string_pretty(v).unwrap())
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// What one run of the binary gave.
#[derive(Debug)]
struct Run {
    /// The exit code; `None` when killed by a signal (e.g. a stack overflow).
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

impl Run {
    /// Asserts the exit code (101 would be a panic).
    fn assert_code(&self, expected: i32) -> &Self {
        assert_eq!(
            self.code,
            Some(expected),
            "exit code {:?}, expected {expected}\nstdout: {}\nstderr: {}",
            self.code,
            self.stdout,
            self.stderr
        );
        self
    }

    /// The single line on stderr (a trailing newline is allowed, nothing else).
    fn stderr_line(&self) -> &str {
        let s = self.stderr.strip_suffix('\n').unwrap_or(&self.stderr);
        assert!(!s.is_empty(), "stderr is empty (stdout: {})", self.stdout);
        assert!(!s.contains('\n'), "stderr is not one line:\n{}", self.stderr);
        s
    }

    /// Asserts the single stderr line contains every piece.
    fn stderr_has(&self, pieces: &[&str]) -> &Self {
        let line = self.stderr_line();
        for p in pieces {
            assert!(line.contains(p), "stderr `{line}` lacks `{p}`");
        }
        self
    }

    fn stderr_empty(&self) -> &Self {
        assert!(self.stderr.is_empty(), "unexpected stderr: {}", self.stderr);
        self
    }

    /// Asserts that stderr is `plan`'s summary line of the trajectory file `traj` and nothing
    /// else: solved, and no warning.
    fn stderr_is_summary_of(&self, traj: &Value) -> &Self {
        assert_summary_line(self.stderr_line(), traj);
        self
    }

    /// Asserts that stderr is `plan`'s summary line of `traj` followed by one `warning:` line
    /// holding `pieces`.
    fn stderr_summary_then_warning(&self, traj: &Value, pieces: &[&str]) -> &Self {
        let lines: Vec<&str> = self.stderr.lines().collect();
        assert_eq!(lines.len(), 2, "expected a summary and a warning line:\n{}", self.stderr);
        assert_summary_line(lines[0], traj);
        let warning = lines[1];
        assert!(warning.starts_with("warning:"), "stderr: {}", self.stderr);
        for p in pieces {
            assert!(warning.contains(p), "warning `{warning}` lacks `{p}`");
        }
        self
    }
}

/// Checks `plan`'s summary line (`solved: cost C, duration D s, solve T s, VERDICT`) against
/// the trajectory file it describes: the status, the cost to 4 decimals, the duration to 2 and
/// the solve time (`timing_s.total`) to 3, and the checker's verdict.
fn assert_summary_line(line: &str, traj: &Value) {
    let (status, rest) = line.split_once(": ").unwrap_or_else(|| panic!("no status in `{line}`"));
    assert_eq!(Some(status), traj["status"].as_str(), "status in `{line}`");
    let fields: Vec<&str> = rest.split(", ").collect();
    assert_eq!(fields.len(), 4, "fields of `{line}`");
    let value = |field: &str, key: &str, unit: &str| -> (f64, usize) {
        let text = field
            .strip_prefix(key)
            .and_then(|f| f.strip_suffix(unit))
            .unwrap_or_else(|| panic!("`{field}` is not `{key}…{unit}` in `{line}`"));
        let digits = text.split_once('.').map_or(0, |(_, d)| d.len());
        (text.parse().unwrap_or_else(|_| panic!("`{text}` is not a number in `{line}`")), digits)
    };
    let close = |(printed, digits): (f64, usize), expected: f64, what: &str| {
        let half_unit = 0.5 * 10f64.powi(-(digits as i32));
        assert!(
            (printed - expected).abs() <= half_unit * (1.0 + 1e-9),
            "{what}: `{line}` vs {expected} in the trajectory file"
        );
    };
    let cost = value(fields[0], "cost ", "");
    assert_eq!(cost.1, 4, "cost digits in `{line}`");
    close(cost, num(&traj["cost"], "cost"), "cost");
    let duration = value(fields[1], "duration ", " s");
    assert_eq!(duration.1, 2, "duration digits in `{line}`");
    close(duration, num(&traj["duration"], "duration"), "duration");
    let solve = value(fields[2], "solve ", " s");
    assert_eq!(solve.1, 3, "solve-time digits in `{line}`");
    close(solve, num(&traj["timing_s"]["total"], "timing_s.total"), "solve time");
    let verdict = if traj["check"]["passed"] == true {
        "check passed".to_string()
    } else {
        let n = traj["check"]["violations"].as_array().expect("violations").len();
        format!("check FAILED ({n} violation{})", if n == 1 { "" } else { "s" })
    };
    assert_eq!(fields[3], verdict, "verdict in `{line}`");
}

/// Runs the binary with `args` (tracing left at its default level).
fn run<I, S>(args: I) -> Run
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let out = Command::new(env!("CARGO_BIN_EXE_gcs-planner"))
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .expect("the gcs-planner binary runs");
    Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// `plan PROBLEM --out OUT [extra…]`.
fn plan(problem: &Path, out: &Path, extra: &[&OsStr]) -> Run {
    let mut args: Vec<&OsStr> =
        vec![OsStr::new("plan"), problem.as_os_str(), OsStr::new("--out"), out.as_os_str()];
    args.extend_from_slice(extra);
    run(args)
}

/// `check TRAJ --problem PROBLEM`.
fn check(traj: &Path, problem: &Path) -> Run {
    run([OsStr::new("check"), traj.as_os_str(), OsStr::new("--problem"), problem.as_os_str()])
}

/// A file of this repository.
fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn example_path() -> PathBuf {
    repo("examples/problems/2d_gcs.json")
}

/// The bundled 2-D example problem.
fn example() -> Value {
    read_json(&example_path())
}

fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", p.display()))
}

fn num(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{what} is not a number: {v}"))
}

fn point(v: &Value) -> Vec<f64> {
    v.as_array().unwrap_or_else(|| panic!("not a point: {v}")).iter().map(|x| num(x, "coordinate")).collect()
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: {a:?} vs {b:?}");
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol, "{what}: {a:?} vs {b:?}");
    }
}

/// First and last point of the trajectory (first control point of the first segment, last of the last).
fn endpoints(traj: &Value) -> (Vec<f64>, Vec<f64>) {
    let segs = traj["segments"].as_array().expect("segments");
    let first = point(&segs[0]["control_points"][0]);
    let last_cps = segs[segs.len() - 1]["control_points"].as_array().unwrap();
    (first, point(&last_cps[last_cps.len() - 1]))
}

/// Checks the structure every solved trajectory file must have: format, status, segments back
/// to back from t = 0 with positive durations, `order + 1` control points of dimension `dim`,
/// `path` equal to the segments' regions, `duration` their sum, a passing check.
fn assert_solved_trajectory(traj: &Value, dim: usize, order: usize) {
    assert_eq!(traj["format"], "gcs-planner/trajectory@1");
    assert_eq!(traj["status"], "solved", "{traj}");
    assert!(traj.get("error").is_none(), "a solved trajectory has no error: {}", traj["error"]);
    let segs = traj["segments"].as_array().expect("segments is a list");
    assert!(!segs.is_empty(), "no segments");
    let mut t = 0.0;
    for (i, s) in segs.iter().enumerate() {
        let t_start = num(&s["t_start"], "t_start");
        let h = num(&s["duration"], "duration");
        assert!(h > 0.0, "segments[{i}].duration = {h}");
        assert!((t_start - t).abs() <= 1e-9 * (1.0 + t), "segments[{i}].t_start = {t_start}, expected {t}");
        if i > 0 {
            assert!(t_start > num(&segs[i - 1]["t_start"], "t_start"), "t_start not increasing at {i}");
        }
        t = t_start + h;
        let cps = s["control_points"].as_array().expect("control_points");
        assert_eq!(cps.len(), order + 1, "segments[{i}]: control points");
        assert!(cps.iter().all(|p| point(p).len() == dim), "segments[{i}]: control point dimension");
    }
    assert!((num(&traj["duration"], "duration") - t).abs() <= 1e-9 * (1.0 + t), "duration ≠ sum of segments");
    let path: Vec<Value> = segs.iter().map(|s| json!([s["subgraph"], s["region"]])).collect();
    assert_eq!(traj["path"], Value::Array(path), "path lists the segments' regions");
    assert_eq!(traj["check"]["passed"], true, "check: {}", traj["check"]);
    assert_eq!(traj["check"]["violations"], json!([]));
    let cost = num(&traj["cost"], "cost");
    let lower = num(&traj["relaxation_cost"], "relaxation_cost");
    assert!(lower <= cost + 1e-6 * (1.0 + cost.abs()), "relaxation_cost {lower} > cost {cost}");
    assert!(
        traj["candidates"].as_array().is_some_and(|c| c.iter().any(|c| c["status"] == "solved")),
        "no solved candidate: {}",
        traj["candidates"]
    );
}

/// A trajectory file without its wall-time fields.
fn without_timing(mut v: Value) -> Value {
    let o = v.as_object_mut().expect("trajectory object");
    o.remove("timing_s");
    if let Some(s) = o.get_mut("stats").and_then(Value::as_object_mut) {
        // Every stats entry measured in seconds is a timing, and how much speculative work
        // finished in time to be reused depends on thread timing too.
        s.retain(|k, _| !k.ends_with("_s") && k != "guess_reused" && k != "restrictions_reused");
    }
    if let Some(cs) = o.get_mut("candidates").and_then(Value::as_array_mut) {
        for c in cs {
            c.as_object_mut().expect("candidate object").remove("time_s");
        }
    }
    v
}

// ---------------------------------------------------------------------------------------------
// Success on the bundled example
// ---------------------------------------------------------------------------------------------

#[test]
fn example_solves_with_svg_and_samples() {
    let s = Scratch::new("example_solves");
    let (out, svg, csv) = (s.path("traj.json"), s.path("scene.svg"), s.path("samples.csv"));
    let r = plan(
        &example_path(),
        &out,
        &[
            OsStr::new("--svg"),
            svg.as_os_str(),
            OsStr::new("--samples"),
            OsStr::new("0.1"),
            OsStr::new("--csv"),
            csv.as_os_str(),
        ],
    );
    r.assert_code(EXIT_OK);

    let traj = read_json(&out);
    r.stderr_is_summary_of(&traj);
    assert_solved_trajectory(&traj, 2, 6);
    let cost = num(&traj["cost"], "cost");
    assert!(cost <= EXAMPLE_COST * 1.005, "cost {cost} is more than 0.5 % above {EXAMPLE_COST}");
    assert!(cost > 10.0, "cost {cost} is implausibly low");
    let path = traj["path"].as_array().unwrap();
    assert_eq!(path.first(), Some(&json!(["main", 0])), "starts in region 0");
    assert_eq!(path.last(), Some(&json!(["main", 11])), "ends in region 11");
    let (a, b) = endpoints(&traj);
    assert_close(&a, &[0.2, 0.2], 1e-6, "start");
    assert_close(&b, &[4.8, 4.8], 1e-6, "goal");

    let svg_text = std::fs::read_to_string(&svg).expect("the SVG was written");
    assert!(svg_text.contains("<svg"), "not an SVG: {}", &svg_text[..svg_text.len().min(200)]);
    assert!(svg_text.trim_end().ends_with("</svg>"), "SVG not closed");

    let duration = num(&traj["duration"], "duration");
    let text = std::fs::read_to_string(&csv).expect("the CSV was written");
    let mut lines = text.lines();
    let header = lines.next().expect("a header");
    assert!(header.starts_with("t,"), "header {header}");
    assert_eq!(header, "t,q0,q1,v0,v1,a0,a1");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',').map(|x| x.parse::<f64>().unwrap_or_else(|_| panic!("bad CSV row {l}"))).collect()
        })
        .collect();
    let expected_rows = duration / 0.1 + 1.0;
    assert!(
        (rows.len() as f64 - expected_rows).abs() <= 1.0,
        "{} rows for duration {duration}, expected about {expected_rows}",
        rows.len()
    );
    assert!(rows.iter().all(|r| r.len() == 7), "every row has 7 fields");
    assert_eq!(rows[0][0], 0.0, "first t");
    assert!((rows[1][0] - 0.1).abs() < 1e-12, "second t = {}", rows[1][0]);
    assert!((rows[rows.len() - 1][0] - duration).abs() < 1e-9, "last t = {}", rows[rows.len() - 1][0]);
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "t increasing");
    assert_close(&rows[0][1..3], &[0.2, 0.2], 1e-6, "q(0)");
    assert_close(&rows[rows.len() - 1][1..3], &[4.8, 4.8], 1e-6, "q(end)");
    for r in &rows {
        assert!(r[3].abs() <= 2.0 + 1e-6 && r[4].abs() <= 2.0 + 1e-6, "velocity bound |v| ≤ 2 broken: {r:?}");
    }
}

#[test]
fn example_is_deterministic() {
    let s = Scratch::new("deterministic");
    let (a, b) = (s.path("a.json"), s.path("b.json"));
    plan(&example_path(), &a, &[]).assert_code(EXIT_OK);
    plan(&example_path(), &b, &[]).assert_code(EXIT_OK);
    let (ta, tb) = (read_json(&a), read_json(&b));
    assert_eq!(num(&ta["cost"], "cost").to_bits(), num(&tb["cost"], "cost").to_bits(), "cost differs");
    assert_eq!(ta["path"], tb["path"]);
    assert_eq!(ta["segments"], tb["segments"]);
    assert_eq!(without_timing(ta), without_timing(tb), "trajectory files differ beyond timing fields");
}

#[test]
fn plan_without_out_prints_the_trajectory() {
    let r = run([OsStr::new("plan"), example_path().as_os_str()]);
    r.assert_code(EXIT_OK);
    let traj: Value = serde_json::from_str(&r.stdout).expect("stdout is the trajectory JSON");
    assert_solved_trajectory(&traj, 2, 6);
    // The summary goes to stderr, so stdout stays the trajectory alone.
    r.stderr_is_summary_of(&traj);
}

#[test]
fn plan_prints_one_summary_line_on_success() {
    let s = Scratch::new("summary_line");
    let out = s.path("traj.json");
    let r = plan(&example_path(), &out, &[]);
    r.assert_code(EXIT_OK);
    assert!(r.stdout.is_empty(), "stdout with --out: {}", r.stdout);
    let traj = read_json(&out);
    assert_solved_trajectory(&traj, 2, 6);
    let line = r.stderr_line();
    assert!(line.starts_with("solved: cost "), "summary: {line}");
    assert!(line.ends_with(", check passed"), "summary: {line}");
    let cost = format!("cost {:.4}, ", num(&traj["cost"], "cost"));
    assert!(line.contains(&cost), "summary `{line}` lacks `{cost}`");
    let duration = format!("duration {:.2} s, ", num(&traj["duration"], "duration"));
    assert!(line.contains(&duration), "summary `{line}` lacks `{duration}`");
    assert!(line.contains(" s, solve "), "summary: {line}");
    r.stderr_is_summary_of(&traj);
}

// ---------------------------------------------------------------------------------------------
// YAML input
// ---------------------------------------------------------------------------------------------

/// Two overlapping boxes; the straight line from start to goal crosses the overlap, so the
/// optimum is that line at the velocity limit: time 1.6 s + length √(1.6² + 1.3²).
const TWO_BOXES_YAML: &str = r#"# two overlapping boxes
format: gcs-planner/problem@1
dimension: 2
subgraphs:
  - name: start
    order: 0
    regions:
      - point: [0.2, 0.5]
  - name: free
    order: 3
    h_min: 1.0e-3
    h_max: 10
    regions:
      - { lb: [0, 0], ub: [1, 1] }
      - lb: [0.8, 0.8]
        ub: [2, 2]
    costs: { time: 1.0, path_length: 1.0 }
    velocity_bounds: { lb: [-1, -1], ub: [1, 1] }
  - name: goal
    order: 0
    regions:
      - point: [1.8, 1.8]
connections:
  - { from: start, to: free }
  - from: free
    to: goal
source: start
target: goal
solver:
  nonlinear: false
  seed: 3
"#;

#[test]
fn yaml_problem_solves() {
    let s = Scratch::new("yaml_solves");
    let expected_cost = 1.6 + (1.6f64 * 1.6 + 1.3 * 1.3).sqrt();
    let mut costs = Vec::new();
    // `.yaml`, `.yml`, and no known extension (sniffed).
    for name in ["two.yaml", "two.yml", "two.problem"] {
        let p = s.write(name, TWO_BOXES_YAML);
        let out = s.path(&format!("{name}.traj.json"));
        let r = plan(&p, &out, &[]);
        r.assert_code(EXIT_OK);
        let traj = read_json(&out);
        r.stderr_is_summary_of(&traj);
        assert_solved_trajectory(&traj, 2, 3);
        assert_eq!(traj["path"], json!([["free", 0], ["free", 1]]), "{name}");
        let (a, b) = endpoints(&traj);
        assert_close(&a, &[0.2, 0.5], 1e-6, "start");
        assert_close(&b, &[1.8, 1.8], 1e-6, "goal");
        let cost = num(&traj["cost"], "cost");
        assert!((cost - expected_cost).abs() < 1e-4, "{name}: cost {cost}, expected {expected_cost}");
        assert!((num(&traj["duration"], "duration") - 1.6).abs() < 1e-4, "{name}: duration");
        costs.push(cost);
        check(&out, &p).assert_code(EXIT_OK);
    }
    assert!(costs.windows(2).all(|w| w[0] == w[1]), "same problem, different costs: {costs:?}");
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit 2, one line naming the field and value
// ---------------------------------------------------------------------------------------------

/// Runs `plan` on `file` (already written), expects exit 2 and one stderr line with `pieces`;
/// a trajectory file, if one is written at all, must not claim success.
fn expect_bad_input(s: &Scratch, file: &Path, pieces: &[&str]) -> String {
    let out = s.path("bad_input.traj.json");
    let r = plan(file, &out, &[]);
    r.assert_code(EXIT_BAD_INPUT).stderr_has(pieces);
    assert!(r.stdout.is_empty(), "stdout: {}", r.stdout);
    if out.exists() {
        let t = read_json(&out);
        assert_ne!(t["status"], "solved", "a trajectory file claiming success for bad input");
        assert!(t["error"].is_string(), "trajectory file without error: {t}");
    }
    r.stderr_line().to_string()
}

/// The example with `edit` applied, written to `name`, through [`expect_bad_input`].
fn bad_example(test: &str, edit: impl FnOnce(&mut Value), pieces: &[&str]) -> String {
    let s = Scratch::new(test);
    let mut v = example();
    edit(&mut v);
    let p = s.write_json("problem.json", &v);
    expect_bad_input(&s, &p, pieces)
}

#[test]
fn bad_malformed_json() {
    let s = Scratch::new("bad_malformed");
    let text = std::fs::read_to_string(example_path()).unwrap();
    let broken = text.replacen("\"dimension\": 2,", "\"dimension\": 2,,", 1);
    assert_ne!(broken, text, "the example changed; fix the mutation");
    let p = s.write("problem.json", broken);
    // The second comma is on line 3 of the example.
    expect_bad_input(&s, &p, &["problem.json", "line 3 column", "key must be a string"]);
}

#[test]
fn bad_truncated_json() {
    let s = Scratch::new("bad_truncated");
    let text = std::fs::read_to_string(example_path()).unwrap();
    let p = s.write("problem.json", &text[..text.len() / 2]);
    expect_bad_input(&s, &p, &["problem.json", "subgraphs[1].regions[", "EOF while parsing"]);
}

#[test]
fn bad_nan_in_yaml() {
    let s = Scratch::new("bad_nan");
    let yaml = TWO_BOXES_YAML.replace("ub: [2, 2]", "ub: [2, .nan]");
    assert_ne!(yaml, TWO_BOXES_YAML);
    let p = s.write("problem.yaml", yaml);
    expect_bad_input(&s, &p, &["subgraphs[1].regions[1].ub[1]", "NaN", "not a finite number"]);
}

#[test]
fn bad_wrong_dimension() {
    let line = bad_example(
        "bad_dimension",
        |v| v["subgraphs"][0]["regions"][0]["point"] = json!([0.2, 0.2, 0.0]),
        &["subgraphs[0].regions[0].point", "has 3 entries, expected 2"],
    );
    assert!(line.ends_with("subgraphs[0].regions[0].point: has 3 entries, expected 2 (dimension)"), "{line}");
}

#[test]
fn bad_unknown_top_level_key() {
    bad_example("bad_top_key", |v| v["colour"] = json!("red"), &["colour", "unknown field `colour`"]);
}

#[test]
fn bad_unknown_key_in_region() {
    bad_example(
        "bad_region_key",
        |v| v["subgraphs"][1]["regions"][2]["radius"] = json!(1),
        &["subgraphs[1].regions[2].radius", "unknown field `radius`"],
    );
}

#[test]
fn bad_unknown_subgraph_in_connection() {
    bad_example(
        "bad_connection",
        |v| v["connections"][1]["from"] = json!("mian"),
        &["connections[1].from: unknown subgraph `mian` (known: source, main, target)"],
    );
}

#[test]
fn bad_empty_regions() {
    bad_example(
        "bad_empty_regions",
        |v| v["subgraphs"][1]["regions"] = json!([]),
        &["subgraphs[1].regions", "is empty"],
    );
}

#[test]
fn bad_swapped_box_bounds() {
    bad_example(
        "bad_swapped",
        |v| v["subgraphs"][1]["regions"][3] = json!({ "lb": [2.4, 2.2], "ub": [1.4, 2.8] }),
        &["subgraphs[1].regions[3]: lb[0]=2.4 > ub[0]=1.4"],
    );
}

#[test]
fn bad_missing_file() {
    let s = Scratch::new("bad_missing");
    expect_bad_input(&s, &s.path("nope.json"), &["nope.json", "No such file"]);
}

#[test]
fn bad_directory_instead_of_file() {
    let s = Scratch::new("bad_directory");
    let d = s.path("dir.json");
    std::fs::create_dir(&d).unwrap();
    expect_bad_input(&s, &d, &["dir.json", "directory"]);
}

#[test]
fn bad_empty_file() {
    let s = Scratch::new("bad_empty_file");
    let p = s.write("empty.json", "");
    expect_bad_input(&s, &p, &["empty.json", "EOF"]);
    let p = s.write("empty.yaml", "");
    expect_bad_input(&s, &p, &["empty.yaml", "missing field `format`"]);
}

#[test]
fn bad_binary_garbage() {
    let s = Scratch::new("bad_garbage");
    let bytes: Vec<u8> = (0..512u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8 | 0x80).collect();
    for name in ["garbage.json", "garbage.bin"] {
        let p = s.write(name, &bytes);
        expect_bad_input(&s, &p, &[name, "UTF-8"]);
    }
    // Valid UTF-8 that is neither JSON nor a problem: NUL bytes, a list.
    let p = s.write("nul.json", [0u8; 16]);
    expect_bad_input(&s, &p, &["nul.json", "JSON"]);
    let p = s.write("list.yaml", "- 1\n- 2\n");
    expect_bad_input(&s, &p, &["list.yaml", "YAML", "invalid type"]);
}

// ---------------------------------------------------------------------------------------------
// Not solvable: exit 1, "infeasible…" on stderr, the trajectory file still written
// ---------------------------------------------------------------------------------------------

/// Plans `problem`, expects exit 1, one stderr line starting with "infeasible" and holding
/// `pieces`, and a trajectory file with status "infeasible" and the same error.
fn expect_infeasible(test: &str, problem: &Value, pieces: &[&str]) {
    let s = Scratch::new(test);
    let p = s.write_json("problem.json", problem);
    let out = s.path("traj.json");
    let r = plan(&p, &out, &[]);
    r.assert_code(EXIT_NOT_SOLVED).stderr_has(pieces);
    let line = r.stderr_line();
    assert!(line.starts_with("infeasible"), "stderr: {line}");
    let traj = read_json(&out);
    assert_eq!(traj["format"], "gcs-planner/trajectory@1");
    assert_eq!(traj["status"], "infeasible");
    assert_eq!(traj["error"].as_str(), Some(line), "error field vs stderr");
    assert_eq!(traj["segments"], json!([]));
    assert_eq!(traj["path"], json!([]));
    assert!(traj["cost"].is_null(), "cost of an infeasible plan: {}", traj["cost"]);
    // Without --out the same file goes to stdout.
    let r = run([OsStr::new("plan"), p.as_os_str()]);
    r.assert_code(EXIT_NOT_SOLVED);
    let printed: Value = serde_json::from_str(&r.stdout).expect("stdout is the trajectory JSON");
    assert_eq!(printed["status"], "infeasible");
    assert_eq!(printed["error"], traj["error"]);
}

#[test]
fn infeasible_start_inside_an_obstacle() {
    let mut v = example();
    v["subgraphs"][0]["regions"][0]["point"] = json!([0.7, 0.2]);
    expect_infeasible("infeasible_start", &v, &["source", "no edge can leave"]);
}

/// Two disjoint boxes in one subgraph, start in the first, goal in the second.
fn disjoint_boxes() -> Value {
    json!({
        "format": "gcs-planner/problem@1",
        "dimension": 2,
        "subgraphs": [
            { "name": "s", "order": 0, "regions": [ { "point": [0.5, 0.5] } ] },
            { "name": "m", "order": 3,
              "regions": [ { "lb": [0, 0], "ub": [1, 1] }, { "lb": [2, 0], "ub": [3, 1] } ],
              "costs": { "time": 1.0 } },
            { "name": "t", "order": 0, "regions": [ { "point": [2.5, 0.5] } ] }
        ],
        "connections": [ { "from": "s", "to": "m" }, { "from": "m", "to": "t" } ],
        "source": "s",
        "target": "t"
    })
}

#[test]
fn infeasible_no_path_between_disjoint_boxes() {
    expect_infeasible("infeasible_disjoint", &disjoint_boxes(), &["no path from source to target"]);
}

#[test]
fn infeasible_timing() {
    // 0.8 per axis at |v| ≤ 1 needs 0.8 s, but one segment may last at most 0.01 s.
    let v = json!({
        "format": "gcs-planner/problem@1",
        "dimension": 2,
        "subgraphs": [
            { "name": "s", "order": 0, "regions": [ { "point": [0.1, 0.1] } ] },
            { "name": "m", "order": 3, "h_min": 1e-6, "h_max": 0.01,
              "regions": [ { "lb": [0, 0], "ub": [1, 1] } ],
              "costs": { "time": 1.0 },
              "velocity_bounds": { "lb": [-1, -1], "ub": [1, 1] } },
            { "name": "t", "order": 0, "regions": [ { "point": [0.9, 0.9] } ] }
        ],
        "connections": [ { "from": "s", "to": "m" }, { "from": "m", "to": "t" } ],
        "source": "s",
        "target": "t"
    });
    expect_infeasible("infeasible_timing", &v, &["infeasible"]);
    // Control: with a long enough h_max the same problem solves in 0.8 s.
    let mut ok = v.clone();
    ok["subgraphs"][1]["h_max"] = json!(2.0);
    let s = Scratch::new("infeasible_timing_control");
    let out = s.path("traj.json");
    plan(&s.write_json("problem.json", &ok), &out, &[]).assert_code(EXIT_OK);
    let traj = read_json(&out);
    assert_solved_trajectory(&traj, 2, 3);
    assert!((num(&traj["duration"], "duration") - 0.8).abs() < 1e-4, "duration {}", traj["duration"]);
}

// ---------------------------------------------------------------------------------------------
// Command-line values and output errors
// ---------------------------------------------------------------------------------------------

#[test]
fn samples_must_be_positive_and_finite() {
    let s = Scratch::new("samples_values");
    let out = s.path("traj.json");
    let csv = s.path("s.csv");
    for dt in ["nan", "NaN", "inf", "0"] {
        let r = plan(
            &example_path(),
            &out,
            &[OsStr::new("--samples"), OsStr::new(dt), OsStr::new("--csv"), csv.as_os_str()],
        );
        r.assert_code(EXIT_BAD_INPUT).stderr_has(&["--samples", "not a positive number"]);
        assert!(!csv.exists(), "--samples {dt}: CSV written");
    }
    let r = plan(&example_path(), &out, &[OsStr::new("--samples=-1")]);
    r.assert_code(EXIT_BAD_INPUT).stderr_has(&["--samples: -1 is not a positive number of seconds"]);
    assert!(!out.exists(), "a trajectory was planned despite a bad --samples");
}

#[test]
fn samples_negative_as_separate_argument() {
    // `--samples -1` (two arguments) must be read as the value -1 and rejected by name.
    let s = Scratch::new("samples_negative");
    let out = s.path("traj.json");
    let r = plan(&example_path(), &out, &[OsStr::new("--samples"), OsStr::new("-1")]);
    r.assert_code(EXIT_BAD_INPUT);
    assert!(r.stderr.contains("--samples"), "stderr does not name --samples:\n{}", r.stderr);
}

#[test]
fn output_in_missing_directory() {
    let s = Scratch::new("output_errors");
    let missing = s.path("no/such/dir");
    let out = missing.join("traj.json");
    plan(&example_path(), &out, &[]).assert_code(EXIT_OUTPUT).stderr_has(&["no/such/dir/traj.json"]);
    // Likewise for the SVG and the CSV (the trajectory itself goes to a good place).
    let good = s.path("traj.json");
    let svg = missing.join("scene.svg");
    plan(&example_path(), &good, &[OsStr::new("--svg"), svg.as_os_str()])
        .assert_code(EXIT_OUTPUT)
        .stderr_has(&["scene.svg"]);
    let csv = missing.join("samples.csv");
    plan(
        &example_path(),
        &good,
        &[OsStr::new("--samples"), OsStr::new("0.1"), OsStr::new("--csv"), csv.as_os_str()],
    )
    .assert_code(EXIT_OUTPUT)
    .stderr_has(&["samples.csv"]);
}

// ---------------------------------------------------------------------------------------------
// Negative numbers in comma-separated lists
// ---------------------------------------------------------------------------------------------

/// A configuration of the bundled iiwa with negative coordinates, as given and as numbers.
const NEGATIVE_Q: &str = "-0.5,0.3,0,-1.8,0,1,1.57";
const NEGATIVE_Q_VALUES: [f64; 7] = [-0.5, 0.3, 0.0, -1.8, 0.0, 1.0, 1.57];

#[test]
fn robot_check_takes_negative_coordinates() {
    let urdf = repo("urdf/iiwa14.urdf");
    let robot_check = [OsStr::new("robot"), OsStr::new("check"), OsStr::new("--urdf"), urdf.as_os_str()];
    let joined = format!("--q={NEGATIVE_Q}");
    let runs = [
        // `--q -0.5,…`: the list is one argument, even when it starts with a minus sign.
        run(robot_check.into_iter().chain([OsStr::new("--q"), OsStr::new(NEGATIVE_Q)])),
        // `--q=-0.5,…`.
        run(robot_check.into_iter().chain([OsStr::new(&joined)])),
        // `--q` first: the list takes exactly one argument, so `--urdf` is still an option.
        run([OsStr::new("robot"), OsStr::new("check"), OsStr::new("--q"), OsStr::new(NEGATIVE_Q)]
            .into_iter()
            .chain([OsStr::new("--urdf"), urdf.as_os_str()])),
    ];
    for r in &runs {
        r.assert_code(EXIT_OK).stderr_empty();
        let v: Value = serde_json::from_str(&r.stdout).expect("robot check prints JSON");
        assert_eq!(point(&v["q"]), NEGATIVE_Q_VALUES, "{}", v["q"]);
        assert_eq!(v["robot"], "iiwa14", "{}", v["robot"]);
        assert!(v["link_poses"].as_object().is_some_and(|l| !l.is_empty()), "no link poses");
    }
    assert_eq!(runs[0].stdout, runs[1].stdout, "`--q X` and `--q=X` differ");
    assert_eq!(runs[0].stdout, runs[2].stdout, "the position of `--q` matters");
    // A negative list of the wrong length reaches the model's own check.
    run(robot_check.into_iter().chain([OsStr::new("--q"), OsStr::new("-0.5,0.3")]))
        .assert_code(EXIT_BAD_INPUT)
        .stderr_has(&["2 values given", "7 coordinates"]);
}

#[test]
fn regions_show_takes_negative_coordinates() {
    let s = Scratch::new("regions_show_negative");
    let (regions, svg) = (repo("config/iiwa_regions.json"), s.path("slice.svg"));
    let show = [OsStr::new("regions"), OsStr::new("show"), regions.as_os_str(), OsStr::new("--svg")];
    let joined = format!("--at={NEGATIVE_Q}");
    for at in [vec![OsStr::new("--at"), OsStr::new(NEGATIVE_Q)], vec![OsStr::new(&joined)]] {
        let _ = std::fs::remove_file(&svg);
        run(show.into_iter().chain([svg.as_os_str()]).chain(at)).assert_code(EXIT_OK);
        let text = std::fs::read_to_string(&svg).expect("the SVG was written");
        assert!(text.trim_end().ends_with("</svg>"), "SVG not closed");
    }
    // The values are parsed and then counted: 2 for 7 coordinates is an error about `--at`.
    run(show.into_iter().chain([svg.as_os_str(), OsStr::new("--at"), OsStr::new("-0.5,0.3")]))
        .assert_code(EXIT_BAD_INPUT)
        .stderr_has(&["--at", "2 values for 7 coordinates"]);
    // `--dims` takes indices: a negative one is an invalid value of `--dims`, not an unknown option.
    run(show.into_iter().chain([svg.as_os_str(), OsStr::new("--dims"), OsStr::new("-1,0")]))
        .assert_code(EXIT_BAD_INPUT)
        .stderr_has(&["--dims", "-1"]);
}

// ---------------------------------------------------------------------------------------------
// check
// ---------------------------------------------------------------------------------------------

/// Plans the example into `name` in `s`.
fn planned_example(s: &Scratch, name: &str) -> PathBuf {
    let out = s.path(name);
    plan(&example_path(), &out, &[]).assert_code(EXIT_OK);
    out
}

#[test]
fn check_accepts_a_planned_trajectory() {
    let s = Scratch::new("check_accepts");
    let traj = planned_example(&s, "traj.json");
    let r = check(&traj, &example_path());
    r.assert_code(EXIT_OK).stderr_empty();
    let v: Value = serde_json::from_str(&r.stdout).expect("check prints JSON");
    assert_eq!(v["passed"], true, "{v}");
    assert_eq!(v["violations"], json!([]));
    assert!(num(&v["metrics"]["region_violation"], "region_violation") <= 1e-6, "{v}");
}

#[test]
fn check_rejects_a_control_point_outside_its_region() {
    let s = Scratch::new("check_corrupt");
    let traj = planned_example(&s, "traj.json");
    let mut v = read_json(&traj);
    assert_eq!(v["segments"][0]["region"], 0);
    // Region 0 of `main` is 0 ≤ x ≤ 0.4; push an inner control point to x + 1.
    let x = &mut v["segments"][0]["control_points"][3][0];
    *x = json!(num(x, "x") + 1.0);
    let bad = s.write_json("corrupt.json", &v);
    let r = check(&bad, &example_path());
    r.assert_code(EXIT_NOT_SOLVED).stderr_has(&["check failed", "segment 0", "outside region 0 of 'main'"]);
    let report: Value = serde_json::from_str(&r.stdout).expect("check prints JSON");
    assert_eq!(report["passed"], false);
    let violations = report["violations"].as_array().unwrap();
    assert!(
        violations
            .iter()
            .any(|m| m.as_str().is_some_and(|m| m.contains("control point") && m.contains("region 0"))),
        "{violations:?}"
    );
    assert!(num(&report["metrics"]["region_violation"], "region_violation") > 0.5, "{report}");
}

#[test]
fn check_rejects_unknown_keys_and_mismatched_problems() {
    let s = Scratch::new("check_unknown_key");
    let traj = planned_example(&s, "traj.json");
    let mut v = read_json(&traj);
    v["colour"] = json!("red");
    let bad = s.write_json("top.json", &v);
    let r = check(&bad, &example_path());
    r.assert_code(EXIT_BAD_INPUT).stderr_has(&["top.json", "colour", "unknown field"]);
    assert!(r.stdout.is_empty(), "stdout: {}", r.stdout);

    let mut v = read_json(&traj);
    v["segments"][1]["colour"] = json!("red");
    let bad = s.write_json("segment.json", &v);
    check(&bad, &example_path())
        .assert_code(EXIT_BAD_INPUT)
        .stderr_has(&["segments[1].colour", "unknown field"]);

    // The example's trajectory against another problem: its subgraph `main` does not exist there.
    let other = s.write("two.yaml", TWO_BOXES_YAML);
    check(&traj, &other)
        .assert_code(EXIT_BAD_INPUT)
        .stderr_has(&["segments[0].subgraph", "unknown subgraph `main`"]);
    // A problem file given as the trajectory.
    check(&example_path(), &example_path()).assert_code(EXIT_BAD_INPUT).stderr_has(&["format"]);
    // A missing trajectory file.
    check(&s.path("nope.json"), &example_path()).assert_code(EXIT_BAD_INPUT).stderr_has(&["nope.json"]);
}

#[test]
fn check_rejects_an_infeasible_result() {
    let s = Scratch::new("check_infeasible");
    let p = s.write_json("problem.json", &disjoint_boxes());
    let out = s.path("traj.json");
    plan(&p, &out, &[]).assert_code(EXIT_NOT_SOLVED);
    let r = check(&out, &p);
    r.assert_code(EXIT_NOT_SOLVED).stderr_has(&["no segments"]);
    let report: Value = serde_json::from_str(&r.stdout).expect("check prints JSON");
    assert_eq!(report["passed"], false);
}

// ---------------------------------------------------------------------------------------------
// --strict
// ---------------------------------------------------------------------------------------------

/// A rest-to-rest move with |q̈| ≤ 1 and a derivative-bound surrogate with characteristic time
/// `h0`. The surrogate `r'' ∈ h0·h·[-1, 1]` equals the true bound `r'' ∈ h²·[-1, 1]` only at
/// h = h0: it is conservative for h ≥ h0 and too loose for h < h0.
fn acceleration_problem(h0: f64) -> Value {
    json!({
        "format": "gcs-planner/problem@1",
        "dimension": 2,
        "subgraphs": [
            { "name": "s", "order": 0, "regions": [ { "point": [0.1, 0.1] } ] },
            { "name": "m", "order": 5,
              "regions": [ { "lb": [0, 0], "ub": [1, 1] } ],
              "costs": { "time": 1.0 },
              "velocity_bounds": { "lb": [-1, -1], "ub": [1, 1] },
              "derivative_bounds": [ { "order": 2, "lb": [-1, -1], "ub": [1, 1], "h0": h0 } ] },
            { "name": "t", "order": 0, "regions": [ { "point": [0.9, 0.9] } ] }
        ],
        "connections": [
            { "from": "s", "to": "m", "zero_derivatives": 1 },
            { "from": "m", "to": "t", "zero_derivatives": 1 }
        ],
        "source": "s",
        "target": "t",
        "solver": { "nonlinear": false }
    })
}

#[test]
fn strict_turns_a_checker_rejection_into_exit_4() {
    let s = Scratch::new("strict");
    // h0 = 10 s: the surrogate allows accelerations far above 1 on a short segment.
    let p = s.write_json("loose.json", &acceleration_problem(10.0));
    let out = s.path("traj.json");

    let r = plan(&p, &out, &[]);
    r.assert_code(EXIT_OK);
    let traj = read_json(&out);
    r.stderr_summary_then_warning(&traj, &["derivative2", "exceeds its bound"]);
    assert_eq!(traj["status"], "solved");
    assert_eq!(traj["check"]["passed"], false, "{}", traj["check"]);
    let excess = num(&traj["check"]["metrics"]["derivative2_bound_excess_rel"], "excess");
    assert!(excess > 0.5, "acceleration excess {excess}");
    // Rest to rest over 0.8 at |q̈| ≤ 1 takes at least 2·√0.8 ≈ 1.79 s; this one is faster.
    assert!(num(&traj["duration"], "duration") < 1.7, "duration {}", traj["duration"]);
    check(&out, &p).assert_code(EXIT_NOT_SOLVED).stderr_has(&["derivative2"]);

    std::fs::remove_file(&out).unwrap();
    let r = plan(&p, &out, &[OsStr::new("--strict")]);
    r.assert_code(EXIT_CHECK_FAILED);
    let traj = read_json(&out);
    r.stderr_summary_then_warning(&traj, &["derivative2"]);
    assert_eq!(traj["check"]["passed"], false, "the trajectory is still written");

    // Control: h0 = 1 s is conservative here (the segment is longer than 1 s), so --strict passes.
    let p = s.write_json("tight.json", &acceleration_problem(1.0));
    let r = plan(&p, &out, &[OsStr::new("--strict")]);
    r.assert_code(EXIT_OK);
    let traj = read_json(&out);
    r.stderr_is_summary_of(&traj);
    assert_solved_trajectory(&traj, 2, 5);
    let h = num(&traj["duration"], "duration");
    assert!(h >= 2.0 * 0.8f64.sqrt() - 1e-6, "duration {h} is below the rest-to-rest minimum");
}

/// `bench PROBLEM --reps REPS --json OUT` on the bundled example.
fn bench_json(reps: &str, out: &Path) -> Run {
    run([OsStr::new("bench"), example_path().as_os_str(), OsStr::new("--reps"), OsStr::new(reps)]
        .into_iter()
        .chain([OsStr::new("--json"), out.as_os_str()]))
}

#[test]
fn bench_writes_every_repetition_as_json() {
    let s = Scratch::new("bench_json");
    let out = s.path("bench.json");
    let r = bench_json("3", &out);
    r.assert_code(EXIT_OK);
    assert!(r.stdout.contains("| 2d_gcs |"), "stdout: {}", r.stdout);
    let v = read_json(&out);
    let rows = v.as_array().expect("an array");
    assert_eq!(rows.len(), 1, "{v}");
    assert_eq!(rows[0]["problem"], "2d_gcs");
    assert_eq!(rows[0]["status"], "solved");
    assert!((num(&rows[0]["cost"], "cost") - EXAMPLE_COST).abs() < 1e-3, "{v}");
    let totals = rows[0]["totals_s"].as_array().expect("totals");
    assert_eq!(totals.len(), 3, "{v}");
    assert!(totals.iter().all(|t| t.as_f64().is_some_and(|t| t > 0.0)), "{v}");

    // An unwritable JSON path is an error after the table.
    bench_json("1", &s.path("missing/dir/bench.json"))
        .assert_code(EXIT_BAD_INPUT)
        .stderr_has(&["cannot write"]);
}

#[test]
fn argument_errors_are_one_line_that_names_the_argument() {
    let missing = run(["view"]);
    assert_eq!(missing.code, Some(2), "{}", missing.stderr);
    let line = missing.stderr.trim();
    assert_eq!(line.lines().count(), 1, "{line}");
    assert!(line.contains("<PROBLEM>") && line.contains("--out"), "{line}");
    let unknown = run(["plan", "--bogus"]);
    assert_eq!(unknown.code, Some(2));
    assert!(
        unknown.stderr.trim().lines().count() == 1 && unknown.stderr.contains("--bogus"),
        "{}",
        unknown.stderr
    );
}
