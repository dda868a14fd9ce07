//! The figures every `sim` run writes next to its report:
//! - `object_and_cost.png`: the object's configuration against its target, and the planner's
//!   costs, over time;
//! - `planner_rate.png`: the planner's wall-clock rate and its iterations per clock second;
//! - `tracker_lateness.png`: the histogram of the tracker's lateness;
//! - `velocity_contributions.png`: the base's speed and the end effector's speed with respect
//!   to the base (the arm's contribution), beside the end effector's speed in the world (paper
//!   Fig. 10b).

use super::chart::{render, Panel, PanelContent, Series};
use super::run_series::RunSeries;
use nalgebra::DVector;
use pathwise_shared::model::SerialChain;
use std::path::{Path, PathBuf};

/// What the per-run figures are drawn from, besides the recording.
pub struct RunPlotInputs<'a> {
    /// Folder the PNGs are written to.
    pub out_dir: &'a Path,
    /// The run's MCAP recording.
    pub recording: &'a Path,
    /// The tracker's lateness histogram bins (low us, high us, ticks).
    pub lateness_bins: Vec<(f64, f64, f64)>,
    /// What the tracker's lateness measures on this clock.
    pub lateness_meaning: &'a str,
    /// The object's target, for manipulation runs.
    pub object_target: Option<f64>,
    /// The robot's chain from the world to the tip, for the velocity contributions.
    pub chain: Option<&'a SerialChain>,
}

/// Base joints (world x, y, yaw) leading the chain, when the chain has them.
fn base_dofs(chain: &SerialChain) -> usize {
    let base = ["base_x", "base_y", "base_yaw"];
    if chain.dof() > 3 && chain.joint_names.iter().take(3).eq(base.iter()) {
        3
    } else {
        0
    }
}

/// (t, base speed, end effector speed from the arm, end effector speed) per state sample.
pub fn velocity_contributions(run: &RunSeries, chain: &SerialChain) -> Vec<[f64; 4]> {
    let n = chain.dof();
    let nb = base_dofs(chain);
    let mut out = Vec::with_capacity(run.states.len());
    for s in run
        .states
        .iter()
        .filter(|s| s.q.len() >= n && s.qdot.len() >= n)
    {
        let (_, jac) = chain.jacobian(&s.q[..n]);
        let qdot = DVector::from_column_slice(&s.qdot[..n]);
        let lin = jac.rows(0, 3);
        let total = (lin * &qdot).norm();
        let arm = (lin.columns(nb, n - nb) * qdot.rows(nb, n - nb)).norm();
        let base = if nb == 3 {
            s.qdot[0].hypot(s.qdot[1])
        } else {
            0.0
        };
        out.push([s.t, base, arm, total]);
    }
    out
}

/// `bins` (low, high, count) merged into `n` logarithmic bins per decade from 1 (a bin goes
/// where its low edge falls; the first bin starts at 1).
pub fn per_decade(bins: &[(f64, f64, f64)], n: u32) -> Vec<(f64, f64, f64)> {
    let edge = |k: i32| 10f64.powf(k as f64 / n as f64);
    let mut out: Vec<(i32, f64, f64, f64)> = Vec::new();
    for &(lo, _, count) in bins {
        let k = (lo.max(1.0).log10() * n as f64 + 1e-9).floor() as i32;
        match out.last_mut() {
            Some(last) if last.0 == k => last.3 += count,
            _ => out.push((k, edge(k), edge(k + 1), count)),
        }
    }
    if let (Some(last), Some(b)) = (out.last_mut(), bins.last()) {
        last.2 = last.2.max(b.1); // the overflow bin ends at the maximum
    }
    out.into_iter().map(|(_, lo, hi, c)| (lo, hi, c)).collect()
}

/// Writes the per-run figures; returns their paths.
pub fn render_run(inputs: &RunPlotInputs<'_>) -> Result<Vec<PathBuf>, String> {
    let run = RunSeries::read(inputs.recording)?;
    let dir = inputs.out_dir;
    let mut written = Vec::new();

    // object and cost
    let mut panels = Vec::new();
    if let Some(target) = inputs.object_target {
        let q: Vec<(f64, f64)> = run.states.iter().map(|s| (s.t, s.object_q)).collect();
        let t_end = q.last().map(|p| p.0).unwrap_or(1.0);
        panels.push(Panel::lines(
            "Object configuration",
            "t (s from the first state)",
            "q (rad or m)",
            vec![
                Series::line("object", q),
                Series::line("target", vec![(0.0, target), (t_end, target)]),
            ],
        ));
    }
    let nominal: Vec<(f64, f64)> = run.planner.iter().map(|p| (p.t, p.cost_nominal)).collect();
    let best: Vec<(f64, f64)> = run.planner.iter().map(|p| (p.t, p.cost_min)).collect();
    panels.push(
        Panel::lines(
            "Planner cost",
            "t (s from the first state)",
            "cost",
            vec![
                Series::line("nominal sequence", nominal),
                Series::line("best rollout", best),
            ],
        )
        .with_log_y(),
    );
    let phase: Vec<(f64, f64)> = run.planner.iter().map(|p| (p.t, p.phase as f64)).collect();
    if phase.iter().any(|p| p.1 > 0.0) {
        panels.push(Panel::lines(
            "Task phase (1 approach, 2 insert, 3 manipulate)",
            "t (s from the first state)",
            "phase",
            vec![Series::line("phase", phase)],
        ));
    }
    let p = dir.join("object_and_cost.png");
    render(&p, "Object and cost", &panels)?;
    written.push(p);

    // planner rate
    let p = dir.join("planner_rate.png");
    render(
        &p,
        "Planner rate",
        &[
            Panel::lines(
                "Wall-clock rate (1 / iteration time)",
                "t (s from the first state)",
                "Hz",
                vec![Series::line("iteration rate", run.iteration_hz())],
            ),
            Panel::lines(
                "Iterations per clock second (0.5 s windows)",
                "t (s from the first state)",
                "iterations / s",
                vec![Series::line(
                    "iterations",
                    run.iterations_per_clock_second(0.5),
                )],
            ),
        ],
    )?;
    written.push(p);

    // tracker lateness
    let p = dir.join("tracker_lateness.png");
    render(
        &p,
        "Tracker lateness",
        &[Panel {
            title: inputs.lateness_meaning.to_string(),
            x_label: "us (log)".into(),
            y_label: "ticks".into(),
            log_y: true,
            log_x: true,
            content: PanelContent::Histogram(per_decade(&inputs.lateness_bins, 10)),
        }],
    )?;
    written.push(p);

    // velocity contributions (paper Fig. 10b)
    if let Some(chain) = inputs.chain {
        let v = velocity_contributions(&run, chain);
        let col = |i: usize| v.iter().map(|r| (r[0], r[i])).collect::<Vec<_>>();
        let p = dir.join("velocity_contributions.png");
        render(
            &p,
            "Velocity contributions (paper Fig. 10b)",
            &[Panel::lines(
                "Base speed and end-effector speed with respect to the base",
                "t (s from the first state)",
                "m/s",
                vec![
                    Series::line("base |v_xy|", col(1)),
                    Series::line("end effector w.r.t. base (arm joints)", col(2)),
                    Series::line("end effector in the world", col(3)),
                ],
            )],
        )?;
        written.push(p);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::per_decade;

    #[test]
    fn per_decade_bins_keep_every_count_and_end_at_the_maximum() {
        let bins = [
            (0.0, 10.0, 5.0),
            (10.0, 20.0, 3.0),
            (110.0, 120.0, 2.0),
            (19990.0, 43000.0, 1.0),
        ];
        let out = per_decade(&bins, 10);
        assert_eq!(out.iter().map(|b| b.2).sum::<f64>(), 11.0);
        assert_eq!(out[0].0, 1.0, "the first bin starts at 1 us");
        assert!((out[1].0 - 10.0).abs() < 1e-9 && out[1].2 == 3.0, "{out:?}");
        assert_eq!(out.last().unwrap().1, 43000.0);
        assert!(out.windows(2).all(|w| w[0].1 <= w[1].0 + 1e-9), "{out:?}");
    }
}
