//! `cargo xtask`: reproduction, benchmarks, data import.

fn main() {
    println!("xtask");
}
