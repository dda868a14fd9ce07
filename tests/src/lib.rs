//! Helpers for the multi-process tests: the launcher binary, a service prefix and folder per
//! test (so tests run in parallel), commands with a wall-clock limit.

pub mod fake_fci;
pub mod fake_mocap;
pub mod fake_ridgeback;

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A [`TestEnv`] for the calling test, running the launcher binary under test (the
/// `pathwise` code, built fresh by cargo in this package for every test run).
#[macro_export]
macro_rules! test_env {
    ($name:expr) => {
        $crate::TestEnv::new($name, env!("CARGO_BIN_EXE_pathwise-under-test"))
    };
}

/// A unique service prefix and scratch folder for one test. The folder (reports, run logs)
/// is removed when a passing test drops its environment and kept when the test fails, so a
/// failure's logs stay for reading and repeated runs do not fill the temporary folder; set
/// `PATHWISE_KEEP_TEST_DIRS=1` to keep every test's folder.
pub struct TestEnv {
    /// Service prefix.
    pub prefix: String,
    /// Scratch folder.
    pub dir: PathBuf,
    bin: PathBuf,
}

impl TestEnv {
    /// A fresh environment named after the test, running `bin` (use [`test_env!`]).
    pub fn new(name: &str, bin: &str) -> Self {
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos()
            % 1_000_000_000;
        let prefix = format!("pathwise-test-{name}-{}-{stamp}", std::process::id());
        let dir = std::env::temp_dir().join(&prefix);
        std::fs::create_dir_all(&dir).unwrap();
        Self {
            prefix,
            dir,
            bin: PathBuf::from(bin),
        }
    }

    /// `pathwise <args>` with this test's prefix in the environment.
    pub fn command(&self, args: &[&str]) -> Command {
        let mut c = Command::new(&self.bin);
        c.args(args)
            .env("PATHWISE_PREFIX", &self.prefix)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        c
    }

    /// Runs `pathwise <args>` to completion within `limit`, killing it past that.
    pub fn run(&self, args: &[&str], limit: Duration) -> Output {
        let mut child = self.command(args).spawn().expect("spawn pathwise");
        let start = Instant::now();
        loop {
            if child.try_wait().expect("wait").is_some() {
                return child.wait_with_output().expect("output");
            }
            if start.elapsed() > limit {
                let _ = child.kill();
                let out = child.wait_with_output().expect("output");
                panic!(
                    "pathwise {args:?} did not finish within {limit:?}\nstderr:\n{}",
                    String::from_utf8_lossy(&out.stderr)
                );
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// `pathwise sim <command> --clock realtime --hwbridge <address> <args>`: the stack with
    /// hwbridge against a fake robot at `address`; checks the report names the command.
    pub fn sim_on_hardware(
        &self,
        command: &str,
        address: &str,
        args: &[&str],
        wall_limit_s: u64,
    ) -> serde_json::Value {
        let mut all = vec![command, "--clock", "realtime", "--hwbridge", address];
        all.extend_from_slice(args);
        let (out, r) = self.sim(&all, wall_limit_s);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(r["command"], format!("sim {command}"), "{stderr}");
        r
    }

    /// `pathwise sim <args>` with this test's prefix, a wall-clock limit of `wall_limit_s`
    /// (the command's own, with a margin for the test's) and a report in the scratch folder;
    /// returns the process output and the parsed report (`Null` when none was written).
    pub fn sim(&self, args: &[&str], wall_limit_s: u64) -> (Output, serde_json::Value) {
        let report = self.path("report.json");
        let limit = wall_limit_s.to_string();
        let mut all = vec!["sim"];
        all.extend_from_slice(args);
        all.extend([
            "--report",
            report.to_str().expect("utf-8 path"),
            "--prefix",
            &self.prefix,
            "--wall-limit",
            &limit,
        ]);
        let out = self.run(&all, Duration::from_secs(wall_limit_s + 60));
        let value = std::fs::read_to_string(&report)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or(serde_json::Value::Null);
        (out, value)
    }

    /// Path of a file in the scratch folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
}

impl Drop for TestEnv {
    fn drop(&mut self) {
        if std::thread::panicking() || std::env::var_os("PATHWISE_KEEP_TEST_DIRS").is_some() {
            eprintln!("test folder kept: {}", self.dir.display());
            return;
        }
        // a process the test left running may still write there: best effort
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// `value[key]` as f64, panicking with the key's name.
pub fn f(v: &serde_json::Value, path: &str) -> f64 {
    let mut cur = v;
    for k in path.split('.') {
        cur = &cur[k];
    }
    cur.as_f64()
        .unwrap_or_else(|| panic!("report has no number at {path}: {cur}"))
}
