//! Problem files (format 1): every bad input gives a one-line error naming the field and value;
//! every benchmark parses; YAML and JSON of the same problem agree.

use gcs_planner::geometry::ConvexSet;
use gcs_planner::io::{parse_problem_str, read_problem_file, FileFormat, ProblemError};
use gcs_planner::trajopt::{EdgeRule, Obstacle, Problem};
use serde_json::{json, Value};
use std::path::Path;

/// A small valid problem: subgraphs[1].regions[3] is a box.
fn base() -> Value {
    json!({
        "format": "gcs-planner/problem@1",
        "dimension": 2,
        "subgraphs": [
            { "name": "source", "order": 0, "regions": [ { "point": [0.5, 0.5] } ] },
            { "name": "main", "order": 3, "h_min": 1e-6, "h_max": 20,
              "regions": [
                { "lb": [0, 0], "ub": [1, 1] },
                { "vertices": [[1, 0], [2, 0], [2, 1], [1, 1]] },
                { "A": [[1, 0], [-1, 0], [0, 1], [0, -1]], "b": [3, -2, 1, 0] },
                { "lb": [3, 0], "ub": [4, 1] }
              ],
              "costs": { "time": 1.0, "path_length": 1.0,
                         "derivative_regularization": [ { "order": 2, "weight": 0.01 } ] },
              "velocity_bounds": { "lb": [-2, -2], "ub": [2, 2] },
              "derivative_bounds": [ { "order": 2, "lb": [-1, -1], "ub": [1, 1] } ],
              "continuity_order": 1 },
            { "name": "target", "order": 0, "regions": [ { "point": [3.5, 0.5] } ] }
        ],
        "connections": [
            { "from": "source", "to": "main", "zero_derivatives": 1 },
            { "from": "main", "to": "target", "zero_derivatives": 1,
              "subspace": { "lb": [3, 0], "ub": [4, 1] },
              "velocity_bounds": { "lb": [-0.1, -0.1], "ub": [0.1, 0.1] } }
        ],
        "source": "source",
        "target": "target",
        "obstacles": [ { "center": [2.5, 0.5], "radius": 0.1 },
                       { "vertices": [[1.4, 0.4], [1.6, 0.4], [1.6, 0.6]] } ],
        "min_distance": 0.05,
        "sample_step": 0.1,
        "solver": { "nonlinear": false, "max_rounded_paths": 3, "seed": 7, "time_limit_s": 10.0 }
    })
}

/// Parses `v` as JSON text.
fn parse(v: &Value) -> Result<Problem, ProblemError> {
    parse_problem_str(&v.to_string(), FileFormat::Json)
}

/// The error message of `v`, checked to be one line.
fn err(v: &Value) -> String {
    err_text(&v.to_string(), FileFormat::Json)
}

/// The error message of `text`, checked to be one line.
fn err_text(text: &str, format: FileFormat) -> String {
    match parse_problem_str(text, format) {
        Ok(_) => panic!("expected an error for {text}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "multi-line message: {msg}");
            msg
        }
    }
}

/// Asserts `msg` contains every piece.
fn has(msg: &str, pieces: &[&str]) {
    for p in pieces {
        assert!(msg.contains(p), "`{msg}` lacks `{p}`");
    }
}

/// Mutable access to a JSON path like `subgraphs/1/regions/3`.
fn at<'a>(v: &'a mut Value, pointer: &str) -> &'a mut Value {
    v.pointer_mut(pointer).unwrap_or_else(|| panic!("no {pointer}"))
}

#[test]
fn base_problem_is_valid() {
    let p = parse(&base()).unwrap();
    assert_eq!(p.dimension, 2);
    assert_eq!(p.subgraphs.len(), 3);
    let main = &p.subgraphs[1];
    assert_eq!((main.order, main.h_min, main.h_max), (3, 1e-6, 20.0));
    assert_eq!(main.regions.len(), 4);
    assert!(matches!(main.regions[0], ConvexSet::Box(_)));
    assert!(matches!(main.regions[1], ConvexSet::HPolytope(_)));
    assert!(matches!(main.regions[2], ConvexSet::HPolytope(_)));
    assert!(matches!(p.subgraphs[0].regions[0], ConvexSet::Point(_)));
    assert_eq!(main.edges, EdgeRule::Intersecting);
    assert_eq!(main.costs.derivative_regularization, vec![(2, 0.01)]);
    assert_eq!(main.derivative_bounds[0].h0, 1.0);
    assert_eq!(main.continuity_order, 1);
    assert_eq!((p.source, p.target), (0, 2));
    assert_eq!(p.connections[1].from, 1);
    assert!(p.connections[1].subspace.is_some());
    assert!(matches!(p.obstacles[0], Obstacle::Ball { radius, .. } if radius == 0.1));
    assert_eq!(p.min_distance, 0.05);
    assert_eq!(p.sample_step, Some(0.1));
    assert_eq!(p.solver.max_rounded_paths, 3);
    assert_eq!(p.solver.max_rounding_trials, 100);
    assert_eq!(p.solver.seed, 7);
    assert_eq!(p.solver.time_limit_s, Some(10.0));
    assert_eq!(p.subgraphs[0].h_max, 0.0);
}

#[test]
fn malformed_json() {
    let msg = err_text(
        r#"{"format": "gcs-planner/problem@1", "dimension": 2,, "subgraphs": []}"#,
        FileFormat::Json,
    );
    has(&msg, &["line 1 column"]);
}

#[test]
fn truncated_json() {
    let text = r#"{"format": "gcs-planner/problem@1", "dimension": 2, "subgraphs": [
        {"name": "s", "order": 0, "regions": [{"point": [0.5, 0.5]}]},
        {"name": "m", "order": 3, "regions": [{"vertices": [[1, 0], [2, 0"#;
    let msg = err_text(text, FileFormat::Json);
    assert_eq!(msg, "subgraphs[1].regions[0].vertices[1]: EOF while parsing a list at line 3 column 73");
}

#[test]
fn trailing_characters_after_json() {
    let msg = err_text(&format!("{} x", base()), FileFormat::Json);
    has(&msg, &["trailing characters"]);
}

#[test]
fn nan_in_yaml() {
    let yaml = "format: gcs-planner/problem@1\ndimension: 2\nsubgraphs:\n  - name: s\n    order: 0\n    regions:\n      - point: [0.5, .nan]\nsource: s\ntarget: s\n";
    let msg = err_text(yaml, FileFormat::Yaml);
    has(&msg, &["subgraphs[0].regions[0].point[1]", "NaN", "not a finite number"]);
}

#[test]
fn infinity_in_yaml() {
    let yaml = "format: gcs-planner/problem@1\ndimension: 1\nmin_distance: -.inf\nsubgraphs: []\nsource: s\ntarget: s\n";
    let msg = err_text(yaml, FileFormat::Yaml);
    has(&msg, &["min_distance", "-inf", "not a finite number"]);
}

#[test]
fn huge_number_in_json() {
    let text = base().to_string().replace("\"h_max\":20", "\"h_max\":1e999");
    let msg = err_text(&text, FileFormat::Json);
    has(&msg, &["subgraphs[1].h_max", "out of range"]);
}

#[test]
fn wrong_dimension_of_point() {
    let mut v = base();
    *at(&mut v, "/subgraphs/2/regions/0/point") = json!([1, 2, 3]);
    assert_eq!(err(&v), "subgraphs[2].regions[0].point: has 3 entries, expected 2 (dimension)");
}

#[test]
fn wrong_dimension_of_lb() {
    let mut v = base();
    *at(&mut v, "/subgraphs/1/velocity_bounds/lb") = json!([-1]);
    assert_eq!(err(&v), "subgraphs[1].velocity_bounds.lb: has 1 entries, expected 2 (dimension)");
}

#[test]
fn wrong_columns_of_a() {
    let mut v = base();
    *at(&mut v, "/subgraphs/1/regions/2/A/1") = json!([-1, 0, 0]);
    assert_eq!(err(&v), "subgraphs[1].regions[2].A[1]: has 3 entries, expected 2 (dimension)");
}

#[test]
fn wrong_length_of_b() {
    let mut v = base();
    *at(&mut v, "/subgraphs/1/regions/2/b") = json!([1, 2, 3]);
    assert_eq!(err(&v), "subgraphs[1].regions[2].b: has 3 entries, expected 4 (rows of A)");
}

#[test]
fn wrong_dimension_of_vertex() {
    let mut v = base();
    *at(&mut v, "/subgraphs/1/regions/1/vertices/2") = json!([2]);
    assert_eq!(err(&v), "subgraphs[1].regions[1].vertices[2]: has 1 entries, expected 2 (dimension)");
}

#[test]
fn unknown_top_level_key() {
    let mut v = base();
    v["sorce"] = json!("source");
    has(&err(&v), &["sorce", "unknown field"]);
}

#[test]
fn unknown_key_in_subgraph() {
    let mut v = base();
    v["subgraphs"][1]["hmax"] = json!(3);
    has(&err(&v), &["subgraphs[1].hmax", "unknown field `hmax`"]);
}

#[test]
fn unknown_key_in_region() {
    let mut v = base();
    v["subgraphs"][1]["regions"][0]["radius"] = json!(3);
    has(&err(&v), &["subgraphs[1].regions[0].radius", "unknown field `radius`"]);
}

#[test]
fn unknown_key_in_connection() {
    let mut v = base();
    v["connections"][0]["zero_derivative"] = json!(1);
    has(&err(&v), &["connections[0].zero_derivative", "unknown field `zero_derivative`"]);
}

#[test]
fn unknown_key_in_yaml_subgraph() {
    let yaml = "format: gcs-planner/problem@1\ndimension: 1\nsubgraphs:\n  - name: s\n    order: 0\n    colour: red\n    regions:\n      - point: [0.5]\nsource: s\ntarget: s\n";
    let msg = err_text(yaml, FileFormat::Yaml);
    has(&msg, &["subgraphs[0].colour: unknown field `colour`"]);
    assert_eq!(msg.matches("subgraphs[0]").count(), 1, "path named once: {msg}");
}

#[test]
fn unknown_subgraph_in_connection() {
    let mut v = base();
    v["connections"][1]["from"] = json!("mian");
    assert_eq!(err(&v), "connections[1].from: unknown subgraph `mian` (known: source, main, target)");
}

#[test]
fn unknown_source_and_target() {
    let mut v = base();
    v["source"] = json!("start");
    assert_eq!(err(&v), "source: unknown subgraph `start` (known: source, main, target)");
    let mut v = base();
    v["target"] = json!("goal");
    assert_eq!(err(&v), "target: unknown subgraph `goal` (known: source, main, target)");
}

#[test]
fn empty_regions_list() {
    let mut v = base();
    v["subgraphs"][1]["regions"] = json!([]);
    has(&err(&v), &["subgraphs[1].regions", "empty"]);
}

#[test]
fn swapped_bounds() {
    let mut v = base();
    v["subgraphs"][1]["regions"][3] = json!({ "lb": [1, 0], "ub": [0, 1] });
    assert_eq!(err(&v), "subgraphs[1].regions[3]: lb[0]=1 > ub[0]=0");
}

#[test]
fn swapped_velocity_bounds() {
    let mut v = base();
    v["subgraphs"][1]["velocity_bounds"] = json!({ "lb": [-2, 2.5], "ub": [2, 2] });
    assert_eq!(err(&v), "subgraphs[1].velocity_bounds: lb[1]=2.5 > ub[1]=2");
}

#[test]
fn wrong_format_string() {
    let mut v = base();
    v["format"] = json!("gcs-planner/problem@2");
    has(&err(&v), &["format", "gcs-planner/problem@2", "gcs-planner/problem@1"]);
}

#[test]
fn trajectory_file_given_as_problem() {
    let v = json!({ "format": "gcs-planner/trajectory@1", "status": "solved" });
    has(&err(&v), &["format: `gcs-planner/trajectory@1` is not supported"]);
}

#[test]
fn negative_weight() {
    let mut v = base();
    v["subgraphs"][1]["costs"]["time"] = json!(-1);
    assert_eq!(err(&v), "subgraphs[1].costs.time: -1 must be ≥ 0");
    let mut v = base();
    v["subgraphs"][1]["costs"]["derivative_regularization"][0]["weight"] = json!(-0.5);
    assert_eq!(err(&v), "subgraphs[1].costs.derivative_regularization[0].weight: -0.5 must be ≥ 0");
}

#[test]
fn regularization_order_above_subgraph_order() {
    let mut v = base();
    v["subgraphs"][1]["costs"]["derivative_regularization"][0]["order"] = json!(4);
    has(&err(&v), &["subgraphs[1].costs.derivative_regularization[0].order", "4 exceeds the order 3"]);
}

#[test]
fn h_min_above_h_max() {
    let mut v = base();
    v["subgraphs"][1]["h_min"] = json!(5);
    v["subgraphs"][1]["h_max"] = json!(1);
    assert_eq!(err(&v), "subgraphs[1]: h_min=5 > h_max=1");
}

#[test]
fn zero_h_min() {
    let mut v = base();
    v["subgraphs"][1]["h_min"] = json!(0);
    assert_eq!(err(&v), "subgraphs[1].h_min: 0 must be > 0");
}

#[test]
fn region_with_two_forms() {
    let mut v = base();
    v["subgraphs"][1]["regions"][0]["point"] = json!([0.5, 0.5]);
    has(&err(&v), &["subgraphs[1].regions[0]", "exactly one of", "found `point`, `lb`, `ub`"]);
}

#[test]
fn region_with_no_form_or_half_a_form() {
    let mut v = base();
    v["subgraphs"][1]["regions"][0] = json!({});
    has(&err(&v), &["subgraphs[1].regions[0]", "found none"]);
    let mut v = base();
    v["subgraphs"][1]["regions"][2] = json!({ "A": [[1, 0]] });
    assert_eq!(err(&v), "subgraphs[1].regions[2]: `A` given without `b`");
}

#[test]
fn edges_index_out_of_range() {
    let mut v = base();
    v["subgraphs"][1]["edges"] = json!([[0, 1], [1, 4]]);
    has(&err(&v), &["subgraphs[1].edges[1]", "[1, 4]", "index 4 is out of range", "4 regions"]);
}

#[test]
fn edges_self_loop_and_bad_rule() {
    let mut v = base();
    v["subgraphs"][1]["edges"] = json!([[2, 2]]);
    has(&err(&v), &["subgraphs[1].edges[0]", "[2, 2]", "itself"]);
    let mut v = base();
    v["subgraphs"][1]["edges"] = json!("all");
    has(&err(&v), &["subgraphs[1].edges", "\"all\"", "intersecting"]);
    let mut v = base();
    v["subgraphs"][1]["edges"] = json!([[0, 1], [1, 2, 3]]);
    assert_eq!(err(&v), "subgraphs[1].edges[1]: [1, 2, 3] is not a pair [i, j] of region indices");
    let mut v = base();
    v["subgraphs"][1]["edges"] = json!([[0, 1], [0, 1]]);
    assert_eq!(err(&v), "subgraphs[1].edges[1]: [0, 1] repeats subgraphs[1].edges[0]");
}

#[test]
fn explicit_edges_are_kept() {
    let mut v = base();
    v["subgraphs"][1]["edges"] = json!([[0, 1], [1, 2], [2, 3]]);
    assert_eq!(parse(&v).unwrap().subgraphs[1].edges, EdgeRule::Explicit(vec![(0, 1), (1, 2), (2, 3)]));
}

#[test]
fn empty_h_polytope_region() {
    let mut v = base();
    v["subgraphs"][1]["regions"][2] = json!({ "A": [[1, 0], [-1, 0], [0, 1], [0, -1]], "b": [1, -2, 1, 0] });
    assert_eq!(err(&v), "subgraphs[1].regions[2]: the H-polytope A x <= b is empty");
}

#[test]
fn unbounded_h_polytope_region() {
    let mut v = base();
    v["subgraphs"][1]["regions"][2] = json!({ "A": [[1, 0], [-1, 0], [0, 1]], "b": [3, -2, 1] });
    has(&err(&v), &["subgraphs[1].regions[2]", "unbounded"]);
}

#[test]
fn derivative_bound_of_order_one() {
    let mut v = base();
    v["subgraphs"][1]["derivative_bounds"][0]["order"] = json!(1);
    has(&err(&v), &["subgraphs[1].derivative_bounds[0].order", "1 must be ≥ 2", "velocity_bounds"]);
}

#[test]
fn derivative_bound_h0() {
    let mut v = base();
    v["subgraphs"][1]["derivative_bounds"][0]["h0"] = json!(0);
    assert_eq!(err(&v), "subgraphs[1].derivative_bounds[0].h0: 0 must be > 0");
}

#[test]
fn continuity_above_order() {
    let mut v = base();
    v["subgraphs"][1]["continuity_order"] = json!(4);
    assert_eq!(err(&v), "subgraphs[1].continuity_order: 4 exceeds the order 3 of subgraph `main`");
}

#[test]
fn connection_checks() {
    let mut v = base();
    v["connections"][0]["zero_derivatives"] = json!(4);
    assert_eq!(err(&v), "connections[0].zero_derivatives: 4 exceeds the order 3 of subgraph `main`");
    let mut v = base();
    v["connections"][1]["continuity_order"] = json!(4);
    assert_eq!(err(&v), "connections[1].continuity_order: 4 exceeds the order 3 of subgraph `main`");
    v["connections"][1]["continuity_order"] = json!(2);
    assert_eq!(parse(&v).unwrap().connections[1].continuity_order, 2, "a point side is not constrained");
    let mut v = base();
    v["connections"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "from": "source", "to": "target", "continuity_order": 1 }));
    has(&err(&v), &["connections[2].continuity_order", "both `source` and `target` are point subgraphs"]);
    let mut v = base();
    v["connections"][1]["to"] = json!("main");
    has(&err(&v), &["connections[1]", "both `main`"]);
    let mut v = base();
    v["connections"][1]["subspace"] = json!({ "point": [1, 2, 3] });
    assert_eq!(err(&v), "connections[1].subspace.point: has 3 entries, expected 2 (dimension)");
}

#[test]
fn point_subgraph_ignores_duration_keys() {
    let mut v = base();
    v["subgraphs"][0]["h_min"] = json!(1e-6);
    v["subgraphs"][0]["h_max"] = json!(20);
    v["subgraphs"][0]["velocity_bounds"] = json!({ "lb": [-1, -1], "ub": [1, 1] });
    v["subgraphs"][0]["continuity_order"] = json!(2);
    let p = parse(&v).unwrap();
    let s = &p.subgraphs[0];
    assert_eq!((s.h_min, s.h_max, s.continuity_order), (0.0, 0.0, 0));
    assert!(s.velocity_bounds.is_none());
    // Still checked for form.
    v["subgraphs"][0]["velocity_bounds"] = json!({ "lb": [1, -1], "ub": [-1, 1] });
    assert_eq!(err(&v), "subgraphs[0].velocity_bounds: lb[0]=1 > ub[0]=-1");
}

#[test]
fn source_equals_target_and_duplicate_names() {
    let mut v = base();
    v["target"] = json!("source");
    has(&err(&v), &["target", "`source` is also the source"]);
    let mut v = base();
    v["subgraphs"][2]["name"] = json!("main");
    has(&err(&v), &["subgraphs[2].name", "`main`", "subgraphs[1]"]);
}

#[test]
fn obstacle_and_solver_checks() {
    let mut v = base();
    v["obstacles"][0]["radius"] = json!(0);
    assert_eq!(err(&v), "obstacles[0].radius: 0 must be > 0");
    let mut v = base();
    v["obstacles"][1]["center"] = json!([0, 0]);
    has(&err(&v), &["obstacles[1]", "found `vertices`, `center`"]);
    let mut v = base();
    v["min_distance"] = json!(-0.1);
    assert_eq!(err(&v), "min_distance: -0.1 must be ≥ 0");
    let mut v = base();
    v["sample_step"] = json!(0);
    assert_eq!(err(&v), "sample_step: 0 must be > 0");
    let mut v = base();
    v["solver"]["max_rounded_paths"] = json!(0);
    assert_eq!(err(&v), "solver.max_rounded_paths: 0 must be ≥ 1");
    let mut v = base();
    v["solver"]["time_limit_s"] = json!(-1);
    assert_eq!(err(&v), "solver.time_limit_s: -1 must be > 0");
    let mut v = base();
    v["solver"]["seed"] = json!(-1);
    has(&err(&v), &["solver.seed", "-1"]);
}

#[test]
fn missing_and_mistyped_fields() {
    let mut v = base();
    v.as_object_mut().unwrap().remove("target");
    has(&err(&v), &["missing field `target`"]);
    let mut v = base();
    v["subgraphs"][1]["order"] = json!("six");
    has(&err(&v), &["subgraphs[1].order", "\"six\""]);
    let mut v = base();
    v["subgraphs"][1]["order"] = json!(1_000_000_000_000u64);
    assert_eq!(err(&v), "subgraphs[1].order: 1000000000000 exceeds the largest supported order 64");
    let mut v = base();
    v["dimension"] = json!(0);
    assert_eq!(err(&v), "dimension: 0 must be ≥ 1");
}

#[test]
fn defaults_apply_where_not_set() {
    let mut v = base();
    let main = v["subgraphs"][1].as_object_mut().unwrap();
    for k in ["h_min", "h_max", "costs", "velocity_bounds", "derivative_bounds", "continuity_order"] {
        main.remove(k);
    }
    v["defaults"] = json!({
        "h_max": 5,
        "costs": { "time": 2.0 },
        "velocity_bounds": { "lb": [-1, -1], "ub": [1, 1] },
        "derivative_bounds": [ { "order": 2, "lb": [-3, -3], "ub": [3, 3], "h0": 0.5 } ],
        "continuity_order": 2
    });
    let p = parse(&v).unwrap();
    let main = &p.subgraphs[1];
    assert_eq!((main.h_min, main.h_max), (1e-6, 5.0));
    assert_eq!((main.costs.time, main.costs.path_length), (2.0, 0.0));
    assert_eq!(main.velocity_bounds.as_ref().unwrap().ub[0], 1.0);
    assert_eq!(main.derivative_bounds[0].h0, 0.5);
    assert_eq!(main.continuity_order, 2);
    // Point subgraphs take no defaults.
    assert!(p.subgraphs[0].velocity_bounds.is_none());
    assert_eq!(p.subgraphs[0].continuity_order, 0);
    // A subgraph's own key wins.
    v["subgraphs"][1]["continuity_order"] = json!(1);
    assert_eq!(parse(&v).unwrap().subgraphs[1].continuity_order, 1);
    // Defaults are checked, and order checks name their source.
    v["defaults"]["continuity_order"] = json!(9);
    v["subgraphs"][1].as_object_mut().unwrap().remove("continuity_order");
    assert_eq!(err(&v), "defaults.continuity_order: 9 exceeds the order 3 of subgraph `main`");
    v["defaults"]["velocity_bounds"] = json!({ "lb": [1, 1], "ub": [0, 1] });
    assert_eq!(err(&v), "defaults.velocity_bounds: lb[0]=1 > ub[0]=0");
    v["defaults"]["colour"] = json!(1);
    has(&err(&v), &["defaults.colour", "unknown field"]);
}

#[test]
fn yaml_equals_json() {
    let yaml = r#"
format: gcs-planner/problem@1
dimension: 2
subgraphs:
  - name: source
    order: 0
    regions:
      - point: [0.5, 0.5]
  - name: main
    order: 3
    h_min: 1.0e-6
    h_max: 20
    regions:
      - { lb: [0, 0], ub: [1, 1] }
      - vertices: [[1, 0], [2, 0], [2, 1], [1, 1]]
      - A: [[1, 0], [-1, 0], [0, 1], [0, -1]]
        b: [3, -2, 1, 0]
      - { lb: [3, 0], ub: [4, 1] }
    costs:
      time: 1.0
      path_length: 1.0
      derivative_regularization:
        - { order: 2, weight: 0.01 }
    velocity_bounds: { lb: [-2, -2], ub: [2, 2] }
    derivative_bounds:
      - { order: 2, lb: [-1, -1], ub: [1, 1] }
    continuity_order: 1
  - name: target
    order: 0
    regions:
      - point: [3.5, 0.5]
connections:
  - { from: source, to: main, zero_derivatives: 1 }
  - from: main
    to: target
    zero_derivatives: 1
    subspace: { lb: [3, 0], ub: [4, 1] }
    velocity_bounds: { lb: [-0.1, -0.1], ub: [0.1, 0.1] }
source: source
target: target
obstacles:
  - { center: [2.5, 0.5], radius: 0.1 }
  - vertices: [[1.4, 0.4], [1.6, 0.4], [1.6, 0.6]]
min_distance: 0.05
sample_step: 0.1
solver: { nonlinear: false, max_rounded_paths: 3, seed: 7, time_limit_s: 10.0 }
"#;
    let from_yaml = parse_problem_str(yaml, FileFormat::Yaml).unwrap();
    let from_json = parse(&base()).unwrap();
    assert_eq!(from_yaml, from_json);
}

#[test]
fn file_reading_picks_format_and_reports_io() {
    let dir = std::env::temp_dir().join(format!("gcs_planner_io_test_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json_path = dir.join("p.json");
    std::fs::write(&json_path, base().to_string()).unwrap();
    let other = dir.join("p.problem");
    std::fs::write(&other, base().to_string()).unwrap();
    assert_eq!(read_problem_file(&json_path).unwrap(), read_problem_file(&other).unwrap());
    let missing = read_problem_file(&dir.join("nope.json")).unwrap_err().to_string();
    has(&missing, &["cannot read", "nope.json"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_benchmark_parses() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/benchmarks");
    let entries = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("test data {}: {e}", dir.display()));
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no benchmark files in {}", dir.display());
    for f in &files {
        let p = read_problem_file(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(p.subgraphs.iter().all(|s| !s.regions.is_empty()), "{}", f.display());
        assert_ne!(p.source, p.target);
    }
}

/// The first ```jsonc block of the format spec, with `//` comments removed.
fn spec_example(spec: &str) -> Option<String> {
    let start = spec.find("```jsonc")? + "```jsonc".len();
    let body = &spec[start..];
    let body = &body[..body.find("```")?];
    Some(body.lines().map(|l| l.find("//").map_or(l, |i| &l[..i])).collect::<Vec<_>>().join("\n"))
}

#[test]
fn spec_example_parses() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/design/problem-format.md");
    let spec = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("test data {}: {e}", path.display()));
    let text = spec_example(&spec).expect("a ```jsonc block");
    let p = parse_problem_str(&text, FileFormat::Json).unwrap_or_else(|e| panic!("spec example: {e}"));
    let main = &p.subgraphs[1];
    assert_eq!((main.order, main.regions.len(), main.continuity_order), (6, 4, 2));
    assert_eq!(main.costs.derivative_regularization, vec![(4, 0.01)]);
    assert_eq!(p.connections[1].continuity_order, 2);
    assert_eq!(p.obstacles.len(), 2);
    assert!(p.solver.nonlinear);
    assert_eq!(p.solver.time_limit_s, Some(10.0));
}

/// Every leaf and container of `v`, as JSON pointers.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => m.iter().for_each(|(k, x)| pointers(x, format!("{at}/{k}"), out)),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| pointers(x, format!("{at}/{i}"), out)),
        _ => {}
    }
}

#[test]
fn mutations_never_panic_and_give_one_line() {
    let base = base();
    let mut all = Vec::new();
    pointers(&base, String::new(), &mut all);
    let replacements = [
        json!(-1),
        json!(0),
        json!(1e308),
        json!(-1e308),
        json!(1e-300),
        json!(7),
        json!([]),
        json!({}),
        json!("x"),
        json!(null),
        json!([[0, 1]]),
    ];
    let mut seed: u64 = 12345;
    let mut next = |m: usize| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 33) as usize) % m
    };
    for _ in 0..400 {
        let mut v = base.clone();
        let ptr = &all[next(all.len())];
        if ptr.is_empty() {
            continue;
        }
        *v.pointer_mut(ptr).unwrap() = replacements[next(replacements.len())].clone();
        let text = v.to_string();
        let cut = &text[..next(text.len())];
        for t in [text.as_str(), cut] {
            let r = std::panic::catch_unwind(|| parse_problem_str(t, FileFormat::Json));
            match r {
                Err(_) => panic!("panic on {t}"),
                Ok(Err(e)) => assert!(!e.to_string().contains('\n'), "{e}"),
                Ok(Ok(_)) => {}
            }
        }
    }
}

#[test]
fn the_derivative_surrogate_extension_parses_and_rejects_bad_values() {
    use gcs_planner::trajopt::DerivativeSurrogate;
    let mut v = base();
    v["solver"]["derivative_surrogate"] = json!("mccormick");
    assert_eq!(
        parse(&v).expect("parses").solver.derivative_surrogate,
        DerivativeSurrogate::McCormick { pieces: 3 }
    );
    v["solver"]["mccormick_pieces"] = json!(2);
    assert_eq!(
        parse(&v).expect("parses").solver.derivative_surrogate,
        DerivativeSurrogate::McCormick { pieces: 2 }
    );
    v["solver"]["mccormick_pieces"] = json!(0);
    has(&err(&v), &["solver.mccormick_pieces", "0"]);
    v["solver"]["mccormick_pieces"] = json!(3);
    v["solver"]["derivative_surrogate"] = json!("secant");
    has(&err(&v), &["solver.derivative_surrogate", "secant"]);
    v["solver"]["derivative_surrogate"] = json!("h0");
    has(&err(&v), &["solver.mccormick_pieces", "without"]);
    let mut v = base();
    assert_eq!(parse(&v).expect("parses").solver.derivative_surrogate, DerivativeSurrogate::H0);
    v["solver"]["derivative_surrogate"] = json!(3);
    has(&err(&v), &["solver.derivative_surrogate"]);
}
