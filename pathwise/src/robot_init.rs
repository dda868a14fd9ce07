//! `pathwise robot init URDF [--tip LINK] [--base fixed|holonomic|differential]`: the complete
//! configuration the defaults give for a robot, every key commented, ready to adjust.

use pathwise_shared::config::{BaseKind, PathwiseConfig, SimModel};
use std::path::{Path, PathBuf};

/// Where the configuration puts a robot: its description, tool, base and world.
#[derive(Debug, Clone, clap::Args)]
pub struct RobotChoice {
    /// Tool link (default: the end of the description's path through the most actuated
    /// joints, gripper fingers not counted).
    #[arg(long)]
    pub tip: Option<String>,
    /// How the arm is carried: fixed (a stand), holonomic or differential (a generated base,
    /// unless the description has a planar base of its own).
    #[arg(long)]
    pub base: Option<BaseKind>,
}

/// Arguments of `pathwise robot init`.
#[derive(Debug, Clone, clap::Args)]
pub struct RobotInitArgs {
    /// The URDF file.
    pub urdf: PathBuf,
    /// Tool and base.
    #[command(flatten)]
    pub choice: RobotChoice,
    /// The simulated world the configuration is for: physics (rapier3d, the arm under
    /// torques) or kinematic (every joint follows its velocity command).
    #[arg(long, default_value = "physics")]
    pub world: SimModel,
    /// Write the configuration to this file instead of standard output.
    #[arg(long)]
    pub output: Option<PathBuf>,
}

/// `template` (the TOML text of `file`) with the robot of `urdf` (if given) put in:
/// `robot.urdf` as an absolute path, the tool and base of `choice`, and `world` (if given) as
/// `sim.model`. Returns the resolved and validated configuration; errors name the file, key,
/// value and what is allowed.
pub fn configure_robot(
    template: &str,
    file: &Path,
    urdf: Option<&Path>,
    choice: &RobotChoice,
    world: Option<SimModel>,
) -> Result<PathwiseConfig, String> {
    let mut table: toml::Table =
        toml::from_str(template).map_err(|e| format!("{}: {e}", file.display()))?;
    let robot = table
        .entry("robot")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
        .ok_or("[robot] is not a table")?;
    if let Some(urdf) = urdf {
        let abs = std::fs::canonicalize(urdf).map_err(|e| format!("{}: {e}", urdf.display()))?;
        robot.insert("urdf".into(), abs.to_string_lossy().into_owned().into());
    }
    if let Some(t) = &choice.tip {
        robot.insert("tip_link".into(), t.clone().into());
    }
    if let Some(b) = choice.base {
        robot.insert("base".into(), b.as_str().into());
    }
    if let Some(w) = world {
        let sim = table
            .entry("sim")
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or("[sim] is not a table")?;
        sim.insert(
            "model".into(),
            match w {
                SimModel::Physics => "physics",
                SimModel::Kinematic => "kinematic",
            }
            .into(),
        );
    }
    let text = toml::to_string(&table).map_err(|e| e.to_string())?;
    let cfg = PathwiseConfig::from_toml_str(&text, file).map_err(|e| e.to_string())?;
    cfg.validate(file).map_err(|e| e.to_string())?;
    let layout = cfg.robot_layout(file).map_err(|e| e.to_string())?;
    let inputs = cfg.robot.base.inputs() + layout.arm.dof();
    cfg.planner
        .validate(file, inputs)
        .map_err(|e| e.to_string())?;
    Ok(cfg)
}

/// The lines that open a written configuration: what robot, and how it was made.
pub fn header(cfg: &PathwiseConfig) -> Vec<String> {
    let layout = cfg.robot_layout(Path::new("<robot init>")).ok();
    let mut h = vec![format!(
        "pathwise configuration for {} (tool '{}', base {}), written by `pathwise robot init`.",
        layout.as_ref().map_or("the robot".to_string(), |l| format!(
            "'{}'",
            l.description.name
        )),
        cfg.robot.tip_link,
        cfg.robot.base.as_str()
    )];
    if let Some(l) = layout {
        h.push(format!(
            "Chain: {} actuated joints from '{}' to '{}': {}.",
            l.chain.dof(),
            l.chain.root,
            l.chain.tip,
            l.chain.joint_names.join(", ")
        ));
    }
    h.push(
        "Every value below is the default for this robot; each key's comment says where it \
         comes from."
            .into(),
    );
    h
}

/// Runs the command; errors are bad input (exit code 2).
pub fn run(args: &RobotInitArgs) -> Result<(), String> {
    let cfg = configure_robot(
        "",
        Path::new("<robot init>"),
        Some(&args.urdf),
        &args.choice,
        Some(args.world),
    )?;
    let text = cfg.to_commented_toml(&header(&cfg));
    match &args.output {
        Some(p) => std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display())),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}
