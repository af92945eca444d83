use super::*;
use crate::ros::config::read_config;

fn bundled() -> NodeConfig {
    read_config(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/config/iiwa.yaml"))).expect("config")
}

fn one(name: &str, v: Value) -> Vec<(String, Value)> {
    vec![(name.to_string(), v)]
}

#[test]
fn every_parameter_reads_back_what_it_writes() {
    let cfg = bundled();
    for s in SPECS {
        let mut c = cfg.clone();
        let v = (s.get)(&c);
        set(&mut c, &one(s.name, v.clone()), true).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        assert_eq!(c, cfg, "{}", s.name);
        assert_eq!(get(&c, s.name), Some(v));
    }
    let mut names: Vec<_> = SPECS.iter().map(|s| s.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), SPECS.len(), "names are unique");
}

/// The described ranges are the ones validation enforces.
#[test]
fn described_ranges_are_the_validated_ones() {
    let mut base = bundled();
    base.planner.order = 12;
    base.planner.continuity_order = 0;
    base.planner.h_min = 1e-4;
    for s in SPECS.iter().filter(|s| !s.read_only) {
        let ok = |v: Value| set(&mut base.clone(), &one(s.name, v), false).is_ok();
        match s.kind {
            Kind::Integer { min, max } => {
                assert!(ok(Value::Integer(min)) && ok(Value::Integer(max)), "{}: bounds accepted", s.name);
                assert!(
                    !ok(Value::Integer(min - 1)) && !ok(Value::Integer(max + 1)),
                    "{}: outside refused",
                    s.name
                );
            }
            Kind::Double { min, min_open, .. } => {
                assert_eq!(ok(Value::Double(min)), !min_open, "{}: its minimum", s.name);
                assert!(ok(Value::Double(min + 1e-3)), "{}: above its minimum", s.name);
                assert!(!ok(Value::Double(min - 1e-9)), "{}: below its minimum", s.name);
                assert!(!ok(Value::Double(f64::NAN)), "{}: NaN", s.name);
                assert!(!ok(Value::String("1".into())), "{}: a string", s.name);
            }
            Kind::Bool => assert!(ok(Value::Boolean(true)) && !ok(Value::Integer(1)), "{}", s.name),
            Kind::Text { choices } => {
                assert!(choices.iter().all(|c| ok(Value::String(c.to_string()))), "{}", s.name);
                assert!(!ok(Value::String("bogus".into())), "{}", s.name);
            }
            Kind::TextList => {}
        }
    }
}

#[test]
fn refusals_name_the_parameter_and_change_nothing() {
    let cfg = bundled();
    let mut c = cfg.clone();
    let e = set(&mut c, &one("planner.h_min", Value::Double(30.0)), false).unwrap_err();
    assert!(e.to_string().contains("planner.h_min") && e.to_string().contains("h_max"), "{e}");
    let e = set(&mut c, &one("node_name", Value::String("other".into())), false).unwrap_err();
    assert_eq!(e, ParamError::ReadOnly("node_name".into()));
    let e = set(&mut c, &one("planner.bogus", Value::Double(1.0)), false).unwrap_err();
    assert_eq!(e, ParamError::Unknown("planner.bogus".into()));
    let e = set(&mut c, &one("obstacles.replan", Value::String("yes".into())), false).unwrap_err();
    assert!(e.to_string().contains("expects a bool"), "{e}");
    // Together: the good change is not kept when another is refused.
    let both = vec![
        ("planner.time_weight".to_string(), Value::Double(3.0)),
        ("trajectory_max_points".to_string(), Value::Integer(1)),
    ];
    assert!(set(&mut c, &both, false).is_err());
    assert_eq!(c, cfg);
    // An integer is a good double; h_min and h_max move together.
    let pair = vec![
        ("planner.h_max".to_string(), Value::Integer(40)),
        ("planner.h_min".to_string(), Value::Double(25.0)),
    ];
    set(&mut c, &pair, false).expect("h_max then h_min");
    assert_eq!((c.planner.h_min, c.planner.h_max), (25.0, 40.0));
    set(&mut c, &one("node_name", Value::String("other".into())), true).expect("at start");
    assert_eq!(c.node_name, "other");
}

#[test]
fn listing_follows_rcl_prefixes_and_depth() {
    let (all, prefixes) = list(&[], 0);
    assert_eq!(all.len(), SPECS.len());
    assert_eq!(prefixes, vec!["planner".to_string(), "obstacles".to_string()]);
    let (top, _) = list(&[], 1);
    assert!(top.iter().all(|n| !n.contains('.')) && top.contains(&"trajectory_period_s".to_string()));
    let (planner, p) = list(&["planner".into()], 0);
    assert!(planner.iter().all(|n| n.starts_with("planner.")) && planner.len() == 12, "{planner:?}");
    assert_eq!(p, vec!["planner".to_string()]);
}

#[test]
fn ros_parameter_files_and_overrides() {
    let dir = std::env::temp_dir().join(format!("gcs-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("p.yaml");
    std::fs::write(
        &file,
        "/other_node:\n  ros__parameters:\n    planner.order: 3\n\
         /**:\n  ros__parameters:\n    trajectory_period_s: 0.02\n\
         gcs_planner:\n  ros__parameters:\n    planner:\n      time_weight: 2\n      nonlinear: false\n    mesh_roots: [a, b]\n",
    )
    .expect("write");
    let got = read_params_file(&file, "gcs_planner").expect("file");
    assert_eq!(
        got,
        vec![
            ("trajectory_period_s".to_string(), Value::Double(0.02)),
            ("planner.time_weight".to_string(), Value::Integer(2)),
            ("planner.nonlinear".to_string(), Value::Boolean(false)),
            ("mesh_roots".to_string(), Value::StringArray(vec!["a".into(), "b".into()])),
        ]
    );
    let mut c = bundled();
    set(&mut c, &got, true).expect("applies");
    assert_eq!(
        (c.trajectory_period_s, c.planner.time_weight, c.planner.solver.nonlinear),
        (0.02, 2.0, false)
    );
    std::fs::write(&file, "gcs_planner:\n  time_weight: 2\n").expect("write");
    let e = read_params_file(&file, "gcs_planner").unwrap_err().to_string();
    assert!(e.contains("p.yaml") && e.contains("ros__parameters"), "{e}");
    assert!(read_params_file(&dir.join("missing.yaml"), "gcs_planner").is_err());
    std::fs::remove_dir_all(&dir).ok();

    assert_eq!(parse_override("planner.order:=4").expect("int"), ("planner.order".into(), Value::Integer(4)));
    assert_eq!(parse_override("obstacles.replan:=false").expect("bool").1, Value::Boolean(false));
    assert_eq!(parse_override("base_frame:=world").expect("str").1, Value::String("world".into()));
    assert!(parse_override("planner.order=4").unwrap_err().to_string().contains("name:=value"));
}
