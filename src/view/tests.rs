use super::*;

#[test]
fn base64_matches_rfc_4648() {
    for (plain, coded) in [
        ("", ""),
        ("f", "Zg=="),
        ("fo", "Zm8="),
        ("foo", "Zm9v"),
        ("foob", "Zm9vYg=="),
        ("fooba", "Zm9vYmE="),
        ("foobar", "Zm9vYmFy"),
    ] {
        assert_eq!(base64(plain.as_bytes()), coded);
    }
}

#[test]
fn the_page_embeds_three_and_the_scene_and_escapes_script_ends() {
    let view = ViewScene {
        frames: vec![0.0, 1.0],
        obstacles: vec![Obstacle {
            name: "</script>".into(),
            color: [0.0; 4],
            mesh: Mesh::default(),
            pose: [0.0; 7],
        }],
        ..ViewScene::default()
    };
    let html = page("a <b>", &view).expect("page");
    assert!(!html.contains("__SCENE__") && !html.contains("__THREE__") && !html.contains("__ORBIT__"));
    assert!(html.contains("<title>a &lt;b&gt;</title>"));
    assert_eq!(html.matches("</script>").count(), 4, "only the page's own script elements end");
    assert!(html.contains(&base64(THREE.as_bytes())));
}
