//! The Python plant SDK's own unit tests (`plant/python/tests`: the ctypes
//! layouts against the v2 sizes and offsets, the SDK loop against a stand-in
//! controller, the B747 plant against its model), run in the SDK's venv so
//! that `cargo test` covers them too.

use std::process::Command;

use mannhil_e2e::{plant_python, repo};
use serial_test::file_serial;

#[test]
#[file_serial(rt)]
fn the_python_sdk_unit_tests_pass() {
    let output = Command::new(plant_python())
        .args(["-m", "unittest", "discover", "-s", "tests", "-t", "."])
        .current_dir(repo().join("plant/python"))
        .output()
        .expect("the venv's python runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    eprintln!("{stderr}");
    assert!(output.status.success(), "{stderr}");
    assert!(stderr.contains("OK"), "{stderr}");
    let ran: u32 = stderr
        .lines()
        .find_map(|l| {
            l.strip_prefix("Ran ")?
                .split_whitespace()
                .next()?
                .parse()
                .ok()
        })
        .expect("unittest says how many tests ran");
    assert!(ran >= 17, "only {ran} Python tests ran");
}

#[test]
fn what_installing_the_sdk_leaves_in_the_checkout_is_ignored() {
    // `pip install ./plant/python` builds in place: its egg-info and build
    // directories must never show as changes of the checkout.
    for left in [
        "plant/python/mannhil_plant.egg-info/PKG-INFO",
        "plant/python/build/lib/mannhil_plant/__init__.py",
    ] {
        let status = Command::new("git")
            .args(["check-ignore", "-q", left])
            .current_dir(repo())
            .status()
            .expect("git runs");
        assert!(status.success(), "{left} is not ignored");
    }
}
