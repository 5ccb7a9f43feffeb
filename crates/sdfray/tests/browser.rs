//! The explorer's browser tests, run by `cargo test`: the real page in Debian's
//! headless Chromium, driven by Playwright (`tests/browser/run.mjs`), against
//! this build's binary.
//!
//! They need `/usr/bin/chromium` (`apt-get install chromium`) and the npm
//! packages (`cd tests/browser && npm ci`); `.ci/run` installs both. Without them
//! this test fails and says what to install: a skipped browser test would pass
//! silently on the one machine where it matters.

use std::path::Path;
use std::process::Command;

#[test]
fn the_explorer_works_in_a_real_browser() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = root.join("tests/browser");
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    assert!(
        Path::new(&chromium).exists(),
        "browser tests need Chromium at {chromium}: apt-get install chromium (or set CHROMIUM)"
    );
    assert!(
        dir.join("node_modules/playwright-core").exists(),
        "browser tests need their npm packages: cd tests/browser && npm ci"
    );
    let out = Command::new("node")
        .arg(dir.join("run.mjs"))
        .env("SDFRAY_BIN", env!("CARGO_BIN_EXE_sdfray"))
        .env("CHROMIUM", &chromium)
        // CI must not rewrite the committed screenshots
        .env("SCREENSHOTS", std::env::var("SCREENSHOTS").unwrap_or_else(|_| "0".into()))
        .output()
        .expect("node runs (apt-get install nodejs)");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    print!("{stdout}");
    eprint!("{stderr}");
    assert!(out.status.success(), "browser tests failed:\n{stdout}\n{stderr}");
    // the summary counts every test the suite declares as passed, and none failed
    let last = stdout.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
    let declared = std::fs::read_to_string(dir.join("run.mjs"))
        .expect("the suite")
        .lines()
        .filter(|l| l.starts_with("test('"))
        .count();
    assert!(declared > 0, "no tests declared in run.mjs");
    assert_eq!(last, format!("{declared} passed, 0 failed"), "unexpected summary");
}
