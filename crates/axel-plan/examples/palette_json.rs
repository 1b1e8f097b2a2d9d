//! Prints axel's palette as JSON (what `axel.plot` reads from `palette.json`):
//! `cargo run -p axel-plan --example palette_json > crates/axel-py/python/axel/palette.json`.

#[allow(clippy::print_stdout)]
fn main() {
    println!(
        "{}",
        serde_json::to_string_pretty(&axel_plan::io::palette::palette_json())
            .expect("the palette serialises")
    );
}
