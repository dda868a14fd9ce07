//! `pathwise robot inspect URDF [--tip LINK] [--q ...] --json`.

use pathwise_shared::model::{JointKind, ModelError, RobotDescription, SerialChain};
use serde_json::json;
use std::path::PathBuf;

/// Arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct InspectArgs {
    /// The URDF file.
    pub urdf: PathBuf,
    /// Tip link of the chain (default: the end of the path through the most actuated joints,
    /// gripper fingers not counted, as `robot.tip_link` defaults).
    #[arg(long)]
    pub tip: Option<String>,
    /// Root link of the chain (default: the description's root).
    #[arg(long)]
    pub root: Option<String>,
    /// Joint positions of the chain's actuated joints, comma-separated (default: zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q: Option<Vec<f64>>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command; errors are bad input (exit code 2).
pub fn run(args: &InspectArgs) -> Result<(), String> {
    let desc =
        RobotDescription::from_urdf_file(&args.urdf).map_err(|e: ModelError| e.to_string())?;
    let tip = match &args.tip {
        Some(t) => t.clone(),
        None => desc.default_tip().map_err(|e| e.to_string())?,
    };
    let chain = SerialChain::new(&desc, args.root.as_deref(), &tip).map_err(|e| e.to_string())?;
    let q = args.q.clone().unwrap_or_else(|| vec![0.0; chain.dof()]);
    if q.len() != chain.dof() {
        return Err(format!(
            "--q has {} values, the chain from '{}' to '{tip}' has {} actuated joints: {:?}",
            q.len(),
            chain.root,
            chain.dof(),
            chain.joint_names
        ));
    }
    if let Some((i, v)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(format!("--q value {i} is {v}, allowed: finite numbers"));
    }
    let t = chain.forward_kinematics(&q);
    let quat = t.rotation.quaternion();
    let joints: Vec<_> = desc
        .joints
        .iter()
        .filter(|j| j.kind.is_actuated())
        .map(|j| {
            json!({
                "name": j.name,
                "type": j.kind.as_str(),
                "lower": (j.kind != JointKind::Continuous).then_some(j.limits.lower),
                "upper": (j.kind != JointKind::Continuous).then_some(j.limits.upper),
                "velocity": (j.limits.velocity > 0.0).then_some(j.limits.velocity),
                "effort": j.limits.effort,
                "in_chain": chain.joint_names.contains(&j.name),
            })
        })
        .collect();
    let meshes: usize = desc
        .links
        .iter()
        .flat_map(|l| &l.collisions)
        .filter(|(_, s)| matches!(s, pathwise_shared::model::CollisionShape::Mesh { .. }))
        .count();
    let out = json!({
        "robot": desc.name,
        "root": chain.root,
        "tip": chain.tip,
        "joints": joints,
        "chain_joints": chain.joint_names,
        "q": q,
        "tip_pose": {
            "position": [t.translation.x, t.translation.y, t.translation.z],
            "quaternion_xyzw": [quat.i, quat.j, quat.k, quat.w],
        },
        "mesh_collisions_not_loaded": meshes,
    });
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("serialises")
        );
    } else {
        println!(
            "robot {} — chain {} -> {} ({} actuated joints)",
            desc.name,
            chain.root,
            chain.tip,
            chain.dof()
        );
        for j in &joints {
            println!("  {}", j);
        }
        println!(
            "tip position {:.6} {:.6} {:.6}, quaternion (x y z w) {:.6} {:.6} {:.6} {:.6}",
            t.translation.x, t.translation.y, t.translation.z, quat.i, quat.j, quat.k, quat.w
        );
    }
    Ok(())
}
