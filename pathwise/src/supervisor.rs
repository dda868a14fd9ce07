//! Starting, watching and stopping the stack's processes. Children die with the launcher
//! (PR_SET_PDEATHSIG), are stopped with SIGTERM then SIGKILL, and are reaped.

use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// One supervised process role.
pub struct Role {
    /// Role name (`simbridge`, `lowlevel`, `controller`).
    pub name: &'static str,
    args: Vec<String>,
    log: PathBuf,
    child: Option<Child>,
    /// Last exit code (None while running or never exited; -signal for signal deaths).
    pub exit_code: Option<i32>,
    /// Times started after the first.
    pub restarts: u32,
    /// Last pid.
    pub pid: u32,
    /// True when the launcher killed it on purpose (fault injection).
    pub killed_on_purpose: bool,
    /// Arguments added on a restart only (e.g. the bridge's `--clock-start`).
    restart_args: Vec<String>,
    /// Environment variables set for the process.
    env: Vec<(String, PathBuf)>,
}

impl Role {
    /// A role that runs `pathwise <args...>`, logging to `log`.
    pub fn new(name: &'static str, args: Vec<String>, log: PathBuf) -> Self {
        Self {
            name,
            args,
            log,
            child: None,
            exit_code: None,
            restarts: 0,
            pid: 0,
            killed_on_purpose: false,
            restart_args: Vec::new(),
            env: Vec::new(),
        }
    }

    /// Sets an environment variable for the process (from its next start on).
    pub fn set_env(&mut self, key: &str, value: PathBuf) {
        self.env.push((key.to_string(), value));
    }

    /// Sets the arguments added to the next restarts (not to the first start).
    pub fn set_restart_args(&mut self, args: Vec<String>) {
        self.restart_args = args;
    }

    /// Starts (or restarts) the process.
    pub fn start(&mut self, exe: &Path) -> std::io::Result<()> {
        if self.pid != 0 {
            self.restarts += 1;
        }
        let log = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.log)?;
        let mut cmd = Command::new(exe);
        cmd.args(&self.args);
        if self.restarts > 0 {
            cmd.args(&self.restart_args);
        }
        for (k, v) in &self.env {
            cmd.env(k, v);
        }
        cmd.stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log);
        // SAFETY: prctl is async-signal-safe; it only sets this child's parent-death signal.
        unsafe {
            cmd.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            });
        }
        let child = cmd.spawn()?;
        self.pid = child.id();
        self.child = Some(child);
        self.exit_code = None;
        self.killed_on_purpose = false;
        Ok(())
    }

    /// True while the process runs (reaps it if it has exited).
    pub fn running(&mut self) -> bool {
        match self.child.as_mut().map(|c| c.try_wait()) {
            Some(Ok(None)) => true,
            Some(Ok(Some(status))) => {
                self.exit_code = Some(code(status));
                self.child = None;
                false
            }
            _ => false,
        }
    }

    /// Sends a signal (fault injection or shutdown).
    pub fn signal(&mut self, sig: i32) {
        if let Some(c) = &self.child {
            // SAFETY: kill with a pid we spawned and have not reaped.
            unsafe { libc::kill(c.id() as i32, sig) };
            if sig == libc::SIGKILL {
                self.killed_on_purpose = true;
            }
        }
    }

    /// SIGTERM, wait up to `grace`, then SIGKILL; reaps the process.
    pub fn stop(&mut self, grace: Duration) {
        if !self.running() {
            return;
        }
        self.signal(libc::SIGCONT);
        self.signal(libc::SIGTERM);
        let until = Instant::now() + grace;
        while Instant::now() < until {
            if !self.running() {
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        tracing::warn!("{} did not stop within {:?}; killing it", self.name, grace);
        self.signal(libc::SIGKILL);
        if let Some(mut c) = self.child.take() {
            if let Ok(status) = c.wait() {
                self.exit_code = Some(code(status));
            }
        }
    }

    /// The log file.
    pub fn log(&self) -> &Path {
        &self.log
    }
}

fn code(status: std::process::ExitStatus) -> i32 {
    status
        .code()
        .unwrap_or_else(|| -status.signal().unwrap_or(0))
}
