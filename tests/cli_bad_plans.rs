//! `plan.json` as a person hand-edits or receives it: 120 byte-mutated, truncated or
//! re-typed copies of a real plan into `axel replan` and `axel hw sim --plan`. Every one is
//! either followed or refused with an error naming the file; none panics.

mod common;
mod rng;

use std::path::Path;
use std::process::Output;

use common::{axel, json};
use rng::SplitMix;

/// A 300 m × 1.6 km wall, crest at 1 km (the default profile), seed 1 (as `cli_replan`).
const SMALL: [&str; 6] = ["--width-m", "300", "--length-m", "1600", "--seed", "1"];

/// A value of another JSON type than `v`'s (or an absurd one of the same type).
fn retyped(v: &serde_json::Value, pick: usize) -> serde_json::Value {
    use serde_json::json;
    let others = [
        json!(null),
        json!("7"),
        json!(-1),
        json!(1e308),
        json!([]),
        json!({}),
        json!(true),
        json!([1.0, "x"]),
    ];
    let mut choice = others[pick % others.len()].clone();
    if choice == *v {
        choice = json!("not this");
    }
    choice
}

/// Every path (to a scalar or a container, depth first) in `v`, into `out`.
fn paths(v: &serde_json::Value, here: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    out.push(here.clone());
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                here.push(k.clone());
                paths(x, here, out);
                here.pop();
            }
        }
        serde_json::Value::Array(a) => {
            // The first two items of an array stand for the rest.
            for (i, x) in a.iter().enumerate().take(2) {
                here.push(i.to_string());
                paths(x, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

fn at_mut<'a>(v: &'a mut serde_json::Value, path: &[String]) -> &'a mut serde_json::Value {
    path.iter().fold(v, |v, k| match v {
        serde_json::Value::Object(m) => m.get_mut(k).unwrap(),
        serde_json::Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
        _ => unreachable!("paths only descend into containers"),
    })
}

/// 120 damaged copies of `text`: 40 truncated, 40 with bytes replaced, 40 with a field of
/// another type; each with what was done to it.
fn mutations(text: &str) -> Vec<(String, Vec<u8>)> {
    let bytes = text.as_bytes();
    let mut rng = SplitMix(27);
    let mut out = Vec::new();
    for _ in 0..40 {
        let at = rng.below(bytes.len());
        out.push((format!("truncated at byte {at}"), bytes[..at].to_vec()));
    }
    for _ in 0..40 {
        let mut b = bytes.to_vec();
        let n = 1 + rng.below(4);
        let mut what = Vec::new();
        for _ in 0..n {
            let at = rng.below(b.len());
            // Digits, signs and JSON punctuation as often as arbitrary bytes.
            let pool = b"0123456789-+.eE,:[]{}\"nul\x00\xff";
            b[at] = if rng.below(2) == 0 {
                pool[rng.below(pool.len())]
            } else {
                rng.next_u64() as u8
            };
            what.push(at);
        }
        out.push((format!("bytes replaced at {what:?}"), b));
    }
    let plan: serde_json::Value = serde_json::from_str(text).unwrap();
    let mut all = Vec::new();
    paths(&plan, &mut Vec::new(), &mut all);
    all.retain(|p| !p.is_empty());
    for _ in 0..40 {
        let path = &all[rng.below(all.len())];
        let mut v = plan.clone();
        let slot = at_mut(&mut v, path);
        *slot = retyped(slot, rng.below(8));
        out.push((
            format!("{} re-typed", path.join(".")),
            serde_json::to_vec(&v).unwrap(),
        ));
    }
    out
}

/// Whether `out` is a panic (Rust's exit code 101 or the panic message).
fn panicked(out: &Output) -> bool {
    out.status.code() == Some(101) || String::from_utf8_lossy(&out.stderr).contains("panicked")
}

fn plan_into(dir: &Path) -> String {
    let out = axel()
        .arg("plan")
        .args(SMALL)
        .args(["--anchor", "150,1100", "--goal", "140,1500"])
        .args(["--json", "--quiet", "--out"])
        .arg(dir)
        .output()
        .unwrap();
    json(&out);
    std::fs::read_to_string(dir.join("plan.json")).unwrap()
}

#[test]
fn damaged_plans_are_followed_or_refused_by_name_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    // The plan with its wall-clock timings zeroed, so that the damaged copies (byte offsets
    // included) are the same on every run and a failing case can be replayed.
    let mut plan: serde_json::Value = serde_json::from_str(&plan_into(dir.path())).unwrap();
    for t in plan["timings"].as_object_mut().unwrap().values_mut() {
        *t = serde_json::json!(0.0);
    }
    let text = serde_json::to_string_pretty(&plan).unwrap();
    // The rover a third of the way down its descent (as `cli_replan`).
    let descent = plan["descent"].as_array().unwrap();
    let p = &descent[descent.len() / 3]["point"];
    let at = format!("{},{}", p[0], p[1]);
    let obstacles = dir.path().join("rock.geojson");
    // A 2 m rock in the wall's far corner (map frame: easting = x, northing = −y), away
    // from the plan: the replan's work stays small, its input is the damaged plan.
    std::fs::write(
        &obstacles,
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},
           "geometry":{"type":"Polygon","coordinates":[[[4,-1590],[6,-1590],[6,-1588],[4,-1588],[4,-1590]]]}}]}"#,
    )
    .unwrap();
    let cases = mutations(&text);
    assert_eq!(cases.len(), 120);
    let (mut followed, mut refused) = ([0usize; 2], [0usize; 2]);
    for (i, (what, bytes)) in cases.iter().enumerate() {
        let name = format!("damaged-{i}.json");
        std::fs::write(dir.path().join(&name), bytes).unwrap();
        // As a person types it: the file name without `./`, from its folder.
        let replan = axel()
            .current_dir(dir.path())
            .arg("replan")
            .args(SMALL)
            .args(["--plan", &name, "--at", &at, "--obstacles"])
            .arg(&obstacles)
            .args(["--json", "--quiet", "--out", "replanned"])
            .output()
            .unwrap();
        // One waypoint: the whole plan is read and checked all the same, and a followed
        // case drives no further (each waypoint now gets the time its step needs: ~50 s
        // simulated for the next one, and a waypoint not reached fails).
        let sim = axel()
            .current_dir(dir.path())
            .args(["hw", "sim", "--json", "--plan", &name, "--plan-count", "1"])
            .output()
            .unwrap();
        for (k, out) in [&replan, &sim].into_iter().enumerate() {
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!panicked(out), "case {i} ({what}) panicked: {err}");
            if out.status.success() {
                followed[k] += 1;
            } else {
                assert!(
                    err.contains(&name) && err.trim().len() > name.len(),
                    "case {i} ({what}): the error does not name {name}: {err}"
                );
                refused[k] += 1;
            }
        }
    }
    eprintln!("replan: {} followed, {} refused", followed[0], refused[0]);
    eprintln!(
        "hw sim --plan: {} followed, {} refused",
        followed[1], refused[1]
    );
    // Truncations and most re-typings cannot be a plan: each command refuses most cases.
    assert!(refused[0] >= 60 && refused[1] >= 60, "{refused:?}");
}

#[test]
fn a_plants_refusal_is_said_once() {
    // A plan whose rover falls upwards (gravity −2 m/s²): the plant refuses it. axel-hw's
    // error prints its cause in its own message; the CLI once printed it a second time as
    // the error's cause, on stderr and in the JSON error's causes.
    let dir = tempfile::tempdir().unwrap();
    let mut plan: serde_json::Value = serde_json::from_str(&plan_into(dir.path())).unwrap();
    plan["provenance"]["params"]["rover"]["gravity"] = serde_json::json!(-2.0);
    std::fs::write(dir.path().join("falls-up.json"), plan.to_string()).unwrap();
    let run = |json: bool| {
        let mut cmd = axel();
        cmd.current_dir(dir.path()).args([
            "hw",
            "sim",
            "--plan",
            "falls-up.json",
            "--plan-count",
            "1",
        ]);
        if json {
            cmd.arg("--json");
        }
        cmd.output().unwrap()
    };
    let out = run(false);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("falls-up.json"), "{err}");
    assert_eq!(err.matches("gravity = -2").count(), 1, "{err}");
    let out = run(true);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let said = format!("{} {}", v["error"], v["causes"]);
    assert_eq!(said.matches("gravity = -2").count(), 1, "{v}");
}
