//! Headless PNG figures with plotters' bitmap backend: a figure is a column of panels, each a
//! set of line series (optionally with a band, mean +- spread over seeds) or of bars. Text is
//! drawn with the Ubuntu Light font that `epaint_default_fonts` ships, registered once, so a
//! machine without any system font renders the same figure.

use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// Pixel width of every figure.
pub const WIDTH: u32 = 1100;
/// Pixel height of one panel.
pub const PANEL_HEIGHT: u32 = 330;

/// One line: points in x order, and optionally a band (x, low, high) drawn shaded under it.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Shaded band: (x, low, high).
    pub band: Vec<(f64, f64, f64)>,
    /// Draw a dot at every point as well as the line.
    pub markers: bool,
}

impl Series {
    /// A plain line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            ..Self::default()
        }
    }
}

/// One bar of a bar panel: its category, height and an optional error half-width.
#[derive(Debug, Clone)]
pub struct Bar {
    /// Category shown under the bar.
    pub label: String,
    /// Height.
    pub value: f64,
    /// Half-width of the error bar drawn on top (0: none).
    pub error: f64,
}

/// What a panel draws.
#[derive(Debug, Clone)]
pub enum PanelContent {
    /// Line series over a numeric x axis.
    Lines(Vec<Series>),
    /// Histogram bins: (low edge, high edge, count).
    Histogram(Vec<(f64, f64, f64)>),
    /// Bars over categories.
    Bars(Vec<Bar>),
}

/// One panel of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Caption above the panel.
    pub title: String,
    /// x axis description.
    pub x_label: String,
    /// y axis description.
    pub y_label: String,
    /// Plot log10 of y, labelled in powers of ten (values <= 0 are left out).
    pub log_y: bool,
    /// Plot log10 of x likewise (lines and histograms).
    pub log_x: bool,
    /// The data.
    pub content: PanelContent,
}

impl Panel {
    /// A panel of line series.
    pub fn lines(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_y: false,
            log_x: false,
            content: PanelContent::Lines(series),
        }
    }

    /// A panel of bars over categories.
    pub fn bars(title: &str, x_label: &str, y_label: &str, bars: Vec<Bar>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_y: false,
            log_x: false,
            content: PanelContent::Bars(bars),
        }
    }

    /// The same panel with a logarithmic y axis.
    pub fn with_log_y(mut self) -> Self {
        self.log_y = true;
        self
    }
}

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // the bytes are a valid TTF shipped by the crate; a failure leaves text undrawn
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// Distinct colours for series, in order.
fn colour(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    C[i % C.len()]
}

/// (min, max) of `values`, widened when empty or flat, with a margin.
fn span(values: impl Iterator<Item = f64>, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if from_zero {
        lo = lo.min(0.0);
    }
    if hi - lo < 1e-12 {
        hi = lo + 1.0;
    }
    let m = 0.05 * (hi - lo);
    (if from_zero && lo == 0.0 { 0.0 } else { lo - m }, hi + m)
}

/// The label of the log10 axis coordinate `v`: 10^v with three significant digits.
fn pow10_label(v: f64) -> String {
    let x = 10f64.powf(v);
    if (0.01..1e5).contains(&x) {
        let digits = (2 - x.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.2e}")
    }
}

/// The plotted coordinate of `y` on a linear (`log` false) or log10 axis.
fn y_of(log_y: bool, y: f64) -> Option<f64> {
    match log_y {
        true if y > 0.0 => Some(y.log10()),
        true => None,
        false => y.is_finite().then_some(y),
    }
}

/// Renders `panels` one below the other under `title` into the PNG `path`.
pub fn render(path: &Path, title: &str, panels: &[Panel]) -> Result<(), String> {
    register_font();
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let height = PANEL_HEIGHT * panels.len().max(1) as u32 + 40;
    let root = BitMapBackend::new(path, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 24))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        draw_panel(panel, area).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Margin inside a legend's box (px; plotters' default).
const LEGEND_MARGIN_PX: u32 = 10;
/// Width of a legend's line samples (px; plotters' default).
const LEGEND_AREA_PX: u32 = 30;
/// Font of a legend's labels.
const LEGEND_FONT: (&str, u32) = ("sans-serif", 14);

/// Where the legend of `series` hides the least of their drawn `lines` (in `chart`'s
/// coordinates, as drawn) ([`super::legend_place`]).
fn legend_position(
    chart: &ChartContext<
        '_,
        BitMapBackend<'_>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    series: &[Series],
    lines: &[Vec<(f64, f64)>],
) -> SeriesLabelPosition {
    let mut text = MultiLineText::<(i32, i32), &str>::new((0, 0), LEGEND_FONT.into_font());
    for s in series {
        text.push_line(s.label.as_str());
    }
    let Ok((w, h)) = text.estimate_dimension() else {
        return SeriesLabelPosition::MiddleRight;
    };
    let margin = LEGEND_MARGIN_PX as i32;
    let legend = (w + LEGEND_AREA_PX as i32 + 2 * margin, h + 2 * margin);
    let area = chart.plotting_area();
    let (ax, ay) = area.get_base_pixel();
    let (aw, ah) = area.dim_in_pixel();
    let in_pixels: Vec<Vec<(f64, f64)>> = lines
        .iter()
        .map(|line| {
            line.iter()
                .map(|p| {
                    let (x, y) = chart.backend_coord(p);
                    ((x - ax) as f64, (y - ay) as f64)
                })
                .collect()
        })
        .collect();
    super::legend_place::least_hiding(&in_pixels, legend, (aw as i32, ah as i32))
}
type DrawResult =
    Result<(), DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

fn draw_panel(panel: &Panel, area: &Area<'_>) -> DrawResult {
    let (log_y, log_x) = (panel.log_y, panel.log_x);
    let x_of = |x: f64| y_of(log_x, x);
    let (xr, yr, labels): ((f64, f64), (f64, f64), Vec<String>) = match &panel.content {
        PanelContent::Lines(series) => {
            let xs = series
                .iter()
                .flat_map(|s| s.points.iter().filter_map(|p| x_of(p.0)));
            let ys = series.iter().flat_map(|s| {
                s.points
                    .iter()
                    .map(|p| p.1)
                    .chain(s.band.iter().flat_map(|b| [b.1, b.2]))
                    .filter_map(|y| y_of(log_y, y))
                    .collect::<Vec<_>>()
            });
            let (x0, x1) = span(xs, false);
            ((x0, x1), span(ys, false), Vec::new())
        }
        PanelContent::Histogram(bins) => {
            let x0 = bins.first().and_then(|b| x_of(b.0)).unwrap_or(0.0);
            let x1 = bins.last().and_then(|b| x_of(b.1)).unwrap_or(1.0);
            let ys = bins.iter().filter_map(|b| y_of(log_y, b.2));
            let (_, y1) = span(ys, true);
            ((x0, x1.max(x0 + 1e-9)), (0.0, y1), Vec::new())
        }
        PanelContent::Bars(bars) => {
            let ys = bars.iter().map(|b| b.value + b.error);
            let labels = bars.iter().map(|b| b.label.clone()).collect();
            ((-0.6, bars.len() as f64 - 0.4), span(ys, true), labels)
        }
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    let y_fmt = |v: &f64| {
        if log_y {
            pow10_label(*v)
        } else {
            format!("{v:.3}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        }
    };
    let x_fmt = |v: &f64| {
        if log_x {
            pow10_label(*v)
        } else if labels.is_empty() {
            format!("{v:.2}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            let i = v.round();
            if (v - i).abs() < 0.05 && i >= 0.0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .y_label_formatter(&y_fmt)
        .x_label_formatter(&x_fmt)
        .label_style(("sans-serif", 14));
    if !labels.is_empty() {
        mesh.x_labels(labels.len() * 4 + 1).disable_x_mesh();
    }
    mesh.draw()?;
    match &panel.content {
        PanelContent::Lines(series) => {
            let lines: Vec<Vec<(f64, f64)>> = series
                .iter()
                .map(|s| {
                    s.points
                        .iter()
                        .filter_map(|p| Some((x_of(p.0)?, y_of(log_y, p.1)?)))
                        .collect()
                })
                .collect();
            for (i, (s, pts)) in series.iter().zip(&lines).enumerate() {
                let c = colour(i);
                if !s.band.is_empty() {
                    let upper = s
                        .band
                        .iter()
                        .filter_map(|b| Some((x_of(b.0)?, y_of(log_y, b.2)?)));
                    let lower = s
                        .band
                        .iter()
                        .rev()
                        .filter_map(|b| Some((x_of(b.0)?, y_of(log_y, b.1)?)));
                    let poly: Vec<(f64, f64)> = upper.chain(lower).collect();
                    chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.2).filled())))?;
                }
                if s.markers {
                    chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, c.filled())))?;
                }
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            if series.iter().any(|s| !s.label.is_empty()) {
                let position = legend_position(&chart, series, &lines);
                chart
                    .configure_series_labels()
                    .position(position)
                    .margin(LEGEND_MARGIN_PX)
                    .legend_area_size(LEGEND_AREA_PX)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(LEGEND_FONT)
                    .draw()?;
            }
        }
        PanelContent::Histogram(bins) => {
            let c = colour(0);
            chart.draw_series(bins.iter().filter_map(|b| {
                let h = y_of(log_y, b.2)?.max(0.0);
                Some(Rectangle::new(
                    [(x_of(b.0)?, 0.0), (x_of(b.1)?, h)],
                    c.filled(),
                ))
            }))?;
        }
        PanelContent::Bars(bars) => {
            for (i, b) in bars.iter().enumerate() {
                let x = i as f64;
                let c = colour(i);
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.35, 0.0), (x + 0.35, b.value)],
                    c.filled(),
                )))?;
                if b.error > 0.0 {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(x, b.value - b.error), (x, b.value + b.error)],
                        BLACK.stroke_width(2),
                    )))?;
                }
                let text = match b.value.abs() {
                    v if v >= 100.0 => format!("{:.0}", b.value),
                    v if v >= 1.0 => format!("{:.2}", b.value),
                    _ => format!("{:.3}", b.value),
                };
                chart.draw_series(std::iter::once(Text::new(
                    text,
                    (x - 0.3, b.value + b.error),
                    ("sans-serif", 14),
                )))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::pow10_label;

    #[test]
    fn log_axis_labels_are_the_values_with_three_significant_digits() {
        assert_eq!(pow10_label(0.0), "1");
        assert_eq!(pow10_label(2.0), "100");
        assert_eq!(pow10_label(1.4), "25.1");
        assert_eq!(pow10_label(3.5), "3162");
        assert_eq!(pow10_label(-1.0), "0.1");
        assert_eq!(pow10_label(6.0), "1.00e6");
    }
}
