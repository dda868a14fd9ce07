//! `pathwise experiments [NAME|all]`: the paper's evaluation on our stack. Every run is a
//! real `sim` run (the whole stack as separate processes on the simulated clock), one after the
//! other so that no run's planner rate is measured while another run shares the cores. Each
//! experiment writes a PNG and a table (markdown and JSON) into the output folder, whose
//! `README.md` gathers them.

use super::experiment::{Experiment, ExperimentOutput, FinishedRun, PlannedRun, Size};
use super::models::Models;
use super::momentum::Momentum;
use super::rollouts::Rollouts;
use super::runner;
use super::scenes::Scenes;
use super::shapes::Shapes;
use super::success::Success;
use indicatif::{ProgressBar, ProgressStyle};
use pathwise_shared::clock::ClockMode;
use pathwise_shared::config::object_catalogue;
use pathwise_shared::config::ManipulationModelKind;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Arguments of `pathwise experiments`.
#[derive(Debug, Clone, clap::Args)]
pub struct ExperimentsArgs {
    /// Experiment: momentum, rollouts, shapes, success, models, scenes, or all.
    #[arg(default_value = "all")]
    pub name: String,
    /// Output folder (figures, tables, README.md, and every run's folder under runs/).
    #[arg(long, default_value = "experiments")]
    pub out: PathBuf,
    /// reduced: one seed, two reach targets, short runs, two rollout counts, one object (what
    /// the test suite runs, about a minute); full: the evaluation as the README quotes it.
    #[arg(long, default_value = "full")]
    pub size: String,
    /// Seeds per variant (overrides the size's).
    #[arg(long)]
    pub seeds: Option<u64>,
    /// Reuse the runs a previous invocation left in the output folder with the same
    /// configuration, task and length; run only the missing ones.
    #[arg(long)]
    pub resume: bool,
    /// Runs at a time (1 to 4). Each is a whole stack on the simulated clock, whose outcome
    /// does not depend on the machine's load; more at once only share the cores.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Clock of every run: sim (lock-step, load-independent) or realtime (the planner runs at
    /// the rate the machine gives it, as on the robot; one run at a time, so each has the
    /// machine).
    #[arg(long, default_value = "sim")]
    pub clock: ClockMode,
    /// Rollout model of the success experiment's runs: reduced (the default planner's) or
    /// rapier (the physics engine in the rollouts).
    #[arg(long, default_value = "reduced")]
    pub model: ManipulationModelKind,
    /// Plans per simulated second of the success experiment's runs on the simulated clock
    /// (`kinematic.sim_rate_hz`, default 400): the bridge holds its clock for one plan per
    /// period, so a slow rollout model's runs take that much less wall time at a lower rate.
    #[arg(long)]
    pub sim_rate_hz: Option<f64>,
    /// Rollouts the rapier model of the success experiment's runs steps together in one world
    /// (`manipulation.rapier_batch`, 1 to 16; with `--model rapier`; default the
    /// configuration's).
    #[arg(long)]
    pub rapier_batch: Option<usize>,
}

/// Every experiment, in the order `all` runs them.
pub fn all() -> Vec<Box<dyn Experiment>> {
    vec![
        Box::new(Momentum),
        Box::new(Rollouts),
        Box::new(Shapes),
        Box::new(Success),
        Box::new(Models),
        Box::new(Scenes),
    ]
}

/// Two of the built-in reach targets (in front, then ahead with base motion), for the reduced
/// size.
const REDUCED_TARGETS: &str = "\
[[target]]
position = [0.75, 0.20, 0.55]
rpy = [3.141592653589793, 0.0, 0.0]

[[target]]
position = [1.60, 0.60, 0.80]
rpy = [3.141592653589793, 0.0, 0.5]
";

fn size(a: &ExperimentsArgs, out: &Path) -> Result<Size, String> {
    let objects: Vec<String> = object_catalogue(None)
        .map_err(|e| e.to_string())?
        .into_iter()
        .map(|o| o.name)
        .collect();
    let mut s = match a.size.as_str() {
        "full" => Size {
            seeds: 3,
            reach_seconds: 60.0,
            reach_targets: None,
            door_seconds: 60.0,
            shapes_seconds: 30.0,
            shapes_seeds: 1,
            rollouts: vec![10, 25, 50, 100, 200, 400],
            objects,
            manipulation_object: "drawer".into(),
            clock: a.clock,
            model: a.model,
            sim_rate_hz: a.sim_rate_hz,
            rapier_batch: a.rapier_batch,
        },
        "reduced" => {
            let targets = out.join("reduced_targets.toml");
            std::fs::write(&targets, REDUCED_TARGETS)
                .map_err(|e| format!("{}: {e}", targets.display()))?;
            Size {
                seeds: 1,
                reach_seconds: 6.0,
                reach_targets: Some(targets),
                door_seconds: 5.0,
                shapes_seconds: 1.5,
                shapes_seeds: 1,
                rollouts: vec![20, 100],
                objects: vec!["drawer".into()],
                manipulation_object: "drawer".into(),
                clock: a.clock,
                model: a.model,
                sim_rate_hz: a.sim_rate_hz,
                rapier_batch: a.rapier_batch,
            }
        }
        other => return Err(format!("--size = {other:?}, allowed: full, reduced")),
    };
    if let Some(hz) = a.sim_rate_hz {
        if a.clock != ClockMode::Sim || !(1.0..=1000.0).contains(&hz) {
            return Err(format!(
                "--sim-rate-hz = {hz} with --clock {}: allowed: 1 ..= 1000 on the sim clock \
                 (on the realtime clock the planner runs at the rate the machine gives it)",
                a.clock.as_str()
            ));
        }
    }
    if let Some(b) = a.rapier_batch {
        if a.model != ManipulationModelKind::Rapier {
            return Err(format!(
                "--rapier-batch = {b} with --model {}: allowed with --model rapier only",
                a.model.as_str()
            ));
        }
        // the configuration's own range (`manipulation.rapier_batch`)
        let mut c = super::runner::door_config();
        c.manipulation.rapier_batch = b;
        c.validate("--rapier-batch".as_ref())
            .map_err(|e| e.to_string())?;
    }
    if let Some(n) = a.seeds {
        if !(1..=100).contains(&n) {
            return Err(format!("--seeds = {n}, allowed: 1 ..= 100"));
        }
        s.seeds = n;
        s.shapes_seeds = n;
    }
    Ok(s)
}

/// Runs the command; returns the exit code (0: every run wrote a report and every figure was
/// drawn; 1: some did not, see the README's notes).
pub fn run(a: &ExperimentsArgs) -> Result<i32, String> {
    let chosen: Vec<Box<dyn Experiment>> = all()
        .into_iter()
        .filter(|e| a.name == "all" || e.name() == a.name)
        .collect();
    if chosen.is_empty() {
        let names: Vec<&str> = all().iter().map(|e| e.name()).collect();
        return Err(format!(
            "experiment {:?} unknown, allowed: {}, all",
            a.name,
            names.join(", ")
        ));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let out = a.out.canonicalize().map_err(|e| e.to_string())?;
    let size = size(a, &out)?;
    if !(1..=4).contains(&a.jobs) {
        return Err(format!("--jobs = {}, allowed: 1 ..= 4", a.jobs));
    }
    if a.clock == ClockMode::Realtime && a.jobs != 1 {
        return Err(format!(
            "--jobs = {} with --clock realtime, allowed: 1 (a realtime run's outcome depends on \
             the cores it has)",
            a.jobs
        ));
    }
    let plans: Vec<_> = chosen
        .iter()
        .map(|e| e.plan(&size, &out.join("runs").join(e.name())))
        .collect();
    let total: usize = plans.iter().map(Vec::len).sum();
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} runs  {elapsed_precise} (eta {eta})  {msg}",
        )
        .expect("a valid template"),
    );
    let tty = std::io::stderr().is_terminal();
    let mut failures = Vec::new();
    let mut outputs: Vec<(String, String, Result<ExperimentOutput, String>)> = Vec::new();
    for (e, planned) in chosen.iter().zip(plans) {
        let name = e.name();
        let label = |p: &PlannedRun| format!("{name}: {} seed {}", p.variant, p.seed);
        // printed as each run ends, whichever job ran it
        let done = |p: &PlannedRun, result: &Result<runner::RunResult, String>| {
            let line = match result {
                Ok(r) => format!(
                    "{}: {} ({:.1} s wall)",
                    label(p),
                    if r.success() {
                        "task done"
                    } else {
                        "task not done"
                    },
                    r.report["wall_seconds"].as_f64().unwrap_or(0.0)
                ),
                Err(err) => format!("{}: no result: {err}", label(p)),
            };
            if tty {
                bar.println(line);
            } else {
                eprintln!("experiments: {line}");
            }
            bar.inc(1);
        };
        let results = run_all(&planned, a.jobs, a.resume, &done);
        let mut finished = Vec::with_capacity(planned.len());
        for (p, result) in planned.into_iter().zip(results) {
            if let Err(err) = &result {
                failures.push(format!("{}: {err}", label(&p)));
            }
            finished.push(FinishedRun { planned: p, result });
        }
        let output = e.summarise(&size, &finished, &out);
        if let Err(err) = &output {
            failures.push(format!("{}: {err}", e.name()));
        }
        outputs.push((e.name().into(), e.title().into(), output));
    }
    bar.finish_and_clear();
    write_outputs(&out, &size, &outputs, &failures)?;
    eprintln!(
        "experiments: {} run(s), {} failure(s); figures and tables in {}",
        total,
        failures.len(),
        out.display()
    );
    Ok(if failures.is_empty() { 0 } else { 1 })
}

/// Runs every planned run, `jobs` at a time, and returns their results in plan order.
fn run_all(
    planned: &[PlannedRun],
    jobs: usize,
    resume: bool,
    done: &(dyn Fn(&PlannedRun, &Result<runner::RunResult, String>) + Sync),
) -> Vec<Result<runner::RunResult, String>> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<_> = planned.iter().map(|_| std::sync::OnceLock::new()).collect();
    std::thread::scope(|s| {
        for _ in 0..jobs.min(planned.len()) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(p) = planned.get(i) else { break };
                let result = runner::run(&p.spec, resume);
                done(p, &result);
                let _ = results[i].set(result);
            });
        }
    });
    results
        .into_iter()
        .map(|r| r.into_inner().expect("every run ran"))
        .collect()
}

/// Writes each table (markdown, JSON) and the folder's README.md.
fn write_outputs(
    out: &Path,
    size: &Size,
    outputs: &[(String, String, Result<ExperimentOutput, String>)],
    failures: &[String],
) -> Result<(), String> {
    let write = |p: PathBuf, text: String| {
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    let mut readme = format!(
        "# pathwise experiments\n\n`pathwise experiments` on the {} clock (each section says its \
         seeds); every run's folder (report, recording, figures, logs) is under `runs/`.\n",
        size.clock.as_str()
    );
    for (name, title, output) in outputs {
        readme += &format!("\n## {title}\n\n");
        match output {
            Ok(o) => {
                write(out.join(format!("{name}.md")), o.table.markdown())?;
                write(
                    out.join(format!("{name}.json")),
                    serde_json::to_string_pretty(&o.table.json()).expect("serialises"),
                )?;
                let fig = o
                    .figure
                    .file_name()
                    .map(|f| f.to_string_lossy().to_string())
                    .unwrap_or_default();
                readme += &format!(
                    "{}\n\n![{title}]({fig})\n\n{}",
                    o.caption,
                    o.table.markdown()
                );
            }
            Err(e) => readme += &format!("Not drawn: {e}\n"),
        }
    }
    if !failures.is_empty() {
        readme += "\n## Runs without a result\n\n";
        for f in failures {
            readme += &format!("- {f}\n");
        }
    }
    write(out.join("README.md"), readme)
}
