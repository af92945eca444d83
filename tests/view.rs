//! `gcs-planner view`: the page of the iiwa tour and of the UAV, opened in headless Chromium
//! (Debian's package, which `.ci/run` installs) at t = 0 and t = end: the canvas is drawn, the
//! robot's tool point moves to where the trajectory's end puts it, and no script error is
//! logged. Bad input writes no page. Without Chromium the browser part skips and says so.

use gcs_planner::io::{read_problem_file, read_trajectory_file, write_trajectory_file};
use gcs_planner::robot::{fk, RobotModel};
use gcs_planner::trajopt::{plan, PlannerSettings};
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gcs-view-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// Plans `problem` and writes its trajectory to `dir/t.json`.
fn planned(problem: &str, dir: &Path) -> PathBuf {
    let p = read_problem_file(&repo(problem)).expect("problem");
    let r = plan(&p, &PlannerSettings::default());
    assert!(r.trajectory.is_some(), "{problem}: {:?}", r.status);
    let out = dir.join("t.json");
    write_trajectory_file(&out, &r, &p).expect("trajectory written");
    out
}

fn view(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gcs-planner")).arg("view").args(args).output().expect("runs");
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn chromium() -> Option<PathBuf> {
    let names =
        [std::env::var("GCS_CHROMIUM").unwrap_or_default(), "chromium".into(), "chromium-browser".into()];
    names.into_iter().filter(|n| !n.is_empty()).find_map(|n| {
        let ok = Command::new(&n).arg("--version").output().is_ok_and(|o| o.status.success());
        ok.then(|| PathBuf::from(n))
    })
}

/// What the page reports at `#t=…`: (t, tool point, drawn pixels of the centre's 64×64, errors).
fn state(browser: &Path, page: &Path, at: &str, screenshot: &Path) -> (f64, [f64; 3], u64, Vec<String>) {
    let v = state_json(browser, page, at, screenshot);
    let tool = v["tool"].as_array().expect("tool");
    let f = |x: &serde_json::Value| x.as_f64().expect("number");
    (
        f(&v["t"]),
        [f(&tool[0]), f(&tool[1]), f(&tool[2])],
        v["drawn_pixels"].as_u64().expect("pixels"),
        v["errors"].as_array().expect("errors").iter().map(|e| e.to_string()).collect(),
    )
}

/// The page's whole report at `#t=…`, after taking a screenshot.
fn state_json(browser: &Path, page: &Path, at: &str, screenshot: &Path) -> serde_json::Value {
    let url = format!("file://{}#t={at}", page.display());
    let common = [
        "--headless",
        "--no-sandbox",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--window-size=1100,800",
        "--virtual-time-budget=8000",
    ];
    let dom = Command::new(browser).args(common).arg("--dump-dom").arg(&url).output().expect("chromium runs");
    let text = String::from_utf8_lossy(&dom.stdout).into_owned();
    let shot = Command::new(browser)
        .args(common)
        .arg(format!("--screenshot={}", screenshot.display()))
        .arg(&url)
        .output();
    assert!(shot.is_ok_and(|o| o.status.success()) && screenshot.exists(), "no screenshot at t={at}");
    let start = text
        .find("data-state=\"")
        .unwrap_or_else(|| panic!("no state at t={at}: {}", &text[..text.len().min(400)]));
    let rest = &text[start + 12..];
    let json =
        rest[..rest.find('"').expect("end of attribute")].replace("&quot;", "\"").replace("&amp;", "&");
    serde_json::from_str(&json).expect("state JSON")
}

/// The scene the page embeds.
fn embedded_scene(html: &str) -> serde_json::Value {
    let tag = "<script type=\"application/json\" id=\"scene\">";
    let start = html.find(tag).expect("scene script") + tag.len();
    let end = start + html[start..].find("</script>").expect("end of the scene script");
    serde_json::from_str(&html[start..end].replace("<\\/", "</")).expect("scene JSON")
}

#[test]
fn the_iiwa_page_shows_the_robot_moving_along_the_tour() {
    let dir = scratch("iiwa");
    let problem = "tests/data/benchmarks/iiwa_tour_ngcs.json";
    let traj = planned(problem, &dir);
    let page = dir.join("iiwa.html");
    let (ok, err) = view(&[
        repo(problem).to_str().unwrap(),
        traj.to_str().unwrap(),
        "--urdf",
        repo("urdf/iiwa14.urdf").to_str().unwrap(),
        "--scene",
        repo("config/iiwa_scene.json").to_str().unwrap(),
        "--tool-link",
        "iiwa_link_ee",
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let html = std::fs::read_to_string(&page).expect("page");
    assert!(
        !html.contains("src=\"http") && !html.contains("href=\"http"),
        "the page loads nothing from a network"
    );
    let Some(browser) = chromium() else {
        eprintln!("SKIPPED the browser checks: no Chromium (apt-get install chromium, or set GCS_CHROMIUM)");
        return;
    };
    let (t0, p0, drawn0, e0) = state(&browser, &page, "0", &dir.join("t0.png"));
    let (t1, p1, drawn1, e1) = state(&browser, &page, "end", &dir.join("t1.png"));
    assert!(e0.is_empty() && e1.is_empty(), "script errors: {e0:?} {e1:?}");
    assert!(drawn0 > 500 && drawn1 > 500, "canvas drawn: {drawn0}, {drawn1} of 4096 centre pixels");
    assert!(t0 == 0.0 && (t1 - 9.0).abs() < 0.1, "times {t0}, {t1}");
    // The tool point at the end is where forward kinematics puts the tour's last goal (AS).
    let model = RobotModel::from_urdf_file(&repo("urdf/iiwa14.urdf")).expect("urdf");
    let milestones: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(repo("tests/data/iiwa/milestones.json")).unwrap())
            .unwrap();
    let q: Vec<f64> = milestones["milestones_iris_seeds"]["AS"]["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let want = fk(&model, &q).link_poses[model.link("iiwa_link_ee").unwrap()].translation.vector;
    let d1 = ((p1[0] - want.x).powi(2) + (p1[1] - want.y).powi(2) + (p1[2] - want.z).powi(2)).sqrt();
    let moved = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2) + (p1[2] - p0[2]).powi(2)).sqrt();
    eprintln!("tool at t=0 {p0:?}, at the end {p1:?} ({d1:.2e} m from FK of AS); drawn {drawn0}/{drawn1}");
    assert!(d1 < 1e-4, "the tool ends {d1} m from FK of the last goal");
    // The tour starts and ends at AS: half-way the robot is elsewhere.
    let (_, pm, _, em) = state(&browser, &page, "4.5", &dir.join("tmid.png"));
    let away = ((pm[0] - p0[0]).powi(2) + (pm[1] - p0[1]).powi(2) + (pm[2] - p0[2]).powi(2)).sqrt();
    assert!(em.is_empty() && away > 0.05, "the tool moved {away} m by t = 4.5 s (start to end {moved} m)");
}

#[test]
fn ghosts_and_traces_of_more_links() {
    let dir = scratch("ghosts");
    let problem = "tests/data/benchmarks/iiwa_tour_ngcs.json";
    let traj = planned(problem, &dir);
    let page = dir.join("ghosts.html");
    let urdf = repo("urdf/iiwa14.urdf");
    let problem_path = repo(problem);
    let args = [problem_path.to_str().unwrap(), traj.to_str().unwrap(), "--urdf", urdf.to_str().unwrap()];
    let (ok, err) =
        view(&[&args[..], &["--ghosts", "--trace", "iiwa_link_4", "--out", page.to_str().unwrap()]].concat());
    assert!(ok, "{err}");
    let bad = dir.join("bad.html");
    let (ok, err) = view(&[&args[..], &["--trace", "no_such_link", "--out", bad.to_str().unwrap()]].concat());
    assert!(!ok && err.contains("--trace") && !bad.exists(), "an unknown --trace link: {err}");
    // One ghost per distinct region of a segment with a duration (the tour's legs share their
    // regions), each with every body's pose.
    let p = read_problem_file(&repo(problem)).expect("problem");
    let t = read_trajectory_file(&traj, &p).expect("trajectory");
    let mut regions: Vec<String> = t
        .segments
        .iter()
        .filter(|s| p.subgraphs[s.subgraph].order > 0)
        .map(|s| format!("{:?}", p.subgraphs[s.subgraph].regions[s.region]))
        .collect();
    regions.sort_unstable();
    regions.dedup();
    let scene = embedded_scene(&std::fs::read_to_string(&page).expect("page"));
    let traces = scene["traces"].as_array().expect("traces");
    assert!(traces.len() == 1 && traces[0].as_array().is_some_and(|t| t.len() > 30), "one more trace");
    let ghosts = scene["ghosts"].as_array().expect("ghosts");
    let bodies = scene["bodies"].as_array().expect("bodies").len();
    assert!(
        regions.len() > 1 && ghosts.len() == regions.len(),
        "{} ghosts, {} regions",
        ghosts.len(),
        regions.len()
    );
    // Each ghost is a still pose: every body's pose is finite, with a unit quaternion, and the
    // ghosts differ from one another.
    for g in ghosts {
        let g: Vec<f64> = g.as_array().expect("poses").iter().map(|x| x.as_f64().expect("number")).collect();
        assert_eq!(g.len(), 7 * bodies);
        for pose in g.chunks(7) {
            let n = pose[3..].iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!(pose.iter().all(|x| x.is_finite()) && (n - 1.0).abs() < 1e-5, "pose {pose:?}");
        }
    }
    for (i, g) in ghosts.iter().enumerate() {
        assert!(ghosts[..i].iter().all(|o| o != g), "ghost {i} repeats an earlier one");
    }
    // Without --ghosts there are none.
    let plain = dir.join("plain.html");
    let (ok, err) = view(&[&args[..], &["--out", plain.to_str().unwrap()]].concat());
    assert!(ok, "{err}");
    let none = embedded_scene(&std::fs::read_to_string(&plain).expect("page"));
    assert_eq!(none["ghosts"].as_array().map(Vec::len), Some(0));
    let Some(browser) = chromium() else {
        eprintln!("SKIPPED the browser checks: no Chromium (apt-get install chromium, or set GCS_CHROMIUM)");
        return;
    };
    let v = state_json(&browser, &page, "0", &dir.join("ghosts.png"));
    assert_eq!(v["ghosts"].as_u64(), Some(regions.len() as u64), "{v}");
    assert!(v["errors"].as_array().is_some_and(Vec::is_empty), "script errors: {v}");
}

#[test]
fn the_uav_page_shows_the_curve_and_bad_input_writes_nothing() {
    let dir = scratch("uav");
    let problem = repo("tests/data/benchmarks/uav_ngcs.json");
    let traj = planned("tests/data/benchmarks/uav_ngcs.json", &dir);
    let page = dir.join("uav.html");
    let (ok, err) =
        view(&[problem.to_str().unwrap(), traj.to_str().unwrap(), "--out", page.to_str().unwrap()]);
    assert!(ok, "{err}");
    // Bad input: no page written, and the message names the file or the option.
    let bad = dir.join("bad.html");
    let urdf = repo("urdf/iiwa14.urdf");
    // A robot whose collision mesh is not there.
    let meshless = dir.join("meshless.urdf");
    std::fs::write(
        &meshless,
        r#"<robot name="m"><link name="a"><collision><geometry><mesh filename="gone.stl"/></geometry></collision></link>
           <link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
           <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#,
    )
    .expect("urdf written");
    let cases: Vec<(Vec<String>, &str)> = vec![
        // A 3-D trajectory with a 7-joint robot.
        (
            vec![
                problem.display().to_string(),
                traj.display().to_string(),
                "--urdf".into(),
                urdf.display().to_string(),
            ],
            "coordinates",
        ),
        (vec![problem.display().to_string(), dir.join("missing.json").display().to_string()], "missing.json"),
        (
            vec![
                problem.display().to_string(),
                traj.display().to_string(),
                "--urdf".into(),
                dir.join("no.urdf").display().to_string(),
            ],
            "no.urdf",
        ),
        (
            vec![problem.display().to_string(), traj.display().to_string(), "--fps".into(), "0".into()],
            "--fps",
        ),
        (
            vec![
                problem.display().to_string(),
                traj.display().to_string(),
                "--urdf".into(),
                meshless.display().to_string(),
            ],
            "gone.stl",
        ),
    ];
    for (args, says) in cases {
        let mut all: Vec<&str> = args.iter().map(String::as_str).collect();
        all.extend(["--out", bad.to_str().unwrap()]);
        let (ok, err) = view(&all);
        assert!(!ok && err.contains(says), "{args:?}: {err}");
        assert!(!bad.exists(), "{args:?} wrote a page");
    }
    let Some(browser) = chromium() else {
        eprintln!("SKIPPED the browser checks: no Chromium (apt-get install chromium, or set GCS_CHROMIUM)");
        return;
    };
    let (_, p0, drawn0, e0) = state(&browser, &page, "0", &dir.join("t0.png"));
    let (_, p1, _, e1) = state(&browser, &page, "end", &dir.join("t1.png"));
    assert!(e0.is_empty() && e1.is_empty(), "script errors: {e0:?} {e1:?}");
    assert!(drawn0 > 20, "curve drawn: {drawn0} centre pixels");
    assert!(p0 != p1, "the marker moves along the curve");
}
