//! The workspace's dependency directions against the crates table of `docs/architecture.md`
//! ("Crates and what each may touch"): every crate of the workspace has a row, and every
//! dependency of one axel crate on another is one its row's "depends on" column names
//! ("every axel crate" allows them all). Normal and build dependencies must be named there;
//! a dev-dependency (tests, benches) may also be on a crate of an earlier row — never on a
//! later one, so no test reaches up the stack either.
//!
//! What the workspace depends on is read from `cargo metadata --format-version 1 --no-deps`
//! (the manifests as Cargo reads them), so the test fails as soon as a manifest names a
//! crate the table forbids, and when the table and the workspace name different crates.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

/// One row of the table: the crate's name and the axel crates it may depend on (`None`: every
/// axel crate).
#[derive(Debug)]
struct Row {
    name: String,
    allowed: Option<BTreeSet<String>>,
}

/// The axel crate names written in `text` (`axel-geom`, `axel-plan`, ...).
fn axel_names(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("axel-") {
        let tail = &rest[i + 5..];
        let end = tail
            .find(|c: char| !(c.is_ascii_lowercase() || c == '_'))
            .unwrap_or(tail.len());
        if end > 0 {
            out.insert(format!("axel-{}", &tail[..end]));
        }
        rest = &tail[end..];
    }
    out
}

/// The rows of the crates table, in the table's order.
fn table(doc: &str) -> Vec<Row> {
    let start = doc
        .find("## Crates and what each may touch")
        .expect("docs/architecture.md has the section \"Crates and what each may touch\"");
    let section = &doc[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    let mut rows = Vec::new();
    for line in section.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        if cells.len() != 3 || cells[0] == "crate" || cells[0].starts_with("---") {
            continue;
        }
        let name = if cells[0].contains("root package") {
            "axel".to_string()
        } else {
            let named = axel_names(cells[0]);
            assert_eq!(named.len(), 1, "one crate per row: {line}");
            named.into_iter().next().unwrap_or_default()
        };
        let allowed = (!cells[2].contains("every axel crate")).then(|| axel_names(cells[2]));
        rows.push(Row { name, allowed });
    }
    rows
}

/// Each workspace package's axel dependencies: (package, dependency, kind), kind `normal`,
/// `build` or `dev`.
fn workspace_dependencies() -> (BTreeSet<String>, Vec<(String, String, String)>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(root)
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("metadata is JSON");
    let packages = meta["packages"].as_array().expect("a package list");
    let names: BTreeSet<String> = packages
        .iter()
        .filter_map(|p| p["name"].as_str().map(str::to_string))
        .collect();
    let mut deps = Vec::new();
    for p in packages {
        let from = p["name"].as_str().unwrap_or_default().to_string();
        for d in p["dependencies"].as_array().into_iter().flatten() {
            let to = d["name"].as_str().unwrap_or_default().to_string();
            if names.contains(&to) {
                let kind = d["kind"].as_str().unwrap_or("normal").to_string();
                deps.push((from.clone(), to, kind));
            }
        }
    }
    (names, deps)
}

/// The dependencies the table forbids, one line each.
fn forbidden(rows: &[Row], deps: &[(String, String, String)]) -> Vec<String> {
    let order: BTreeMap<&str, usize> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| (r.name.as_str(), i))
        .collect();
    let mut bad = Vec::new();
    for (from, to, kind) in deps {
        let Some(&i) = order.get(from.as_str()) else {
            bad.push(format!("{from} has no row in the table"));
            continue;
        };
        let named = rows[i].allowed.as_ref().is_none_or(|a| a.contains(to));
        let earlier = order.get(to.as_str()).is_some_and(|&j| j < i);
        let ok = named || (kind == "dev" && earlier);
        if !ok {
            bad.push(format!(
                "{from} depends on {to} ({kind}), which its row does not allow"
            ));
        }
    }
    bad
}

#[test]
fn every_crate_depends_only_on_what_the_architecture_table_allows() {
    let doc_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/architecture.md");
    let doc = std::fs::read_to_string(&doc_path).expect("docs/architecture.md is readable");
    let rows = table(&doc);
    let (packages, deps) = workspace_dependencies();
    let in_table: BTreeSet<String> = rows.iter().map(|r| r.name.clone()).collect();
    assert_eq!(
        in_table, packages,
        "the crates table and the workspace name different crates"
    );
    // The check itself must be able to refuse: axel-geom depending on axel-plan would be a
    // dependency reaching up, and so would a leaf depending on anything of the workspace.
    let probe = [
        ("axel-geom", "axel-plan", "normal"),
        ("axel-terrain", "axel-dyn", "dev"),
    ]
    .map(|(a, b, k)| (a.to_string(), b.to_string(), k.to_string()));
    assert_eq!(
        forbidden(&rows, &probe).len(),
        2,
        "the table forbids nothing: {rows:?}"
    );
    let bad = forbidden(&rows, &deps);
    assert!(
        bad.is_empty(),
        "dependencies against docs/architecture.md:\n{}",
        bad.join("\n")
    );
}

#[test]
fn axel_names_are_read_from_the_table_text() {
    assert_eq!(
        axel_names("axel-dyn, axel-plan (the executor reads a `Plan`), socketcan — no axel crate"),
        ["axel-dyn", "axel-plan"].map(String::from).into()
    );
}
