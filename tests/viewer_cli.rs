//! `kinema view` without a display fails with a message pointing to
//! `kinema render`, instead of panicking inside the windowing library.

use std::process::Command;

#[test]
fn view_without_display_points_to_render() {
    let out = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .arg("view")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run kinema");
    assert!(!out.status.success(), "view should fail without a display");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("display"), "stderr: {stderr}");
    assert!(stderr.contains("kinema render"), "stderr: {stderr}");
}

#[test]
fn view_rejects_a_bad_size() {
    let out = Command::new(env!("CARGO_BIN_EXE_kinema")).args(["view", "--size", "huge"]).output().expect("run kinema");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--size"));
}
