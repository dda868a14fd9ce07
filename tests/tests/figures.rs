//! The figures: every `sim` run draws its PNGs from its recording, `pathwise plot`
//! draws them again from a run folder, and `pathwise experiments --size reduced` runs the
//! paper's evaluation end to end (real runs of the whole stack) into figures and tables.
//! Figures are decoded and checked for drawn series, tables for measured numbers.

use pathwise_tests::{f, test_env};
use serde_json::Value;
use std::path::Path;
use std::time::Duration;

/// The first series colour of every figure (`plots::chart`).
const SERIES_BLUE: [u8; 3] = [31, 119, 180];

/// Decodes `path`; checks that it is more than a blank canvas: the first series colour drawn
/// over many pixels, and other non-white pixels. Returns (width, height).
fn assert_figure(path: &Path) -> (u32, u32) {
    assert_figure_with(path, 200)
}

/// [`assert_figure`] with at least `min_blue` pixels of the first series (0 for bars that
/// may be empty, e.g. a success rate of 0).
fn assert_figure_with(path: &Path, min_blue: usize) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    let px: Vec<&[u8]> = buf[..info.buffer_size()].chunks(3).collect();
    let blue = px.iter().filter(|p| **p == SERIES_BLUE).count();
    let ink = px.iter().filter(|p| **p != [255, 255, 255]).count();
    assert!(
        blue >= min_blue,
        "{}: {blue} pixels of the first series",
        path.display()
    );
    assert!(
        ink > blue + 2000,
        "{}: {ink} non-white pixels",
        path.display()
    );
    (info.width, info.height)
}

/// Decodes the run's animation: one frame per 0.2 s of the run's `sim_seconds` (the
/// recording's span, within two frames), each with the palette's robot blue drawn, and the
/// last frame differs from the first where the robot moved.
fn assert_animation(path: &Path, sim_seconds: f64) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts
        .read_info(std::io::BufReader::new(file))
        .unwrap_or_else(|e| panic!("{}: not a GIF: {e}", path.display()));
    let mut frames: Vec<Vec<u8>> = Vec::new();
    while let Some(frame) = dec.read_next_frame().unwrap() {
        assert_eq!(frame.delay, 20, "{}: 0.2 s a frame", path.display());
        let blue = frame
            .buffer
            .chunks(4)
            .filter(|p| p[..3] == [40, 70, 160])
            .count();
        assert!(
            blue > 100,
            "{}: frame {} shows no robot",
            path.display(),
            frames.len()
        );
        frames.push(frame.buffer.to_vec());
    }
    let expected = sim_seconds / 0.2;
    assert!(
        (frames.len() as f64 - expected).abs() <= 2.0 + 1.0,
        "{}: {} frames for {sim_seconds} s",
        path.display(),
        frames.len()
    );
    let (a, b) = (&frames[0], frames.last().unwrap());
    let differ = a.chunks(4).zip(b.chunks(4)).filter(|(x, y)| x != y).count();
    assert!(
        differ > 500,
        "{}: first and last frame differ in {differ} pixels",
        path.display()
    );
}

#[test]
fn a_sim_run_draws_its_figures_and_pathwise_plot_draws_them_again() {
    let env = test_env!("figures-run");
    let (out, r) = env.sim(&["door", "--object", "drawer", "--seconds", "3"], 180);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let plots: Vec<String> = r["artifacts"]["plots"]
        .as_array()
        .unwrap_or_else(|| panic!("no plots in the report: {}\n{stderr}", r["artifacts"]))
        .iter()
        .map(|p| p.as_str().unwrap().to_string())
        .collect();
    let names: Vec<&str> = plots
        .iter()
        .map(|p| Path::new(p).file_name().unwrap().to_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "object_and_cost.png",
            "planner_rate.png",
            "tracker_lateness.png",
            "velocity_contributions.png",
            "scene.gif"
        ]
    );
    assert_animation(Path::new(&plots[4]), f(&r, "sim_seconds"));
    for p in &plots[..4] {
        let (w, h) = assert_figure(Path::new(p));
        assert_eq!(w, 1100, "{p}");
        assert!(h >= 370, "{p}: {h} px high");
    }
    // object, cost and phase panels on a manipulation run
    assert_eq!(assert_figure(Path::new(&plots[0])).1, 3 * 330 + 40);

    let run_dir = Path::new(&plots[0]).parent().unwrap().to_path_buf();
    std::fs::remove_file(&plots[1]).unwrap();
    let o = env.run(
        &["plot", run_dir.to_str().unwrap()],
        Duration::from_secs(120),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 5);
    assert_figure(Path::new(&plots[1]));
    assert_animation(Path::new(&plots[4]), f(&r, "sim_seconds"));

    // a folder that is no run folder: exit 2, naming the file it looked for
    let empty = env.path("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = env.run(&["plot", empty.to_str().unwrap()], Duration::from_secs(30));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("report.json"), "{err}");
}

fn table(dir: &Path, name: &str) -> Vec<Value> {
    let text = std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let md = std::fs::read_to_string(dir.join(format!("{name}.md"))).unwrap();
    let rows = v.as_array().unwrap().clone();
    assert_eq!(md.lines().count(), rows.len() + 2, "{name}.md:\n{md}");
    rows
}

#[test]
fn the_experiments_command_runs_reduced_and_writes_figures_and_tables() {
    let env = test_env!("experiments");
    let out = env.path("experiments");
    let o = env.run(
        &[
            "experiments",
            "all",
            "--size",
            "reduced",
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(900),
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    for name in [
        "momentum", "rollouts", "shapes", "success", "models", "scenes",
    ] {
        // one seed in 5 s may open no drawer (nor reach a scene's targets): the success
        // figures' bars may be empty
        let min_blue = if matches!(name, "success" | "scenes") {
            0
        } else {
            200
        };
        assert_figure_with(&out.join(format!("{name}.png")), min_blue);
        assert!(readme.contains(&format!("({name}.png)")), "{readme}");
    }

    // momentum vs plain on both tasks, one seed each, with measured costs and rates
    let m = table(&out, "momentum");
    assert_eq!(m.len(), 4);
    for row in &m {
        assert_eq!(row["runs"], 1, "{row}");
        assert!(row["mean cost"][0].as_f64().unwrap() > 0.0, "{row}");
        assert!(f(row, "planner (Hz)") > 10.0, "{row}");
    }
    assert_eq!(m[0]["variant (alpha, beta)"], "momentum (0.1, 0.99)");
    assert_eq!(m[1]["variant (alpha, beta)"], "plain (1, 0)");

    // two rollout counts: five times the rollouts costs planner rate
    let r = table(&out, "rollouts");
    assert_eq!(r.len(), 2);
    assert_eq!(
        (r[0]["rollouts"].clone(), r[1]["rollouts"].clone()),
        (20.into(), 100.into())
    );
    assert!(
        f(&r[0], "planner p50 (Hz)") > f(&r[1], "planner p50 (Hz)"),
        "{r:?}"
    );

    // every hand shape ran the door with the rapier model
    let sh = table(&out, "shapes");
    let names: Vec<&str> = sh
        .iter()
        .map(|r| r["hand shape"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["mesh", "hull", "boxes", "capsules"]);
    for row in &sh {
        assert_eq!(row["runs"], 1, "{row}");
        assert!(f(row, "iterations") > 10.0, "{row}");
        assert!(
            row["rate mean ± std (Hz)"][0].as_f64().unwrap() > 1.0,
            "{row}"
        );
    }

    let s = table(&out, "success");
    assert_eq!(s.len(), 1);
    assert_eq!(s[0]["object"], "drawer");
    let rate = f(&s[0], "success rate");
    assert!((0.0..=1.0).contains(&rate));

    // both rollout models ran the same iteration shape; the reduced model is the faster
    let md = table(&out, "models");
    assert_eq!(md.len(), 2);
    assert_eq!(md[0]["model"], "reduced");
    assert_eq!(md[1]["model"], "rapier");
    assert_eq!(md[0]["rollouts x steps"], md[1]["rollouts x steps"]);
    for row in &md {
        assert!(f(row, "rollout steps per second") > 1e3, "{row}");
    }
    assert!(
        f(&md[0], "rollout steps per second") > f(&md[1], "rollout steps per second"),
        "{md:?}"
    );

    // the three obstacle scenes ran with their obstacles measured by the bridge
    let sc = table(&out, "scenes");
    let names: Vec<&str> = sc.iter().map(|r| r["scene"].as_str().unwrap()).collect();
    assert_eq!(names, ["table-and-wall", "person", "cabinet"]);
    for row in &sc {
        assert_eq!(row["runs"], 1, "{row}");
        assert!(f(row, "closest approach min (m)") >= 0.0, "{row}");
    }

    // every run kept its own folder, report and figures
    let runs = out.join("runs");
    let reports: Vec<_> = [
        "momentum", "rollouts", "shapes", "success", "models", "scenes",
    ]
    .iter()
    .flat_map(|e| std::fs::read_dir(runs.join(e)).unwrap())
    .map(|d| d.unwrap().path())
    .filter(|p| p.is_dir())
    .map(|p| p.join("report.json"))
    .collect();
    assert_eq!(reports.len(), 4 + 2 + 4 + 1 + 2 + 3);
    assert!(reports.iter().all(|r| r.exists()), "{reports:?}");

    // an unknown experiment is refused with the allowed names
    let o = env.run(&["experiments", "fig5"], Duration::from_secs(30));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("momentum, rollouts, shapes, success, models, scenes, all"),
        "{err}"
    );
}

#[test]
fn the_success_experiment_runs_on_the_realtime_clock_one_stack_at_a_time() {
    let env = test_env!("realtime-experiments");
    let out = env.path("experiments");
    let out_s = out.to_str().unwrap();
    let o = env.run(
        &[
            "experiments",
            "success",
            "--size",
            "reduced",
            "--clock",
            "realtime",
            "--out",
            out_s,
        ],
        Duration::from_secs(300),
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("on the realtime clock"), "{readme}");
    let runs = out.join("runs").join("success");
    let dirs: Vec<_> = std::fs::read_dir(&runs).unwrap().collect();
    assert_eq!(dirs.len(), 1);
    for d in dirs {
        let report: Value = serde_json::from_str(
            &std::fs::read_to_string(d.unwrap().path().join("report.json")).unwrap(),
        )
        .unwrap();
        // the stack ran on the realtime clock: the tracker said so, and its ticks took time
        assert_eq!(report["lowlevel"]["clock"], "realtime", "{report}");
        assert!(f(&report, "wall_seconds") >= f(&report, "sim_seconds") * 0.9);
        // the simulated world, standing for the robot's hardware, got what the tracker got:
        // SCHED_FIFO where the machine permits it, SCHED_OTHER where it does not
        assert_eq!(
            report["simbridge"]["sched"], report["lowlevel"]["sched"],
            "{report}"
        );
    }
    // realtime runs share no machine: more than one at a time is refused; nor is a planner
    // gate, which only the simulated clock has
    for (flag, value, refusal) in [
        ("--jobs", "2", "--jobs = 2 with --clock realtime"),
        (
            "--sim-rate-hz",
            "100",
            "--sim-rate-hz = 100 with --clock realtime",
        ),
    ] {
        let o = env.run(
            &[
                "experiments",
                "success",
                "--clock",
                "realtime",
                flag,
                value,
                "--out",
                out_s,
            ],
            Duration::from_secs(30),
        );
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(refusal));
    }
}
