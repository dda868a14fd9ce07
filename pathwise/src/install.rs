//! `pathwise install`: puts the binary, the systemd units and the configuration where the units
//! expect them. The units in `deploy/systemd/` are written for the defaults (binary in
//! `/usr/local/bin`, configuration in `/etc/pathwise`, user `pathwise`); other choices are
//! substituted here, so the installed units always name the installed files.

use pathwise_shared::config::{PathwiseConfig, OBJECTS_TOML};
use std::path::{Path, PathBuf};

/// The units, as committed (`deploy/systemd/`).
const UNITS: [(&str, &str); 6] = [
    (
        "pathwise.target",
        include_str!("../../deploy/systemd/pathwise.target"),
    ),
    (
        "pathwise-bridge.service",
        include_str!("../../deploy/systemd/pathwise-bridge.service"),
    ),
    (
        "pathwise-lowlevel.service",
        include_str!("../../deploy/systemd/pathwise-lowlevel.service"),
    ),
    (
        "pathwise-controller.service",
        include_str!("../../deploy/systemd/pathwise-controller.service"),
    ),
    (
        "pathwise-ros2.service",
        include_str!("../../deploy/systemd/pathwise-ros2.service"),
    ),
    (
        "pathwise-view.service",
        include_str!("../../deploy/systemd/pathwise-view.service"),
    ),
];

/// Arguments of `pathwise install`.
#[derive(Debug, Clone, clap::Args)]
pub struct InstallArgs {
    /// Installation prefix: the binary goes to PREFIX/bin.
    #[arg(long, default_value = "/usr/local")]
    pub prefix: PathBuf,
    /// System user (and group) the services run as.
    #[arg(long, default_value = "pathwise")]
    pub user: String,
    /// Folder of the configuration (`pathwise.toml`, `objects.toml`); default /etc/pathwise,
    /// or PREFIX/etc/pathwise when the prefix is not /usr/local or /usr.
    #[arg(long)]
    pub config_dir: Option<PathBuf>,
    /// Folder of the units; default /etc/systemd/system, or PREFIX/lib/systemd/system when the
    /// prefix is not /usr/local or /usr.
    #[arg(long)]
    pub unit_dir: Option<PathBuf>,
    /// Service prefix the installed stack uses.
    #[arg(long, default_value = "pathwise")]
    pub service_prefix: String,
    /// Print what would be written, write nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// Where each file goes.
#[derive(Debug, Clone)]
pub struct InstallPlan {
    /// The binary.
    pub binary: PathBuf,
    /// The units' folder.
    pub unit_dir: PathBuf,
    /// The configuration folder.
    pub config_dir: PathBuf,
}

impl InstallArgs {
    /// Resolves the destinations.
    pub fn plan(&self) -> InstallPlan {
        let system = self.prefix == Path::new("/usr/local") || self.prefix == Path::new("/usr");
        InstallPlan {
            binary: self.prefix.join("bin").join("pathwise"),
            unit_dir: self.unit_dir.clone().unwrap_or_else(|| {
                if system {
                    PathBuf::from("/etc/systemd/system")
                } else {
                    self.prefix.join("lib/systemd/system")
                }
            }),
            config_dir: self.config_dir.clone().unwrap_or_else(|| {
                if system {
                    PathBuf::from("/etc/pathwise")
                } else {
                    self.prefix.join("etc/pathwise")
                }
            }),
        }
    }
}

/// A unit's text with the default paths, user and prefix replaced by the chosen ones.
pub fn render_unit(text: &str, args: &InstallArgs, plan: &InstallPlan) -> String {
    text.replace(
        "/usr/local/bin/pathwise",
        &plan.binary.display().to_string(),
    )
    .replace(
        "/etc/pathwise/pathwise.toml",
        &plan.config_dir.join("pathwise.toml").display().to_string(),
    )
    .replace("User=pathwise", &format!("User={}", args.user))
    .replace("Group=pathwise", &format!("Group={}", args.user))
    .replace(
        "--prefix pathwise",
        &format!("--prefix {}", args.service_prefix),
    )
}

fn validate(args: &InstallArgs) -> Result<(), String> {
    let ok_name = |s: &str| {
        !s.is_empty()
            && s.len() <= 32
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            && !s.starts_with('-')
    };
    if !ok_name(&args.user) {
        return Err(format!(
            "--user '{}': allowed: 1-32 characters of a-z, A-Z, 0-9, '_' and '-', not starting \
             with '-'",
            args.user
        ));
    }
    if !ok_name(&args.service_prefix) {
        return Err(format!(
            "--service-prefix '{}': allowed: 1-32 characters of a-z, A-Z, 0-9, '_' and '-'",
            args.service_prefix
        ));
    }
    if !args.prefix.is_absolute() {
        return Err(format!(
            "--prefix '{}': allowed: an absolute path",
            args.prefix.display()
        ));
    }
    Ok(())
}

/// Runs the command; returns the process exit code.
pub fn run(args: &InstallArgs) -> Result<i32, String> {
    validate(args)?;
    let plan = args.plan();
    let exe = std::env::current_exe().map_err(|e| format!("cannot find own executable: {e}"))?;
    let default_config = PathwiseConfig::default().to_commented_toml(&[
        "pathwise configuration: every key with its default and what it means.".into(),
        "For another robot, `pathwise robot init URDF` prints the same for it.".into(),
    ]);
    let mut files: Vec<(PathBuf, Vec<u8>, u32, bool)> = vec![(
        plan.binary.clone(),
        std::fs::read(&exe).map_err(|e| format!("cannot read {}: {e}", exe.display()))?,
        0o755,
        true,
    )];
    for (name, text) in UNITS {
        files.push((
            plan.unit_dir.join(name),
            render_unit(text, args, &plan).into_bytes(),
            0o644,
            true,
        ));
    }
    // configuration: never overwrite what the operator has edited
    files.push((
        plan.config_dir.join("pathwise.toml"),
        default_config.into_bytes(),
        0o644,
        false,
    ));
    files.push((
        plan.config_dir.join("objects.toml"),
        OBJECTS_TOML.as_bytes().to_vec(),
        0o644,
        false,
    ));
    for (path, bytes, mode, overwrite) in &files {
        let exists = path.exists();
        let action = match (exists, overwrite) {
            (true, false) => "keep",
            (true, true) => "replace",
            _ => "write",
        };
        println!("{action:8} {} ({} bytes)", path.display(), bytes.len());
        if args.dry_run || (exists && !overwrite) {
            continue;
        }
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        // write next to it, then rename: a running binary is replaced, not truncated
        let tmp = path.with_extension("pathwise-new");
        std::fs::write(&tmp, bytes).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&tmp, std::fs::Permissions::from_mode(*mode))
            .map_err(|e| format!("cannot set the mode of {}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, path)
            .map_err(|e| format!("cannot move {} into place: {e}", path.display()))?;
    }
    println!(
        "\nthen, as root:\n  useradd --system --no-create-home --shell /usr/sbin/nologin {u}\n  \
         systemctl daemon-reload\n  systemctl enable --now pathwise.target\n  \
         journalctl -u 'pathwise-*' -f",
        u = args.user
    );
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(prefix: &str) -> InstallArgs {
        InstallArgs {
            prefix: prefix.into(),
            user: "robot".into(),
            config_dir: None,
            unit_dir: None,
            service_prefix: "cell1".into(),
            dry_run: true,
        }
    }

    #[test]
    fn units_name_the_installed_files_and_user() {
        let a = args("/opt/pw");
        let plan = a.plan();
        for (_, text) in UNITS {
            let u = render_unit(text, &a, &plan);
            assert!(!u.contains("/usr/local/bin/pathwise"));
            assert!(!u.contains("User=pathwise"));
            if u.contains("ExecStart") {
                assert!(u.contains("ExecStart=/opt/pw/bin/pathwise "), "{u}");
                assert!(u.contains("--config /opt/pw/etc/pathwise/pathwise.toml"));
                assert!(u.contains("--prefix cell1"));
                assert!(u.contains("User=robot") && u.contains("Group=robot"));
                assert!(u.contains("Type=notify") && u.contains("WatchdogSec="));
            }
        }
        assert_eq!(plan.unit_dir, Path::new("/opt/pw/lib/systemd/system"));
        assert_eq!(
            args("/usr/local").plan().unit_dir,
            Path::new("/etc/systemd/system")
        );
    }

    #[test]
    fn a_bad_user_or_relative_prefix_is_refused_with_what_is_allowed() {
        let mut a = args("/opt/pw");
        a.user = "ro bot".into();
        assert!(validate(&a).unwrap_err().contains("--user 'ro bot'"));
        let b = args("opt");
        assert!(validate(&b).unwrap_err().contains("absolute"));
    }
}
