//! Headless PNG figures: the per-run figures every `sim` run writes, and the chart helpers the
//! experiments draw with.

mod chart;
mod legend_place;
mod run_animation;
mod run_dir;
mod run_plots;
mod run_series;

pub use chart::{render, Bar, Panel, PanelContent, Series, PANEL_HEIGHT, WIDTH};
pub use run_animation::{
    frame_times, render_animation, AnimationInputs, FRAME_PERIOD_S, FRAME_SIZE,
};
pub use run_dir::{plot_command, render_run_dir, PlotArgs};
pub use run_plots::{render_run, velocity_contributions, RunPlotInputs};
pub use run_series::{window_means, PlannerSample, RunSeries, StateSample};
