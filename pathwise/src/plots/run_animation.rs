//! `scene.gif`: a moving picture of a run, drawn from its recording — the robot's links (from
//! the model's kinematics at the recorded joints), its base and the object (panel and handle at
//! the recorded configuration), from two fixed cameras side by side: from above and from the
//! side. One frame per [`FRAME_PERIOD_S`] of the clock, played at that rate, so it runs as fast
//! as the run did on the stack's clock.
//!
//! The frames are drawn with plotters into an RGB buffer and written with a fixed palette
//! (the `gif` crate, no quantiser), a few milliseconds a frame.

use super::run_series::{RunSeries, StateSample};
use pathwise_controller::manipulation::ObjectModel;
use pathwise_shared::config::ObjectConfig;
use pathwise_shared::model::{CollisionShape, RobotDescription, SerialChain};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Clock seconds between frames.
pub const FRAME_PERIOD_S: f64 = 0.2;
/// Frame size (pixels): two square views side by side.
pub const FRAME_SIZE: (u32, u32) = (640, 340);

/// The palette: background, grid, links, joints, tip, base, panel, handle, text.
const PALETTE: [RGBColor; 9] = [
    RGBColor(255, 255, 255),
    RGBColor(225, 225, 225),
    RGBColor(40, 70, 160),
    RGBColor(20, 20, 20),
    RGBColor(210, 40, 40),
    RGBColor(120, 120, 120),
    RGBColor(200, 150, 60),
    RGBColor(100, 60, 20),
    RGBColor(0, 0, 0),
];

/// The scene at one instant, in the world (m).
struct Scene {
    /// Link origins root to tip.
    links: Vec<[f64; 3]>,
    /// The base's box corners, if the robot has a box base.
    base: Option<[[f64; 3]; 8]>,
    /// The panel's 8 corners.
    panel: Option<[[f64; 3]; 8]>,
    /// The handle's two ends.
    handle: Option<[[f64; 3]; 2]>,
}

/// What the animation needs of the run beyond its recording.
pub struct AnimationInputs<'a> {
    /// The robot.
    pub desc: &'a RobotDescription,
    /// Its chain from the world to the tip (the recorded joints' order).
    pub chain: &'a SerialChain,
    /// The object, for manipulation runs.
    pub object: Option<&'a ObjectConfig>,
    /// The object's target, for the caption.
    pub object_target: Option<f64>,
}

/// A point of the object's moving part at configuration zero, moved to configuration `q`
/// (the planner's object model).
fn moved(o: &ObjectModel, q: f64, p: [f64; 3]) -> [f64; 3] {
    o.motion(q).apply(&p)
}

fn box_corners(centre: [f64; 3], size: [f64; 3]) -> [[f64; 3]; 8] {
    let mut out = [[0.0; 3]; 8];
    for (i, c) in out.iter_mut().enumerate() {
        for k in 0..3 {
            let s = if i >> k & 1 == 1 { 0.5 } else { -0.5 };
            c[k] = centre[k] + s * size[k];
        }
    }
    out
}

/// The base link's box (the child of the chain's last base joint), if it has one.
fn base_box(
    desc: &RobotDescription,
    chain: &SerialChain,
) -> Option<(String, nalgebra::Isometry3<f64>, [f64; 3])> {
    let e = chain
        .elements
        .iter()
        .take_while(|e| e.name.starts_with("base_"))
        .last()?;
    let link = desc.link(&e.child)?;
    link.collisions
        .iter()
        .find_map(|(pose, shape)| match shape {
            CollisionShape::Box { size } => {
                Some((e.child.clone(), *pose, [size[0], size[1], size[2]]))
            }
            _ => None,
        })
}

fn scene_at(
    inputs: &AnimationInputs<'_>,
    s: &StateSample,
    poses: &mut Vec<nalgebra::Isometry3<f64>>,
) -> Option<Scene> {
    let n = inputs.chain.dof();
    if s.q.len() < n {
        return None;
    }
    inputs.chain.link_poses(&s.q[..n], poses);
    let base_box = base_box(inputs.desc, inputs.chain);
    // the links from the base on (the planar base's joints sit at the floor's origin)
    let first = base_box
        .as_ref()
        .and_then(|(name, _, _)| inputs.chain.elements.iter().position(|e| e.child == *name))
        .unwrap_or(0);
    let links = poses[first..]
        .iter()
        .map(|p| {
            let t = p.translation.vector;
            [t.x, t.y, t.z]
        })
        .collect();
    let base = base_box.map(|(_, pose, size)| {
        let world = poses[first] * pose;
        box_corners([0.0; 3], size).map(|c| {
            let p = world * nalgebra::Point3::new(c[0], c[1], c[2]);
            [p.x, p.y, p.z]
        })
    });
    let (panel, handle) = match inputs.object {
        Some(o) if s.object_q.is_finite() => {
            let model = ObjectModel::from(o);
            let centre = |off: [f64; 3]| {
                [
                    o.joint_position[0] + off[0],
                    o.joint_position[1] + off[1],
                    o.joint_position[2] + off[2],
                ]
            };
            let panel = box_corners(centre(o.panel_offset), o.panel_size)
                .map(|p| moved(&model, s.object_q, p));
            // the handle's long side
            let h = o.handle_size;
            let k = (0..3).max_by(|&a, &b| h[a].total_cmp(&h[b])).unwrap_or(2);
            let c = centre(o.handle_offset);
            let (mut a, mut b) = (c, c);
            a[k] -= h[k] / 2.0;
            b[k] += h[k] / 2.0;
            (
                Some(panel),
                Some([moved(&model, s.object_q, a), moved(&model, s.object_q, b)]),
            )
        }
        _ => (None, None),
    };
    Some(Scene {
        links,
        base,
        panel,
        handle,
    })
}

/// The 12 edges of a box by corner index (corners ordered by the bits x, y, z).
const BOX_EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// Bounds of both views over the whole run: (x, y) from above, (x, z) from the side; square
/// and equal in scale.
fn bounds<'a>(scenes: impl Iterator<Item = &'a Scene>) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut add = |p: &[f64; 3]| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    };
    for s in scenes {
        s.links.iter().for_each(&mut add);
        s.base.iter().flatten().for_each(&mut add);
        s.panel.iter().flatten().for_each(&mut add);
        s.handle.iter().flatten().for_each(&mut add);
    }
    lo[2] = lo[2].min(0.0);
    let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.5f64, f64::max) + 0.3;
    let mid = |k: usize| (lo[k] + hi[k]) / 2.0;
    let r = |k: usize| [mid(k) - span / 2.0, mid(k) + span / 2.0];
    let z = [lo[2] - 0.1, lo[2] - 0.1 + span];
    (r(0), r(1), z)
}

fn draw_frame(
    buf: &mut [u8],
    scene: &Scene,
    b: &([f64; 2], [f64; 2], [f64; 2]),
    caption: &str,
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let root = BitMapBackend::with_buffer(buf, FRAME_SIZE).into_drawing_area();
    root.fill(&PALETTE[0]).map_err(|x| e(&x))?;
    let (head, views) = root.split_vertically(20);
    head.draw(&Text::new(
        caption.to_string(),
        (8, 4),
        ("sans-serif", 13).into_font().color(&PALETTE[8]),
    ))
    .map_err(|x| e(&x))?;
    let (top, side) = views.split_horizontally(FRAME_SIZE.0 / 2);
    for (area, name, (h, v)) in [
        (&top, "from above (x, y)", (0usize, 1usize)),
        (&side, "from the side (x, z)", (0, 2)),
    ] {
        let (hr, vr) = (b.0, if v == 1 { b.1 } else { b.2 });
        let mut chart = ChartBuilder::on(area)
            .margin(6)
            .caption(name, ("sans-serif", 13))
            .x_label_area_size(18)
            .y_label_area_size(28)
            .build_cartesian_2d(hr[0]..hr[1], vr[0]..vr[1])
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .light_line_style(PALETTE[0])
            .bold_line_style(PALETTE[1])
            .label_style(("sans-serif", 10))
            .x_labels(5)
            .y_labels(5)
            .draw()
            .map_err(|x| e(&x))?;
        let pt = |p: &[f64; 3]| (p[h], p[v]);
        if let Some(c) = &scene.base {
            chart
                .draw_series(BOX_EDGES.iter().map(|&(i, j)| {
                    PathElement::new(vec![pt(&c[i]), pt(&c[j])], PALETTE[5].stroke_width(2))
                }))
                .map_err(|x| e(&x))?;
        }
        if let Some(p) = &scene.panel {
            chart
                .draw_series(BOX_EDGES.iter().map(|&(i, j)| {
                    PathElement::new(vec![pt(&p[i]), pt(&p[j])], PALETTE[6].stroke_width(2))
                }))
                .map_err(|x| e(&x))?;
        }
        if let Some([a, c]) = &scene.handle {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![pt(a), pt(c)],
                    PALETTE[7].stroke_width(4),
                )))
                .map_err(|x| e(&x))?;
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                scene.links.iter().map(pt).collect::<Vec<_>>(),
                PALETTE[2].stroke_width(4),
            )))
            .map_err(|x| e(&x))?;
        chart
            .draw_series(
                scene
                    .links
                    .iter()
                    .map(|p| Circle::new(pt(p), 2, PALETTE[3].filled())),
            )
            .map_err(|x| e(&x))?;
        if let Some(tip) = scene.links.last() {
            chart
                .draw_series(std::iter::once(Circle::new(
                    pt(tip),
                    4,
                    PALETTE[4].filled(),
                )))
                .map_err(|x| e(&x))?;
        }
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Nearest palette index of each pixel.
fn indexed(rgb: &[u8], out: &mut [u8]) {
    for (px, o) in rgb.chunks_exact(3).zip(out.iter_mut()) {
        let mut best = (u32::MAX, 0u8);
        for (i, c) in PALETTE.iter().enumerate() {
            let d = (px[0] as i32 - c.0 as i32).pow(2)
                + (px[1] as i32 - c.1 as i32).pow(2)
                + (px[2] as i32 - c.2 as i32).pow(2);
            if (d as u32) < best.0 {
                best = (d as u32, i as u8);
            }
        }
        *o = best.1;
    }
}

/// The frame times of a run `t0..=t1` at [`FRAME_PERIOD_S`].
pub fn frame_times(t0: f64, t1: f64) -> Vec<f64> {
    let n = ((t1 - t0) / FRAME_PERIOD_S).floor().max(0.0) as usize + 1;
    (0..n).map(|i| t0 + i as f64 * FRAME_PERIOD_S).collect()
}

/// Writes `scene.gif` into `out_dir` from `run`; its path.
pub fn render_animation(
    out_dir: &Path,
    run: &RunSeries,
    inputs: &AnimationInputs<'_>,
) -> Result<PathBuf, String> {
    let (Some(first), Some(last)) = (run.states.first(), run.states.last()) else {
        return Err("no robot states in the recording".into());
    };
    let times = frame_times(first.t, last.t);
    let mut poses = Vec::new();
    let mut frames = Vec::with_capacity(times.len());
    let mut k = 0;
    for &t in &times {
        while k + 1 < run.states.len() && run.states[k + 1].t <= t + 1e-9 {
            k += 1;
        }
        let s = &run.states[k];
        if let Some(scene) = scene_at(inputs, s, &mut poses) {
            frames.push((t, s.object_q, scene));
        }
    }
    if frames.is_empty() {
        return Err("no robot state with the chain's joints in the recording".into());
    }
    let b = bounds(frames.iter().map(|f| &f.2));
    let path = out_dir.join("scene.gif");
    let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let palette: Vec<u8> = PALETTE.iter().flat_map(|c| [c.0, c.1, c.2]).collect();
    let (w, h) = FRAME_SIZE;
    let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &palette)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    enc.set_repeat(gif::Repeat::Infinite)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    let mut idx = vec![0u8; (w * h) as usize];
    let t0 = first.t;
    for (t, q, scene) in &frames {
        let caption = match (inputs.object, inputs.object_target) {
            (Some(o), Some(target)) => format!(
                "t = {:5.1} s   {} at {:.3} (target {:.2})",
                t - t0,
                o.name,
                q,
                target
            ),
            _ => format!("t = {:5.1} s", t - t0),
        };
        draw_frame(&mut rgb, scene, &b, &caption)?;
        indexed(&rgb, &mut idx);
        let mut frame = gif::Frame::from_indexed_pixels(w as u16, h as u16, idx.clone(), None);
        frame.delay = (FRAME_PERIOD_S * 100.0).round() as u16;
        enc.write_frame(&frame)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(path)
}
