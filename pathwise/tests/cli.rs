//! The launcher's command line refuses bad flags with a message naming them (and, as a side
//! effect of living in this package, makes `cargo test` build the `pathwise` binary that the
//! multi-process tests in `tests/` run).

use std::process::Command;

fn pathwise(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pathwise"))
        .args(args)
        .output()
        .expect("run pathwise")
}

#[test]
fn a_bad_fault_list_is_refused_with_the_bad_event() {
    let o = pathwise(&["sim", "track", "--fault", "explode@1s", "--seconds", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("explode"));
}

#[test]
fn a_bad_plan_amplitude_is_refused() {
    let o = pathwise(&["plan", "publish", "--amplitude", "3"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--amplitude") && e.contains("allowed"), "{e}");
}

#[test]
fn an_unknown_clock_is_refused() {
    let o = pathwise(&["sim", "track", "--clock", "wall"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("wall"));
}
