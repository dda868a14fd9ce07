//! Obstacle scenes for `pathwise sim reach --scene` and `sim door --scene`: built-in ones by
//! name, or a TOML file of `[[obstacle]]` tables (the `[[scene.obstacle]]` entries of a
//! configuration), put into the run's configuration so that the bridge builds them into its
//! world and publishes them, and the planner keeps every link clear of them.

use crate::sim_reach::Target;
use pathwise_shared::config::{ObstacleConfig, ObstacleShapeKind, PathwiseConfig, SceneConfig};
use serde::Deserialize;
use std::path::Path;

/// The built-in scenes' names.
pub const BUILT_IN: [&str; 3] = ["table-and-wall", "person", "cabinet"];

/// A scene: its obstacles and, for a built-in reach scene, the targets it is made for.
#[derive(Debug, Clone, Default)]
pub struct Scenario {
    /// Name (the built-in's, or the file's path).
    pub name: String,
    /// The obstacles.
    pub obstacles: Vec<ObstacleConfig>,
    /// Reach targets the scene is made for (none: the command's own).
    pub targets: Vec<Target>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    obstacle: Vec<ObstacleConfig>,
}

fn static_box(name: &str, size: [f64; 3], position: [f64; 3], yaw: f64) -> ObstacleConfig {
    ObstacleConfig {
        name: name.into(),
        shape: ObstacleShapeKind::Box,
        size,
        position: Some(position),
        yaw,
        ..Default::default()
    }
}

fn down(position: [f64; 3], yaw: f64) -> Target {
    Target {
        position,
        rpy: [std::f64::consts::PI, 0.0, yaw],
    }
}

/// The scene `name` names: a built-in ([`BUILT_IN`]) or a file.
pub fn load(name: &str) -> Result<Scenario, String> {
    let s = match name {
        // a wall beside the robot whose end the base must pass to reach behind it, then a
        // table ahead whose top the hand reaches over while the base stops short of it
        "table-and-wall" => Scenario {
            name: name.into(),
            obstacles: vec![
                static_box("wall", [1.2, 0.1, 1.2], [0.0, -0.95, 0.6], 0.0),
                static_box("table", [0.7, 1.4, 0.72], [2.15, 0.0, 0.36], 0.0),
            ],
            targets: vec![
                down([1.30, -1.55, 0.60], -1.2),
                down([1.85, 0.25, 0.90], 0.0),
                down([2.00, -0.30, 0.85], 0.3),
                down([0.40, 0.40, 0.55], 1.0),
            ],
        },
        // a person (0.3 m wide, 1.8 m tall) walking across the robot's way at 1 m/s along
        // x = 1.4 m, from 4 m on one side to 4 m on the other, standing there 8 s and walking
        // back: the first crossing meets the robot on its way to the target beyond the line,
        // the way back when it is at or coming from there
        "person" => Scenario {
            name: name.into(),
            obstacles: vec![ObstacleConfig {
                name: "person".into(),
                shape: ObstacleShapeKind::Capsule,
                radius: 0.15,
                height: 1.8,
                path: vec![
                    [0.0, 1.4, -4.0, 0.9],
                    [3.0, 1.4, -4.0, 0.9],
                    [11.0, 1.4, 4.0, 0.9],
                    [19.0, 1.4, 4.0, 0.9],
                    [27.0, 1.4, -4.0, 0.9],
                    [32.0, 1.4, -4.0, 0.9],
                ],
                repeat: true,
                ..Default::default()
            }],
            targets: vec![
                down([0.75, 0.20, 0.55], 0.0),
                down([2.70, -0.30, 0.60], 0.0),
                down([0.60, -0.40, 0.50], 0.0),
            ],
        },
        // a cabinet beside the door's hinge, in front of its wall (the door of
        // `shared/objects.toml`: hinge at x 1.3, y -0.35, a 0.7 m panel that swings towards the
        // robot on the side away from it): the hand pulls the handle round to 0.25 m from the
        // cabinet's corner
        "cabinet" => Scenario {
            name: name.into(),
            obstacles: vec![static_box(
                "cabinet",
                [0.45, 0.55, 0.9],
                [1.05, -0.75, 0.45],
                0.0,
            )],
            targets: Vec::new(),
        },
        file => {
            let p = Path::new(file);
            let text = std::fs::read_to_string(p).map_err(|e| {
                format!(
                    "--scene {file}: neither a built-in scene ({}) nor a readable file: {e}",
                    BUILT_IN.join(", ")
                )
            })?;
            let f: SceneFile = toml::from_str(&text).map_err(|e| format!("{file}: {e}"))?;
            Scenario {
                name: file.into(),
                obstacles: f.obstacle,
                targets: Vec::new(),
            }
        }
    };
    // the scene alone, checked as the configuration will check it
    let cfg = PathwiseConfig {
        scene: SceneConfig {
            obstacle: s.obstacles.clone(),
        },
        ..Default::default()
    };
    cfg.validate(Path::new(&s.name))
        .map_err(|e| e.to_string())?;
    Ok(s)
}

/// Adds `scenario`'s obstacles to the configuration text `text` (of `file`) and writes the
/// result, complete with its documentation, to `out`.
pub fn write_config(
    text: &str,
    file: &Path,
    scenario: &Scenario,
    out: &Path,
) -> Result<(), String> {
    let mut cfg = PathwiseConfig::from_toml_str(text, file).map_err(|e| e.to_string())?;
    cfg.scene
        .obstacle
        .extend(scenario.obstacles.iter().cloned());
    cfg.validate(file).map_err(|e| e.to_string())?;
    let header = vec![
        format!("{} with the scene '{}'", file.display(), scenario.name),
        "written by pathwise for this run".to_string(),
    ];
    std::fs::write(out, cfg.to_commented_toml(&header))
        .map_err(|e| format!("cannot write {}: {e}", out.display()))
}

/// One line on the obstacles of a run: the smallest clearance, where and when, and the
/// contacts.
pub fn clearance_line(o: &pathwise_simbridge::obstacle_monitor::ObstacleReport) -> String {
    let min = match o.min_clearance_m {
        Some(m) => format!(
            "closest approach {:.3} m ({} to {} at {:.1} s)",
            m, o.min_clearance_link, o.min_clearance_obstacle, o.min_clearance_at_s
        ),
        None => "no obstacle measured".to_string(),
    };
    let contacts = if o.contacts.is_empty() {
        "no contact".to_string()
    } else {
        o.contacts
            .iter()
            .map(|c| {
                let start = match (c.at_start, c.at_end) {
                    (true, false) => " (in contact at the start, left it)",
                    (true, true) => " (in contact at the start, never left it)",
                    _ => "",
                };
                format!(
                    "{} touched {} {} times for {:.2} s from {:.1} s{start}",
                    c.link, c.obstacle, c.count, c.seconds, c.first_s
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    format!("obstacles: {min}; {contacts}")
}

/// One line on the links' clearance from each other over a run: the closest pair and its
/// contacts.
pub fn self_clearance_line(
    r: &pathwise_simbridge::self_contact_monitor::SelfContactReport,
) -> String {
    let min = match r.min_clearance_m {
        Some(m) => format!(
            "closest {:.3} m ({} to {} at {:.1} s)",
            m, r.min_clearance_pair[0], r.min_clearance_pair[1], r.min_clearance_at_s
        ),
        None => "no pair measured".to_string(),
    };
    let contacts = if r.contacts.is_empty() {
        "no contact".to_string()
    } else {
        r.contacts
            .iter()
            .map(|c| {
                format!(
                    "{} touched {} {} times for {:.2} s from {:.1} s",
                    c.link_a, c.link_b, c.count, c.seconds, c.first_s
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    format!(
        "links among themselves ({} pairs): {min}; {contacts}",
        r.pairs
    )
}

/// Whether the run is clear of self-contacts it must avoid: with `collision.self_collision`
/// the planner keeps the links apart, and a link touching another in the bridge's world
/// fails the run. Without it the contacts are measured and reported only: the description's
/// collision shapes are coarser than the links, and the planner was not asked to keep them
/// apart.
pub fn no_self_contact(cfg: &PathwiseConfig, outcome: &crate::stack::StackOutcome) -> bool {
    !cfg.collision.self_collision
        || outcome
            .bridge
            .as_ref()
            .and_then(|b| b.self_contacts.as_ref())
            .is_none_or(|r| r.contacts.is_empty())
}

/// Numbers uniform in [-1, 1) drawn from `seed` (splitmix64): the same seed, the same draws.
pub fn seeded_uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut z = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    move || {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut x = z;
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^= x >> 31;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// How far [`jittered`] moves an obstacle (m, each of x and y) and turns a box (rad).
pub const JITTER_M: f64 = 0.05;
/// See [`JITTER_M`].
pub const JITTER_RAD: f64 = 0.05;

/// `obstacles` moved from `seed`: each by up to [`JITTER_M`] in x and in y (its position, or
/// every waypoint of its path alike, so a closed path stays closed) and a box turned by up
/// to [`JITTER_RAD`].
pub fn jittered(obstacles: &[ObstacleConfig], seed: u64) -> Vec<ObstacleConfig> {
    let mut uniform = seeded_uniform(seed ^ 0x5CE4_E5B9);
    obstacles
        .iter()
        .map(|o| {
            let mut o = o.clone();
            let (dx, dy) = (JITTER_M * uniform(), JITTER_M * uniform());
            if let Some(p) = o.position.as_mut() {
                p[0] += dx;
                p[1] += dy;
            }
            for w in &mut o.path {
                w[1] += dx;
                w[2] += dy;
            }
            let turn = JITTER_RAD * uniform();
            if o.shape == ObstacleShapeKind::Box {
                o.yaw += turn;
            }
            o
        })
        .collect()
}

/// `targets` as a targets file (`sim reach --targets`).
pub fn targets_toml(targets: &[Target]) -> String {
    targets
        .iter()
        .map(|t| {
            format!(
                "[[target]]\nposition = [{}, {}, {}]\nrpy = [{}, {}, {}]\n",
                t.position[0], t.position[1], t.position[2], t.rpy[0], t.rpy[1], t.rpy[2]
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}
