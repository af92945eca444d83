//! The region graph on a planar two-link arm among three boxes: IRIS-ZO regions verified
//! by independent samples, coverage, determinism, graph queries, the cache (load, rebuild
//! on a changed URDF, scene or key, truncated files) and bad configurations.

use gcs_planner::regions::cache::{read_cache, RebuildReason};
use gcs_planner::regions::config::LoadedRobot;
use gcs_planner::regions::verify::{check_region, free_space_coverage};
use gcs_planner::regions::{
    load_or_build, BuildConfig, CacheOutcome, CollisionChecker, RegionError, RegionGraph,
};
use nalgebra::DVector;
use std::path::{Path, PathBuf};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/robot");

/// A fresh directory holding copies of the arm, the boxes and the build configuration.
fn workdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gcs-regions-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    for f in ["planar2.urdf", "planar2_boxes.json", "planar2_regions.yaml"] {
        std::fs::copy(Path::new(DATA).join(f), d.join(f)).unwrap();
    }
    d
}

fn config(dir: &Path) -> (BuildConfig, LoadedRobot) {
    let c = BuildConfig::read(&dir.join("planar2_regions.yaml")).unwrap();
    let r = c.load_robot().unwrap();
    (c, r)
}

fn build(dir: &Path) -> (RegionGraph, CacheOutcome) {
    let (c, r) = config(dir);
    load_or_build(&c, &r, &|_| {}).unwrap()
}

fn edit(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{from} not in {}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn planar_regions_are_collision_free_cover_the_target_and_are_deterministic() {
    let dir = workdir("verify");
    let (c, robot) = config(&dir);
    let (g, outcome) = load_or_build(&c, &robot, &|_| {}).unwrap();
    assert!(matches!(outcome, CacheOutcome::Built { reason: RebuildReason::Missing, .. }), "{outcome:?}");
    assert!(g.regions.len() >= 2 && g.regions.len() <= c.coverage.max_regions);
    assert_eq!(g.regions[0].name, "home");
    assert_eq!(g.regions[1].name, "up");
    // Independent verification: 4000 fresh hit-and-run samples per region (another seed
    // than the builder's particles).
    for (k, r) in g.regions.iter().enumerate() {
        assert!(r.certified, "{}", r.name);
        let v = check_region(&robot.scene, &r.polytope, 4000, 99 + k as u64).unwrap();
        assert!(v.fraction() <= c.iris.epsilon, "{}: {} of {} collide", r.name, v.colliding, v.samples);
        assert!(r.polytope.contains(&r.seed, 0.0), "{} lost its seed", r.name);
    }
    // Coverage of fresh collision-free samples: the target, up to 3 standard deviations of
    // the estimate (the build measured its own sample set).
    let polys: Vec<_> = g.regions.iter().map(|r| &r.polytope).collect();
    let (cov, free) = free_space_coverage(&robot.scene, &polys, 4000, 4242).unwrap();
    let sigma = (c.coverage.target * (1.0 - c.coverage.target) / 4000.0).sqrt();
    assert!(cov >= c.coverage.target - 3.0 * sigma, "coverage {cov}");
    assert!(free > 0.5 && free < 1.0, "free fraction {free}: the boxes should be in the way");
    // Determinism: a second build (other cache file) gives the same regions.
    let again = workdir("verify-again");
    let (g2, _) = build(&again);
    assert_eq!(g, g2);
}

#[test]
fn graph_edges_locate_and_grow_at() {
    let dir = workdir("graph");
    let (c, robot) = config(&dir);
    let (mut g, _) = load_or_build(&c, &robot, &|_| {}).unwrap();
    // Every edge overlaps by the minimum; adjacency lists agree with the edges.
    for &(i, j) in &g.edges {
        assert!(i < j);
        let r =
            g.regions[i].polytope.intersection(&g.regions[j].polytope).unwrap().chebyshev_center().unwrap();
        assert!(r.is_some_and(|(_, r)| r >= g.min_overlap), "edge {i}-{j}");
        assert!(g.neighbors(i).contains(&j) && g.neighbors(j).contains(&i));
    }
    assert!(!g.edges.is_empty());
    // locate: each seed lies in some region, which holds it.
    for r in &g.regions {
        let k = g.locate(&r.seed).expect("seed located");
        assert!(g.regions[k].polytope.contains(&r.seed, 0.0));
    }
    assert_eq!(g.locate(&DVector::from_vec(vec![0.0])), None, "wrong length");
    // grow_at: a collision-free configuration that no region holds gets its own region.
    let (lb, ub) = robot.scene.limits();
    let mut q = None;
    'search: for a in 0..60 {
        for b in 0..60 {
            let x = DVector::from_vec(vec![
                lb[0] + (ub[0] - lb[0]) * (a as f64 + 0.5) / 60.0,
                lb[1] + (ub[1] - lb[1]) * (b as f64 + 0.5) / 60.0,
            ]);
            if g.locate(&x).is_none() && robot.scene.is_free(x.as_slice()) {
                q = Some(x);
                break 'search;
            }
        }
    }
    let q = q.expect("an uncovered free configuration (coverage < 100 %)");
    let before = g.regions.len();
    let (k, grown) = g.grow_at(&robot.scene, &q, &c.iris).unwrap();
    assert!(grown);
    assert_eq!((k, g.regions.len()), (before, before + 1));
    assert!(g.regions[k].polytope.contains(&q, 0.0));
    assert!(g.locate(&q).is_some());
    assert!(g.edges.iter().all(|&(i, j)| i < j && j < g.regions.len()));
    // A second call finds it instead of growing.
    assert_eq!(g.grow_at(&robot.scene, &q, &c.iris).unwrap(), (g.locate(&q).unwrap(), false));
    // In collision: refused.
    let mut hit = None;
    for a in 0..200 {
        let x = DVector::from_vec(vec![lb[0] + (ub[0] - lb[0]) * a as f64 / 200.0, 0.3]);
        if !robot.scene.is_free(x.as_slice()) {
            hit = Some(x);
            break;
        }
    }
    let hit = hit.expect("a colliding configuration");
    if g.locate(&hit).is_none() {
        assert!(matches!(g.grow_at(&robot.scene, &hit, &c.iris), Err(RegionError::SeedInCollision { .. })));
    }
}

#[test]
fn cache_loads_then_rebuilds_on_changes_and_damage() {
    let dir = workdir("cache");
    let (g0, o) = build(&dir);
    assert!(matches!(o, CacheOutcome::Built { reason: RebuildReason::Missing, .. }));
    let cache = dir.join("planar2_regions.cache.json");
    assert!(cache.exists());
    // Second start: loaded, identical.
    let (g1, o) = build(&dir);
    assert!(matches!(o, CacheOutcome::Loaded { .. }), "{o:?}");
    assert_eq!(g0, g1);
    // Changed URDF (a collision sphere): key changed, rebuilt.
    edit(
        &dir.join("planar2.urdf"),
        r#"<origin xyz="0.4 0 0"/><geometry><sphere radius="0.05"/>"#,
        r#"<origin xyz="0.4 0 0"/><geometry><sphere radius="0.06"/>"#,
    );
    let (_, o) = build(&dir);
    assert!(matches!(o, CacheOutcome::Built { reason: RebuildReason::KeyChanged { .. }, .. }), "{o:?}");
    assert!(matches!(build(&dir).1, CacheOutcome::Loaded { .. }));
    // Changed scene (a box moved): rebuilt.
    edit(&dir.join("planar2_boxes.json"), "[0.65, 0.45, 0]", "[0.66, 0.45, 0]");
    assert!(matches!(build(&dir).1, CacheOutcome::Built { reason: RebuildReason::KeyChanged { .. }, .. }));
    // Changed settings: rebuilt.
    edit(&dir.join("planar2_regions.yaml"), "min_overlap: 0.001", "min_overlap: 0.002");
    assert!(matches!(build(&dir).1, CacheOutcome::Built { reason: RebuildReason::KeyChanged { .. }, .. }));
    // Truncated file: detected, rebuilt, and the rewritten cache loads again.
    let text = std::fs::read(&cache).unwrap();
    std::fs::write(&cache, &text[..text.len() / 2]).unwrap();
    assert!(matches!(read_cache(&cache, None), Err(RebuildReason::Corrupt(_))));
    assert!(matches!(build(&dir).1, CacheOutcome::Built { reason: RebuildReason::Corrupt(_), .. }));
    assert!(matches!(build(&dir).1, CacheOutcome::Loaded { .. }));
    // A mismatched key written into the file: rebuilt.
    let text = std::fs::read_to_string(&cache).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let key = v["key"].as_str().unwrap().to_string();
    std::fs::write(&cache, text.replace(&key, "fnv1a64:0000000000000000")).unwrap();
    assert!(matches!(build(&dir).1, CacheOutcome::Built { reason: RebuildReason::KeyChanged { .. }, .. }));
    // Another format, and NaN in a region (valid JSON cannot hold NaN: a string instead).
    std::fs::write(&cache, text.replace("gcs-planner/regions-cache@1", "gcs-planner/regions-cache@0"))
        .unwrap();
    assert!(matches!(read_cache(&cache, None), Err(RebuildReason::Format { .. })));
    let bad_b = text.replacen("\"b\":[", "\"b\":[\"NaN\",", 1);
    std::fs::write(&cache, bad_b).unwrap();
    assert!(matches!(read_cache(&cache, None), Err(RebuildReason::Corrupt(_))));
    // No temporary files left behind by the atomic writes.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp."))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn bad_configurations_name_the_field() {
    let dir = workdir("bad");
    let path = dir.join("planar2_regions.yaml");
    let good = std::fs::read_to_string(&path).unwrap();
    let cases: [(&str, &str, &str); 6] = [
        ("min_overlap: 0.001", "min_overlap: 0.001\nmin_overlapp: 1", "min_overlapp"),
        ("coverage: {target: 0.8", "iris: {epsilon: 2}\ncoverage: {target: 0.8", "iris.epsilon"),
        ("coverage: {target: 0.8", "iris: {margin: -1}\ncoverage: {target: 0.8", "iris.margin"),
        ("target: 0.8", "target: 1.5", "coverage.target"),
        ("name: up,", "name: home,", "seeds[1].name"),
        ("seeds:", "seeds:\n  - {name: x, q: [0]}\n  - {name: y, q: [0, 0], z: 1}", "seeds[1]"),
    ];
    for (from, to, want) in cases {
        std::fs::write(&path, good.replacen(from, to, 1)).unwrap();
        let e = BuildConfig::read(&path).expect_err(want).to_string();
        assert!(e.contains(want), "{want}: {e}");
    }
    // Seeds checked against the robot: length, limits, collision.
    std::fs::write(&path, &good).unwrap();
    let (_, robot) = config(&dir);
    let hit = (0..600)
        .map(|a| -3.0 + 6.0 * a as f64 / 600.0)
        .find(|&x| !robot.scene.is_free(&[x, 0.3]))
        .expect("a colliding configuration");
    let hit_q = format!("q: [{hit}, 0.3]");
    for (q, want) in [
        ("q: [0.0, 0.3, 1.0]", "seeds.home: 3 values for 2 coordinates"),
        ("q: [5.0, 0.3]", "seeds.home: shoulder = 5 is not strictly inside"),
        (hit_q.as_str(), "seed 'home' is in collision"),
    ] {
        std::fs::write(&path, good.replacen("q: [0.0, 0.3]", q, 1)).unwrap();
        let (c, robot) = config(&dir);
        let e = load_or_build(&c, &robot, &|_| {}).expect_err(want).to_string();
        assert!(e.contains(want), "{want}: {e}");
    }
    // A missing URDF names the file.
    std::fs::write(&path, good.replacen("urdf: planar2.urdf", "urdf: nope.urdf", 1)).unwrap();
    let c = BuildConfig::read(&path).unwrap();
    assert!(c.load_robot().unwrap_err().to_string().contains("nope.urdf"));
}

#[test]
fn cli_build_check_show() {
    let dir = workdir("cli");
    let bin = env!("CARGO_BIN_EXE_gcs-planner");
    let cfg = dir.join("planar2_regions.yaml");
    let out = dir.join("regions.json");
    let run = |args: &[&std::ffi::OsStr]| {
        let o = std::process::Command::new(bin).args(args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (stdout, stderr) = run(&[
        "regions".as_ref(),
        "build".as_ref(),
        "--config".as_ref(),
        cfg.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(stdout.contains("built") && stderr.contains("regions, coverage"), "{stdout}\n{stderr}");
    let (stdout, _) = run(&["regions".as_ref(), "build".as_ref(), "--config".as_ref(), cfg.as_os_str()]);
    assert!(stdout.starts_with("loaded"), "{stdout}");
    // The region file is readable by the node's reader.
    let set = gcs_planner::ros::regions::read_region_file(&out).unwrap();
    assert_eq!(set.joint_order, ["shoulder", "elbow"]);
    let (stdout, _) = run(&[
        "regions".as_ref(),
        "check".as_ref(),
        out.as_os_str(),
        "--config".as_ref(),
        cfg.as_os_str(),
        "--samples".as_ref(),
        "500".as_ref(),
        "--coverage-samples".as_ref(),
        "500".as_ref(),
    ]);
    assert!(stdout.contains("| home |") && stdout.contains("coverage:"), "{stdout}");
    let svg = dir.join("slice.svg");
    run(&[
        "regions".as_ref(),
        "show".as_ref(),
        dir.join("planar2_regions.cache.json").as_os_str(),
        "--svg".as_ref(),
        svg.as_os_str(),
        "--urdf".as_ref(),
        dir.join("planar2.urdf").as_os_str(),
        "--scene".as_ref(),
        dir.join("planar2_boxes.json").as_os_str(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("<polygon") && text.matches("<rect").count() > 100,
        "regions and colliding cells drawn"
    );
}
