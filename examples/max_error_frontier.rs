//! The `--max-error` frontier alone, without the rest of the accuracy report:
//! the table of [`frontier`] (`examples/accuracy_frontier/mod.rs`, which
//! `examples/accuracy.rs` also reports and plots).
//!
//! `cargo run --release --example max_error_frontier [-- BOUND ...]` (default bound 1)
//! prints the table and writes `out/max_error.md`.

#[path = "accuracy_frontier/mod.rs"]
mod frontier;

fn main() {
    let bounds: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let bounds = if bounds.is_empty() { vec![1.0] } else { bounds };
    print!("{}", frontier::table_header());
    let rows = frontier::frontier(&bounds);
    let md = format!("# `--max-error` frontier\n\n{}", frontier::markdown(&rows));
    println!("\n{md}");
    std::fs::create_dir_all("out").ok();
    std::fs::write("out/max_error.md", &md).expect("write out/max_error.md");
}
