//! Cross-checks against the benchmark problems and Drake's answers in `tests/data` (tests only).
//! A missing file fails the test.

use super::*;
use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use std::time::Instant;

/// A JSON file of `tests/data`; panics if it is missing.
fn load(rel: &str) -> Value {
    let path = format!("{}/tests/data/{rel}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("test data {path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
}

fn points(v: &Value) -> Vec<DVector<f64>> {
    v.as_array().expect("array").iter().map(|p| DVector::from_vec(vec_of(p))).collect()
}

fn hpoly(a: &Value, b: &Value) -> HPolytope {
    let rows: Vec<Vec<f64>> = a.as_array().expect("rows").iter().map(vec_of).collect();
    let n = rows[0].len();
    let a = DMatrix::from_row_iterator(rows.len(), n, rows.into_iter().flatten());
    HPolytope::new(a, DVector::from_vec(vec_of(b))).expect("valid H-polytope")
}

/// The 12 free regions of the 2-D benchmark as vertex lists.
fn regions_2d() -> Vec<VPolytope> {
    let p = load("benchmarks/2d_gcs.json");
    let main = p["subgraphs"].as_array().expect("subgraphs").iter().find(|s| s["name"] == "main");
    let regions = main.expect("a subgraph named main")["regions"].as_array().expect("regions");
    regions.iter().map(|r| VPolytope::new(points(&r["vertices"])).unwrap()).collect()
}

#[test]
fn hulls_of_2d_benchmark_match_drake() {
    let (regions, anchor) = (regions_2d(), load("anchors/drake_2d_benchmark.json"));
    let drake = anchor["free_regions"].as_array().unwrap();
    assert_eq!(regions.len(), 12);
    assert_eq!(drake.len(), 12);
    for (k, (v, d)) in regions.iter().zip(drake).enumerate() {
        let ours = v.to_hpolytope().unwrap();
        let theirs = hpoly(&d["hrep"]["A"], &d["hrep"]["b"]).normalized();
        assert_eq!(ours.num_faces(), theirs.num_faces(), "region {k}: facet count");
        for i in 0..ours.num_faces() {
            let found = (0..theirs.num_faces()).any(|j| {
                (ours.a.row(i) - theirs.a.row(j)).amax() < 1e-9 && (ours.b[i] - theirs.b[j]).abs() < 1e-9
            });
            assert!(found, "region {k}: our row {i} ({}, b = {}) is not Drake's", ours.a.row(i), ours.b[i]);
        }
        // Same sets: the vertices of each satisfy the other.
        for x in points(&d["vertices"]) {
            assert!(ours.contains(&x, 1e-9) && theirs.contains(&x, 1e-9), "region {k}: vertex {x}");
        }
    }
}

#[test]
fn edges_of_2d_benchmark_match_drake() {
    let regions = regions_2d();
    let sets: Vec<ConvexSet> =
        regions.iter().map(|v| ConvexSet::HPolytope(v.to_hpolytope().unwrap())).collect();
    let pairs = intersecting_pairs(&sets, 1e-6).unwrap();
    // Drake's AddRegions finds 28 directed edges among the 12 regions.
    assert_eq!(2 * pairs.len(), 28, "{pairs:?}");
    for i in 0..sets.len() {
        for j in i + 1..sets.len() {
            assert_eq!(
                intersects(&sets[i], &sets[j], 1e-6).unwrap(),
                pairs.contains(&(i, j)),
                "pair ({i}, {j})"
            );
        }
    }
}

#[test]
fn edges_of_7d_boxes_match_drake() {
    let anchor = load("anchors/drake_2d_benchmark.json");
    let boxes: Vec<AxisBox> = anchor["synthetic_7d"]["boxes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| {
            AxisBox::new(DVector::from_vec(vec_of(&b["lo"])), DVector::from_vec(vec_of(&b["hi"]))).unwrap()
        })
        .collect();
    assert_eq!(boxes.len(), 20);
    let as_boxes: Vec<ConvexSet> = boxes.iter().cloned().map(ConvexSet::Box).collect();
    let as_polys: Vec<ConvexSet> = boxes.iter().map(|b| ConvexSet::HPolytope(b.to_hpolytope())).collect();
    let p1 = intersecting_pairs(&as_boxes, 1e-6).unwrap();
    let p2 = intersecting_pairs(&as_polys, 1e-6).unwrap();
    assert_eq!(2 * p1.len(), 110);
    assert_eq!(p1, p2);
}

#[test]
fn iiwa_regions_are_bounded_and_nonempty() {
    let p = load("benchmarks/iiwa_tour_gcs.json");
    for (k, r) in p["subgraphs"][1]["regions"].as_array().unwrap().iter().enumerate() {
        let h = hpoly(&r["A"], &r["b"]);
        assert_eq!(h.dim(), 7);
        let (c, radius) = h.chebyshev_center().unwrap().expect("nonempty");
        assert!(radius > 0.0 && h.contains(&c, 1e-9), "region {k}");
        assert!(h.is_bounded().unwrap(), "region {k}");
        let (lb, ub) = h.bounding_box().unwrap();
        assert!(AxisBox::new(lb, ub).unwrap().contains(&c, 1e-9), "region {k}");
    }
}

/// Timing of the 7-D intersection test on the IIWA IRIS regions; run with
/// `cargo test --release --lib geometry::benchmark_tests::iiwa -- --ignored --nocapture`.
#[test]
#[ignore = "a timing report, not a check; run by hand"]
fn iiwa_intersection_timing() {
    let p = load("benchmarks/iiwa_tour_gcs.json");
    let sets: Vec<ConvexSet> = p["subgraphs"][1]["regions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| ConvexSet::HPolytope(hpoly(&r["A"], &r["b"])))
        .collect();
    let faces: Vec<usize> = sets.iter().map(|s| s.to_hpolytope().num_faces()).collect();
    println!("{} regions, faces {faces:?}", sets.len());
    let mut times = Vec::new();
    let mut hits = 0;
    for i in 0..sets.len() {
        for j in i + 1..sets.len() {
            let t0 = Instant::now();
            let hit = intersects(&sets[i], &sets[j], 1e-6).unwrap();
            times.push(t0.elapsed().as_secs_f64());
            hits += hit as usize;
        }
    }
    times.sort_by(f64::total_cmp);
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    println!(
        "intersects(): {} pairs, {hits} intersecting; per call median {:.3} ms, mean {:.3} ms, max {:.3} ms",
        times.len(),
        1e3 * times[times.len() / 2],
        1e3 * mean,
        1e3 * times[times.len() - 1]
    );
    let t0 = Instant::now();
    let pairs = intersecting_pairs(&sets, 1e-6).unwrap();
    println!("intersecting_pairs(): {} pairs in {:.1} ms", pairs.len(), 1e3 * t0.elapsed().as_secs_f64());
    let h = sets[0].to_hpolytope();
    let t0 = Instant::now();
    let e = estimate_extent(&h, 10, 0).unwrap();
    println!("estimate_extent(region 0, 10 samples) = {e:.4} in {:.1} ms", 1e3 * t0.elapsed().as_secs_f64());
    let t0 = Instant::now();
    let r = h.remove_redundant(1e-9).unwrap();
    println!(
        "remove_redundant(region 0): {} -> {} rows in {:.1} ms",
        h.num_faces(),
        r.num_faces(),
        1e3 * t0.elapsed().as_secs_f64()
    );
}
