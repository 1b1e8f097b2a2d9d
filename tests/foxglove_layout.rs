//! The Foxglove layout shipped in `docs/foxglove/axel-layout.json` matches what axel records:
//! every topic it plots is a channel of a recording (`axel hw sim --record`, `axel simulate
//! --out x.mcap`), and every field path it reads (`tension_n`, `drive_states[0]`, `q[0]`, ...)
//! resolves in a recorded message of that topic to a number, string or boolean; every panel
//! the layout's tree names is configured.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use common::{axel, json};

const LAYOUT: &str = include_str!("../docs/foxglove/axel-layout.json");

/// "/topic.field[1].sub" → ("/topic", ["field", "[1]", "sub"]).
fn split(path: &str) -> (String, Vec<String>) {
    let (topic, rest) = path.split_once('.').unwrap_or((path, ""));
    let mut parts = Vec::new();
    for seg in rest.split('.').filter(|s| !s.is_empty()) {
        let (name, idx) = seg.split_once('[').unwrap_or((seg, ""));
        parts.push(name.to_owned());
        if !idx.is_empty() {
            parts.push(format!("[{idx}"));
        }
    }
    (topic.to_owned(), parts)
}

fn resolve<'a>(v: &'a serde_json::Value, parts: &[String]) -> Option<&'a serde_json::Value> {
    parts.iter().try_fold(v, |v, p| {
        if let Some(i) = p.strip_prefix('[').and_then(|s| s.strip_suffix(']')) {
            v.get(i.parse::<usize>().ok()?)
        } else {
            v.get(p)
        }
    })
}

fn panel_names(node: &serde_json::Value, out: &mut Vec<String>) {
    match node {
        serde_json::Value::String(s) => out.push(s.clone()),
        serde_json::Value::Object(o) => {
            for k in ["first", "second"] {
                if let Some(n) = o.get(k) {
                    panel_names(n, out);
                }
            }
        }
        _ => {}
    }
}

#[test]
fn the_foxglove_layouts_topics_and_fields_are_in_recorded_files() {
    let layout: serde_json::Value = serde_json::from_str(LAYOUT).unwrap();
    let configs = layout["configById"].as_object().unwrap();
    let mut named = Vec::new();
    panel_names(&layout["layout"], &mut named);
    for n in &named {
        assert!(
            configs.contains_key(n),
            "the layout places {n}, not configured"
        );
    }
    assert_eq!(
        named.len(),
        configs.len(),
        "every configured panel is placed"
    );
    // The paths the panels read.
    let mut paths = BTreeSet::new();
    let mut topics_only = BTreeSet::new();
    for c in configs.values() {
        for p in c["paths"].as_array().into_iter().flatten() {
            paths.insert(p["value"].as_str().unwrap().to_owned());
        }
        if let Some(p) = c["xAxisPath"]["value"].as_str() {
            paths.insert(p.to_owned());
        }
        if let Some(t) = c["topicPath"].as_str() {
            topics_only.insert(t.to_owned());
        }
    }
    assert!(paths.len() >= 10, "{paths:?}");

    // Two recordings: the hardware session (with a tension spike, so the supervisor trips)
    // and the dynamics simulation.
    let dir = tempfile::tempdir().unwrap();
    let (hw, sim) = (dir.path().join("hw.mcap"), dir.path().join("sim.mcap"));
    let out = axel()
        .args([
            "hw",
            "sim",
            "--seconds",
            "3",
            "--quiet",
            "--fault",
            "tension-spike@1",
            "--record",
        ])
        .arg(&hw)
        .output()
        .unwrap();
    assert!(hw.exists(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(
        &axel()
            .args(["simulate", "--seconds", "0.2", "--json", "--out"])
            .arg(&sim)
            .output()
            .unwrap(),
    );
    assert_eq!(v["samples"], 201);
    let mut messages: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
    for f in [&hw, &sim] {
        let bytes = std::fs::read(f).unwrap();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            messages
                .entry(m.channel.topic.clone())
                .or_default()
                .push(serde_json::from_slice(&m.data).unwrap());
        }
    }
    for t in &topics_only {
        assert!(
            messages.contains_key(t),
            "{t} not recorded: {:?}",
            messages.keys()
        );
    }
    for p in &paths {
        let (topic, parts) = split(p);
        let msgs = messages
            .get(&topic)
            .unwrap_or_else(|| panic!("{p}: topic {topic} not recorded: {:?}", messages.keys()));
        let found = msgs.iter().find_map(|m| resolve(m, &parts));
        match found {
            Some(v) => assert!(
                v.is_number() || v.is_string() || v.is_boolean(),
                "{p} resolves to {v}, not a value a panel plots"
            ),
            None => panic!("{p}: no {topic} message has {parts:?}: {}", msgs[0]),
        }
    }
}
