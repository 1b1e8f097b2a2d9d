//! The README walked through (issue 23): every command of its ```sh blocks, run in order in
//! one temporary folder with the `axel` built for the tests standing in for
//! `cargo run --release [-- ...]`, must exit as the README says — 0, or the code of an
//! `# exits N: ...` comment on its line — without a panic. Each command is in [`KNOWN`]:
//! run as written, run with the README's placeholders (`X,Y`, `E,N`, `mosaic.tif`) filled
//! in, run on a smaller wall in a debug build, or skipped with its reason (soaks,
//! background servers, hardware buses, benches). A command the README gains that
//! [`KNOWN`] does not list fails [`every_readme_command_is_known`], and so does an entry
//! of [`KNOWN`] the README no longer has.
//!
//! Debug builds (the default `cargo test`) run the commands marked [`How::Smaller`] on the
//! 300 m × 1.6 km wall (the full 1 km × 12 km wall takes 20–35 s per plan there, several
//! minutes over the walk); `AXEL_README_FULL=1` (meant with `--release`) runs them as the
//! README writes them.
//!
//! May touch: README.md (read only), the `axel` binary, a temporary folder.

use std::path::Path;
use std::process::Command;

/// What the walk does with one README command.
#[derive(Debug, Clone, Copy)]
enum How {
    /// Run as the README writes it.
    AsWritten,
    /// Run this command instead, always: the README's placeholders filled in, or a
    /// shorter run of the same thing (`why`).
    Instead(&'static str, &'static str),
    /// In a debug build run this command instead: the same options on the smaller wall
    /// (with a reason where it differs more); as written under `AXEL_README_FULL=1`.
    Smaller(&'static str, &'static str),
    /// Not run, for this reason.
    Skip(&'static str),
}

use How::{AsWritten, Instead, Skip, Smaller};

/// The smaller wall's options: 300 m × 1.6 km, seed 1 (the crest at 1 km, as the full wall).
macro_rules! small {
    ($cmd:literal) => {
        concat!($cmd, " --width-m 300 --length-m 1600 --seed 1")
    };
}

/// Every command of the README's ```sh blocks (inline comments cut), in the README's order.
const KNOWN: &[(&str, How)] = &[
    (
        "cargo run --release",
        Smaller(
            small!("cargo run --release -- run --anchor 150,1100 --goal 150,1450"),
            "a goal 350 m below the anchor with no wrap near it, whose ascent the walk follows below",
        ),
    ),
    (
        "./scripts/test",
        Skip("the whole test suite: this test is part of it"),
    ),
    (
        "AXEL_SOAK=1 .venv/bin/python -m pytest -q crates/axel-py/tests/test_planner_threads.py",
        Skip("a soak (minutes); the default pytest run does its short version"),
    ),
    (
        "cargo run --release -- terrain synth --out wall.tif --seed 7",
        Smaller(
            small!("cargo run --release -- terrain synth --out wall.tif"),
            "",
        ),
    ),
    ("cargo run --release -- terrain info wall.tif", AsWritten),
    (
        "cargo run --release -- terrain info wall.tif --json",
        AsWritten,
    ),
    (
        "cargo run --release -- terrain info LDEM_4.IMG --window=-180,-90,180,-85 --json",
        Skip(
            "LDEM_4.IMG is LOLA's file, not in the repository (tests/cli_terrain.rs reads PDS3 files it writes)",
        ),
    ),
    (
        "cargo run --release -- terrain strip --dem mosaic.tif --from E,N --to E,N --width-m 1000 --out strip.tif",
        Instead(
            "cargo run --release -- terrain strip --dem wall.tif --from 150,-1000 --to 150,-1600 --width-m 200 --out strip.tif",
            "the mosaic is the wall written above; a strip down its fall line",
        ),
    ),
    (
        "cargo run --release -- terrain strip --dem ldem.tif --from LON,LAT --to LON,LAT --width-m 1000 --out strip.tif",
        Skip(
            "needs a geographic (lon/lat) grid, which no README command writes; tests/cli_trust_maps.rs strips one it writes and checks it against PROJ",
        ),
    ),
    (
        "cargo run --release -- plan --dem strip.tif --anchor-map E,N --goal-map E,N",
        Instead(
            "cargo run --release -- plan --dem strip.tif --anchor-map 170,-1100 --goal-map 140,-1500",
            "an anchor and a goal in map coordinates, free on both walls the walk may write (the smaller, seed 1; the README's, seed 7)",
        ),
    ),
    (
        "cargo run --release -- detect --y-range 1000:5000",
        Smaller(
            small!("cargo run --release -- detect --y-range 1000:1500"),
            "",
        ),
    ),
    (
        "cargo run --release -- detect --dem wall.tif --json --png-out fig416.png --geojson-out obstacles.geojson",
        AsWritten,
    ),
    (
        "cargo run --release -- detect --dem mosaic.tif --stream --labels-out labels.tif --json",
        Instead(
            "cargo run --release -- detect --dem wall.tif --stream --labels-out labels.tif --json",
            "the mosaic is the wall written above",
        ),
    ),
    (
        "cargo run --release -- tension --preset axel1 --slope-deg 30 --caster-deg 57.9 --tether-deg 3.3",
        AsWritten,
    ),
    (
        "cargo run --release -- tension --ledge --anchor-height-m 1.0 --json",
        AsWritten,
    ),
    (
        "cargo run --release -- simulate --preset axel2 --slope-deg 30 --seconds 5 --out traj.mcap",
        AsWritten,
    ),
    (
        "cargo run --release -- hw sim --seconds 5 --fault emcy@2.5 --record run.mcap",
        AsWritten,
    ),
    (
        "cargo run --release -- hw sim --runs 100 --json",
        Instead(
            "cargo run --release -- hw sim --runs 1 --json",
            "100 runs of every fault kind take minutes in a debug build; 1 gives the same report",
        ),
    ),
    ("cargo run --release -- hw log run.mcap", AsWritten),
    (
        "cargo run --release && cargo run --release -- hw sim --plan axel-out/plan.json --leg ascent --plan-count 12",
        Smaller(
            "cargo run --release -- run --anchor 150,1100 --goal 150,1450 --width-m 300 --length-m 1600 --seed 1 && cargo run --release -- hw sim --plan axel-out/plan.json --leg ascent --plan-count 3 --plan-speed-m-s 0.3",
            "the smaller wall's main job, as the walk's first command, then 3 waypoints at 0.3 m/s (12 at 0.1 m/s are 700 s simulated, minutes in a debug build)",
        ),
    ),
    (
        "cargo run --release -- hw sim --seconds 60 --serve-slcan 127.0.0.1:7000 &",
        Skip(
            "a background server; tests/cli_hw.rs drives the CANopen tools against it on a free port",
        ),
    ),
    (
        "cargo run --release -- hw sdo --bus slcan+tcp://127.0.0.1:7000 --node 3 --type str read 0x1008",
        Skip("needs the background gateway above (tests/cli_hw.rs)"),
    ),
    (
        "cargo run --release -- hw nmt --bus slcan+tcp://127.0.0.1:7000 stop 10",
        Skip("needs the background gateway above (tests/cli_hw.rs)"),
    ),
    (
        "cargo run --release -- hw dump --bus slcan+tcp://127.0.0.1:7000 --count 20",
        Skip("needs the background gateway above (tests/cli_hw.rs)"),
    ),
    (
        "cargo run --release -- hw run --bus socketcan:can0 --config crates/axel-hw/rover.toml",
        Skip("a hardware bus (real drives on can0)"),
    ),
    (
        "cargo run --release -- hw devices --serve-slcan 127.0.0.1:7001 --seconds 20 --fault emcy@3 &",
        Skip("a background server; tests/cli_hw.rs runs hw devices with hw run on free ports"),
    ),
    (
        "cargo run --release -- hw run --bus slcan+tcp://127.0.0.1:7001 --config crates/axel-hw/rover.toml --seconds 5 --speed 0.1 --stop-at 4 --record run.mcap",
        Skip("needs the background devices above (tests/cli_hw.rs)"),
    ),
    (
        "./scripts/qemu-can/run",
        Skip("boots a qemu VM (minutes); part of ./scripts/test"),
    ),
    (
        "cargo run --release -- sleeves --anchor 550,1100 --goal 500,4700 -k 5 --png-out fig419.png",
        Smaller(
            small!(
                "cargo run --release -- sleeves --anchor 150,1100 --goal 140,1500 -k 5 --png-out fig419.png"
            ),
            "",
        ),
    ),
    (
        "cargo run --release -- plan --anchor 550,1100 --goal 500,4700 --mu 0.3 --out plan-out",
        Smaller(
            small!(
                "cargo run --release -- plan --anchor 150,1100 --goal 140,1500 --mu 0.3 --out plan-out"
            ),
            "",
        ),
    ),
    (
        "cargo run --release -- plan --dem wall.tif --anchor X,Y --goal X,Y --json",
        Instead(
            "cargo run --release -- plan --dem wall.tif --anchor 170,1100 --goal 140,1500 --json",
            "the placeholders: an anchor and a goal on the wall written above (either wall: (150, 1100) is a crater on the seed-7 one)",
        ),
    ),
    (
        "cargo run --release -- plan --mu 0.3 --cost safest --controllability quasi-static",
        Smaller(
            small!(
                "cargo run --release -- plan --anchor 150,1100 --goal 140,1500 --mu 0.3 --cost safest"
            ),
            "without --controllability quasi-static: that model's reachable sets ran over 2 min in a debug build on the smaller wall (the default model's plan takes 2 s)",
        ),
    ),
    (
        "cargo run --release -- plan --dem mosaic.tif --window E0,N0,E1,N1 --anchor-map E,N --goal-map E,N",
        Instead(
            "cargo run --release -- plan --dem wall.tif --window 50,-1700,250,-1000 --anchor-map 170,-1100 --goal-map 140,-1500",
            "the mosaic is the wall written above; a window round the anchor and the goal",
        ),
    ),
    (
        "cargo run --release -- plan --tether-friction 0.2 --json",
        Smaller(
            small!(
                "cargo run --release -- plan --anchor 150,1100 --goal 140,1500 --tether-friction 0.2 --json"
            ),
            "",
        ),
    ),
    (
        "cargo run --release -- sleeves -k 5",
        Smaller(
            small!("cargo run --release -- sleeves --anchor 150,1100 --goal 140,1500 -k 5"),
            "",
        ),
    ),
    (
        "cargo run --release -- sleeves -k 5 --all-classes",
        Smaller(
            small!(
                "cargo run --release -- sleeves --anchor 150,1100 --goal 140,1500 -k 5 --all-classes --max-expansions 20"
            ),
            "the full wall's search runs to its cap for minutes in a debug build; a cap of 20 on the smaller wall makes the same stop before the first sleeve (exit 1)",
        ),
    ),
    (
        "cargo run --release -- plan --snag-height-m 0.5 --json",
        Smaller(
            small!(
                "cargo run --release -- plan --anchor 150,1100 --goal 140,1500 --snag-height-m 0.5 --json"
            ),
            "",
        ),
    ),
    (
        "cargo bench --bench corridors",
        Skip("a benchmark (minutes)"),
    ),
    (
        "cargo run --release -- plan --out run1",
        Smaller(
            small!("cargo run --release -- plan --anchor 150,1100 --goal 140,1500 --out run1"),
            "",
        ),
    ),
    (
        "cargo run --release -- replan --plan run1/plan.json --at X,Y --obstacles new.geojson --out run2",
        Instead(
            "cargo run --release -- replan --plan run1/plan.json --at \"$AT\" --obstacles new.geojson --out run2",
            "the placeholders: --at a third of the way down run1's descent, new.geojson a 4 m rock 10 m beside its descent further down (written by the walk)",
        ),
    ),
    (
        "cargo run --release -- replan --plan run1/plan.json --at X,Y --obstacles new.geojson --json",
        Instead(
            "cargo run --release -- replan --plan run1/plan.json --at \"$AT\" --obstacles new.geojson --json",
            "the placeholders, as above",
        ),
    ),
    (
        "cargo run --release -- mission --anchor 550,1100 --goals \"544,1397;600,1250;500,1500;560,1650;620,1450\" --out mission-out",
        Smaller(
            small!(
                "cargo run --release -- mission --anchor 150,1100 --goals \"140,1500;160,1300;120,1400\" --out mission-out"
            ),
            "three targets on the smaller wall (the five of the full wall's take about a minute in a debug build)",
        ),
    ),
    (
        "cargo run --release -- campaign --anchors \"550,1100;450,1100\" --goals \"544,1397;600,1250;500,1500;560,1650;620,1450;420,1300\" --no-retreat --out campaign-out",
        Smaller(
            small!(
                "cargo run --release -- campaign --anchors \"150,1100;120,1100\" --goals \"140,1500;160,1300;120,1400\" --no-retreat --out campaign-out"
            ),
            "three targets from two anchors on the smaller wall (the six of the full wall's take about 8 s in a debug build)",
        ),
    ),
    (
        "cargo run --release -- mission --dem wall.tif --anchor-map E,N --goals-map targets.geojson --json",
        Instead(
            "cargo run --release -- mission --dem wall.tif --anchor-map 170,-1100 --goals-map targets.geojson --json",
            "the placeholders: the anchor in map coordinates, targets.geojson two points below it (written by the walk)",
        ),
    ),
    (
        "cargo run --release -- hw sim --mission mission-out/mission.json --plan-speed-m-s 0.3 [--json]",
        Skip(
            "a long run (the 1.7 km tour: about 5,600 s simulated); tests/cli_hw_mission.rs follows a short mission",
        ),
    ),
    (
        "cargo bench --bench soak_planner",
        Skip("a soak (10,000 plans)"),
    ),
    (
        "nice -n 5 cargo run --release -p axel-hw --example soak_hw -- --mcap target/soak_hw.mcap",
        Skip("a soak (an hour, --realtime)"),
    ),
    (
        "fuzz/run_all.sh",
        Skip(
            "fuzzing (10 min per target, nightly toolchain); tests/fuzz_corpus.rs replays the corpora",
        ),
    ),
];

/// One command of a README ```sh block.
#[derive(Debug, Clone, PartialEq)]
struct ReadmeCommand {
    /// The command, continuation lines joined, whitespace collapsed, the comment cut.
    text: String,
    /// The exit code its `# exits N: ...` comment gives (0 without one).
    exit_code: i32,
    /// The README's line it starts on.
    line: usize,
}

/// Every command of `readme`'s ```sh blocks, in order.
fn readme_commands(readme: &str) -> Vec<ReadmeCommand> {
    let mut commands = Vec::new();
    let mut in_block = false;
    let mut pending = String::new();
    let mut start = 0;
    for (i, raw) in readme.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with("```") {
            in_block = !in_block && line == "```sh";
            continue;
        }
        if !in_block || (pending.is_empty() && (line.is_empty() || line.starts_with('#'))) {
            continue;
        }
        if pending.is_empty() {
            start = i + 1;
        }
        if let Some(head) = line.strip_suffix('\\') {
            pending.push_str(head);
            pending.push(' ');
            continue;
        }
        pending.push_str(line);
        let joined = std::mem::take(&mut pending);
        let (command, comment) = match joined.find(" #") {
            Some(at) => (&joined[..at], joined[at + 2..].trim()),
            None => (joined.as_str(), ""),
        };
        let exit_code = comment
            .strip_prefix("exits ")
            .and_then(|r| r.split(':').next())
            .map_or(0, |n| {
                n.trim()
                    .parse()
                    .unwrap_or_else(|_| panic!("README line {start}: bad exit code in {comment:?}"))
            });
        commands.push(ReadmeCommand {
            text: command.split_whitespace().collect::<Vec<_>>().join(" "),
            exit_code,
            line: start,
        });
    }
    assert!(!in_block, "README.md ends inside a ```sh block");
    commands
}

fn readme() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("README.md at the repository's root")
}

#[test]
fn every_readme_command_is_known() {
    let commands = readme_commands(&readme());
    assert!(commands.len() >= 20, "{commands:#?}");
    let unknown: Vec<String> = commands
        .iter()
        .filter(|c| !KNOWN.iter().any(|(k, _)| *k == c.text))
        .map(|c| format!("README line {}: {}", c.line, c.text))
        .collect();
    assert!(
        unknown.is_empty(),
        "README commands the walk-through does not know how to run (add each to KNOWN, run, substituted or skipped with its reason):\n{}",
        unknown.join("\n")
    );
    let stale: Vec<&str> = KNOWN
        .iter()
        .filter(|(k, _)| !commands.iter().any(|c| c.text == *k))
        .map(|(k, _)| *k)
        .collect();
    assert!(
        stale.is_empty(),
        "KNOWN lists commands the README no longer has:\n{}",
        stale.join("\n")
    );
    for (k, how) in KNOWN {
        if let Skip(why) | Instead(_, why) = how {
            assert!(!why.is_empty(), "{k}: give the reason");
        }
    }
}

#[test]
fn the_parser_reads_continuations_comments_and_exit_codes() {
    let text = "x\n```sh\n# a comment line\na --b \\\n    --c 1   # note\nd  # exits 4: some targets\n```\n```python\nnot(shell)\n```\n";
    let c = readme_commands(text);
    assert_eq!(
        c,
        vec![
            ReadmeCommand {
                text: "a --b --c 1".into(),
                exit_code: 0,
                line: 4
            },
            ReadmeCommand {
                text: "d".into(),
                exit_code: 4,
                line: 6
            },
        ]
    );
}

/// The shell prelude: `cargo run --release [-- ARGS]` runs the test's `axel` (anything else
/// of cargo fails, naming it).
const PRELUDE: &str = r#"
cargo() {
    if [ "$1" = run ] && [ "$2" = --release ]; then
        shift 2
        if [ $# -eq 0 ]; then "$AXEL"; return; fi
        if [ "$1" = -- ]; then shift; "$AXEL" "$@"; return; fi
    fi
    echo "readme walk-through: cannot stand in for: cargo $*" >&2
    return 127
}
"#;

/// What the walk writes before `command` needs it: the replan's `$AT` and new obstacle,
/// the mission's targets.
fn prepare(dir: &Path, command: &str) -> Vec<(String, String)> {
    if command.contains("replan --plan run1/plan.json") {
        let text = std::fs::read_to_string(dir.join("run1/plan.json"))
            .expect("run1/plan.json, written by `plan --out run1` before");
        let plan: serde_json::Value = serde_json::from_str(&text).unwrap();
        let descent: Vec<[f64; 2]> = plan["descent"]
            .as_array()
            .expect("a descent")
            .iter()
            .map(|w| {
                [
                    w["point"][0].as_f64().unwrap(),
                    w["point"][1].as_f64().unwrap(),
                ]
            })
            .collect();
        let at = descent[descent.len() / 3];
        let below = descent[2 * descent.len() / 3];
        // A 4 m square 10 m beside the descent, in map coordinates (northing = −y).
        let (cx, cy, h) = (below[0] + 10.0, below[1], 2.0);
        let ring: Vec<[f64; 2]> = [[-h, -h], [h, -h], [h, h], [-h, h], [-h, -h]]
            .iter()
            .map(|d| [cx + d[0], -(cy + d[1])])
            .collect();
        let gj = serde_json::json!({"type": "FeatureCollection", "features": [{"type": "Feature",
            "properties": {}, "geometry": {"type": "Polygon", "coordinates": [ring]}}]});
        std::fs::write(dir.join("new.geojson"), gj.to_string()).unwrap();
        return vec![("AT".into(), format!("{},{}", at[0], at[1]))];
    }
    if command.contains("--goals-map targets.geojson") {
        let gj = serde_json::json!({"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [140.0, -1500.0]}},
            {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [160.0, -1300.0]}}]});
        std::fs::write(dir.join("targets.geojson"), gj.to_string()).unwrap();
    }
    Vec::new()
}

#[test]
fn the_readme_walk_through_runs() {
    let full = std::env::var_os("AXEL_README_FULL").is_some_and(|v| v == "1");
    let smaller = cfg!(debug_assertions) && !full;
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let mut ran = 0;
    for c in readme_commands(&readme()) {
        let how = KNOWN.iter().find(|(k, _)| *k == c.text).map_or_else(
            || panic!("README line {}: unknown command {}", c.line, c.text),
            |(_, h)| *h,
        );
        let (command, why) = match how {
            Skip(_) => continue,
            AsWritten | Smaller(..) if !smaller => (c.text.clone(), ""),
            AsWritten => (c.text.clone(), ""),
            Smaller(small, why) => (small.to_owned(), why),
            Instead(other, why) => (other.to_owned(), why),
        };
        let env = prepare(dir.path(), &command);
        let started = std::time::Instant::now();
        let out = Command::new("bash")
            .arg("-c")
            .arg(format!("{PRELUDE}\n{command}"))
            .current_dir(dir.path())
            .env("AXEL", env!("CARGO_BIN_EXE_axel"))
            .envs(env)
            .output()
            .expect("bash runs");
        ran += 1;
        let stderr = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code().unwrap_or(-1);
        eprintln!(
            "README line {} ({:.1} s, exit {code}): {command}{}",
            c.line,
            started.elapsed().as_secs_f64(),
            if why.is_empty() {
                String::new()
            } else {
                format!("  [{why}]")
            }
        );
        if code != c.exit_code || stderr.contains("panicked") {
            let tail: String = stderr
                .lines()
                .rev()
                .take(8)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect::<Vec<_>>()
                .join("\n");
            failures.push(format!(
                "README line {}: `{command}` exited {code}, the README says {}{}:\n{tail}",
                c.line,
                c.exit_code,
                if c.exit_code == 0 {
                    " (mark a documented failure `# exits N: why`)"
                } else {
                    ""
                }
            ));
        }
    }
    assert!(ran >= 20, "only {ran} commands ran");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
