//! Figures and the HTML report through the binary; the report rendered by headless Chromium
//! (Debian's `chromium`) in a test of its own that `cargo test` lists as ignored, so that a
//! machine without the browser shows the check as not run instead of passing it: run it with
//! `cargo test --release -p auv-energy --test cli_report -- --ignored` (CI does, after
//! installing `chromium`); it fails when no Chromium is found.

mod common;
use common::*;
use std::process::Command;

/// Chromium: `$CHROMIUM`, else Debian's or Ubuntu's path; a panic naming them when none is.
fn chromium() -> String {
    let candidates = [
        std::env::var("CHROMIUM").unwrap_or_default(),
        "/usr/bin/chromium".into(),
        "/usr/bin/chromium-browser".into(),
    ];
    candidates
        .into_iter()
        .find(|c| !c.is_empty() && std::path::Path::new(c).exists())
        .expect("no Chromium: install Debian's `chromium` or set CHROMIUM to its path")
}

fn headless(bin: &str, profile: &std::path::Path) -> Command {
    let mut c = Command::new(bin);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
    ]);
    c.arg(format!("--user-data-dir={}", profile.display()));
    c
}

/// The plan's figures and report into a new directory: `(that directory, the report)`.
fn plan_report(name: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = temp_dir(name);
    let plots = dir.join("plots");
    let html = dir.join("plan.html");
    let ex = repo("examples/case-study-reversing.toml");
    let out = run(&[
        "plan",
        ex.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
        "--report",
        html.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    (dir, html)
}

#[test]
fn plan_and_case_study_draw_figures_and_a_report() {
    let (dir, html) = plan_report("report");
    let plots = dir.join("plots");
    for f in [
        "energy_distance",
        "energy_time",
        "speed_schedule",
        "current_along_path",
    ] {
        let png = std::fs::read(plots.join(format!("{f}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{f}");
        assert!(png.len() > 10_000, "{f}.png is nearly empty");
        let svg = std::fs::read_to_string(plots.join(format!("{f}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("</svg>"));
    }
    let text = std::fs::read_to_string(&html).unwrap();
    assert_eq!(text.matches("<svg").count(), 4);
    assert!(text.contains("Battery energy along the path") && !text.contains("src=\"http"));
    let cs = dir.join("cs");
    let out = run(&[
        "case-study",
        "--out",
        cs.to_str().unwrap(),
        "--report",
        dir.join("cs.html").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for f in [
        "case_study_energy.png",
        "case_study_energy.svg",
        "case_study_speed.png",
        "case_study_energy_optimal.svg",
    ] {
        assert!(cs.join(f).exists(), "{f}");
    }
}

#[test]
#[ignore = "needs Chromium (Debian's `chromium`): run with -- --ignored"]
fn the_report_renders_in_headless_chromium() {
    let (dir, html) = plan_report("report-chromium");
    let bin = chromium();
    // The DOM Chromium builds holds the four figures' SVG elements and their text.
    let dom = headless(&bin, &dir.join("profile1"))
        .arg("--dump-dom")
        .arg(format!("file://{}", html.display()))
        .output()
        .expect("run chromium");
    let dom_text = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.status.success(),
        "{}",
        String::from_utf8_lossy(&dom.stderr)
    );
    assert_eq!(
        dom_text.matches("<svg").count(),
        4,
        "{}",
        &dom_text[..dom_text.len().min(500)]
    );
    assert!(dom_text.contains("Speed schedule"));
    // And a screenshot of it is a picture, not a blank page.
    let shot = dir.join("shot.png");
    let s = headless(&bin, &dir.join("profile2"))
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1100,2400")
        .arg(format!("file://{}", html.display()))
        .output()
        .expect("run chromium");
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    let png = std::fs::read(&shot).unwrap();
    assert!(png.len() > 30_000, "screenshot of {} bytes", png.len());
}

#[test]
fn simulate_draws_its_figures() {
    let dir = temp_dir("sim-plots");
    let ex = repo("examples/bluerov2-closed-loop.toml");
    let out = run(&[
        "simulate",
        ex.to_str().unwrap(),
        "--plot",
        dir.to_str().unwrap(),
        "--report",
        dir.join("r.html").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for f in [
        "track",
        "tracking_error",
        "ledger",
        "energy_distance",
        "speed",
        "current_estimate",
    ] {
        assert!(
            dir.join(format!("{f}.png")).exists() && dir.join(format!("{f}.svg")).exists(),
            "{f}"
        );
    }
    let html = std::fs::read_to_string(dir.join("r.html")).unwrap();
    assert_eq!(html.matches("<svg").count(), 6);
    let bad = run(&[
        "plan",
        repo("examples/case-study-reversing.toml").to_str().unwrap(),
        "--plot",
        "/proc/nope/plots",
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(stderr(&bad).contains("--plot"));
}
