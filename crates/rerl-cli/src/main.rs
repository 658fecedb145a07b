//! The `rerl` command-line tool.

fn main() {
    println!("rerl");
}
