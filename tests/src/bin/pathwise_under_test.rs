//! The `pathwise` launcher, built inside the test package (see Cargo.toml).

fn main() {
    pathwise::main_entry()
}
