//! The pictures and the report a plan run writes, end to end: `plan.svg` (its title naming the
//! DEM, anchor, goal and μ; the descent and ascent layers), `profile.svg`, `plan.html`
//! (self-contained: no reference leaves the file; its waypoints' tensions those of plan.json;
//! small enough), `axel report` rebuilding it, an infeasible case's report naming its failing
//! sleeves, and the detection picture's legend.

mod common;

use common::{axel, json, report_data};

/// A 300 m × 1.6 km wall, crest at 1 km (the default profile), seed 1.
const SMALL: [&str; 6] = ["--width-m", "300", "--length-m", "1600", "--seed", "1"];

/// Nothing in the page asks for anything outside it: no external script, style, image, font
/// or fetch.
fn assert_self_contained(html: &str) {
    for bad in [
        "src=\"http",
        "href=\"http",
        "<link",
        "<script src",
        "url(http",
        "fetch(",
        "XMLHttpRequest",
        "import(",
    ] {
        assert!(!html.contains(bad), "plan.html contains {bad:?}");
    }
}

#[test]
fn a_plan_run_writes_its_pictures_and_a_self_contained_report() {
    let dir = tempfile::tempdir().unwrap();
    json(
        &axel()
            .arg("plan")
            .args(SMALL)
            .args([
                "--anchor", "150,1100", "--goal", "140,1500", "--json", "--out",
            ])
            .arg(dir.path())
            .output()
            .unwrap(),
    );
    let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
    let svg = read("plan.svg");
    for want in [
        ">axel plan on synthetic crater wall (seed 1)</text>",
        "anchor (150, 1100) m → goal (140, 1500) m",
        "μ = 0.30",
        r#"id="layer-descent""#,
        r#"id="layer-ascent""#,
        r#"id="layer-terrain""#,
        ">descent (colour: rover tension)</text>",
        ">ascent (dashed, over the descent)</text>",
    ] {
        assert!(svg.contains(want), "plan.svg lacks {want:?}");
    }
    let png = std::fs::read(dir.path().join("plan.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let profile = read("profile.svg");
    for want in [
        ">tension (N)</text>",
        ">tether length (m)</text>",
        ">slope (°)</text>",
        "synthetic crater wall (seed 1)",
    ] {
        assert!(profile.contains(want), "profile.svg lacks {want:?}");
    }

    let html = read("plan.html");
    assert_self_contained(&html);
    assert!(html.len() < 3_000_000, "plan.html is {} bytes", html.len());
    let data = report_data(&html);
    let plan: serde_json::Value = serde_json::from_str(&read("plan.json")).unwrap();
    for leg in ["descent", "ascent"] {
        let (ours, theirs) = (
            data["plan"][leg].as_array().unwrap(),
            plan[leg].as_array().unwrap(),
        );
        assert_eq!(ours.len(), theirs.len(), "{leg}");
        for (a, b) in ours.iter().zip(theirs) {
            // The report rounds to 0.01 N.
            let (ta, tb) = (
                a["tension_n"].as_f64().unwrap(),
                b["tension_n"].as_f64().unwrap(),
            );
            assert!((ta - tb).abs() <= 0.005 + 1e-9, "{leg}: {ta} vs {tb}");
        }
    }
    let keys: Vec<&str> = data["terrain"]["images"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["key"].as_str().unwrap())
        .collect();
    assert!(
        keys.contains(&"terrain") && keys.contains(&"negative"),
        "{keys:?}"
    );
    assert!(data["meta"]["options"]["controllability"].is_object());

    // `axel report` rebuilds it from plan.json.
    let out = dir.path().join("again.html");
    json(
        &axel()
            .args(["report", "--no-terrain", "--json", "--out"])
            .arg(&out)
            .arg(dir.path().join("plan.json"))
            .output()
            .unwrap(),
    );
    let again = std::fs::read_to_string(&out).unwrap();
    assert_self_contained(&again);
    let d2 = report_data(&again);
    assert_eq!(d2["plan"]["descent"], data["plan"]["descent"]);
    assert!(d2["terrain"].is_null());
}

#[test]
fn an_infeasible_run_reports_its_failing_sleeves() {
    let dir = tempfile::tempdir().unwrap();
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args([
            "--anchor", "150,1100", "--goal", "140,1500", "--mu", "0.01", "--json", "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    for stale in ["plan.png", "plan.svg", "profile.png", "profile.svg"] {
        assert!(!dir.path().join(stale).exists(), "{stale}");
    }
    let html = std::fs::read_to_string(dir.path().join("plan.html")).unwrap();
    assert_self_contained(&html);
    let data = report_data(&html);
    let verdicts = data["infeasible"]["verdicts"].as_array().unwrap();
    assert!(!verdicts.is_empty());
    assert!(verdicts.iter().all(|v| v["failure"]["kind"].is_string()));
    assert!(data["plan"].is_null());
}

#[test]
fn the_detection_picture_names_both_classes_and_the_dem() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("fig416.svg");
    json(
        &axel()
            .arg("detect")
            .args(["--width-m", "200", "--length-m", "1500", "--seed", "2"])
            .args(["--json", "--png-out"])
            .arg(&svg)
            .output()
            .unwrap(),
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    for want in [
        "axel detect (Fig. 4.16) on synthetic crater wall (seed 2)",
        ">positive obstacle (",
        ">negative obstacle (",
        ">x across the slope (m)</text>",
        "inset: rows y = ",
    ] {
        assert!(text.contains(want), "fig416.svg lacks {want:?}");
    }
}
