//! `pathwise`: the launcher and tools. `cargo run --release -- <command>`.

fn main() {
    pathwise::main_entry()
}
