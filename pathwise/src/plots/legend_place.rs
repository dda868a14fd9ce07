//! Where a panel's legend goes: the place along the plotting area's edges that hides the
//! least of the lines. plotters puts a legend at one fixed place (middle right by default),
//! where a run's last seconds usually are: the planner cost's final values, the object's
//! last approach to its target.

use plotters::chart::SeriesLabelPosition;

/// The places tried, in order of preference when they hide equally much.
pub const CANDIDATES: [SeriesLabelPosition; 8] = [
    SeriesLabelPosition::UpperRight,
    SeriesLabelPosition::UpperLeft,
    SeriesLabelPosition::LowerRight,
    SeriesLabelPosition::LowerLeft,
    SeriesLabelPosition::MiddleRight,
    SeriesLabelPosition::MiddleLeft,
    SeriesLabelPosition::UpperMiddle,
    SeriesLabelPosition::LowerMiddle,
];

/// Gap plotters leaves between a legend and the plotting area's edge (px).
const EDGE_PX: i32 = 5;

/// Distance between the samples taken along a line's segments (px).
const SAMPLE_PX: f64 = 3.0;

/// The legend's top-left corner at `position` for a legend of `legend` (width, height) in a
/// plotting area of `area` (width, height), all in pixels, as plotters lays it out.
pub fn legend_origin(
    position: &SeriesLabelPosition,
    legend: (i32, i32),
    area: (i32, i32),
) -> (i32, i32) {
    use SeriesLabelPosition::*;
    let x = match position {
        UpperLeft | MiddleLeft | LowerLeft => EDGE_PX,
        UpperMiddle | MiddleMiddle | LowerMiddle => (area.0 - legend.0) / 2,
        UpperRight | MiddleRight | LowerRight => area.0 - legend.0 - EDGE_PX,
        Coordinate(x, _) => *x,
    };
    let y = match position {
        UpperLeft | UpperMiddle | UpperRight => EDGE_PX,
        MiddleLeft | MiddleMiddle | MiddleRight => (area.1 - legend.1) / 2,
        LowerLeft | LowerMiddle | LowerRight => area.1 - legend.1 - EDGE_PX,
        Coordinate(_, y) => *y,
    };
    (x, y)
}

/// The candidate ([`CANDIDATES`]) whose legend box covers the fewest samples of `lines`
/// (polylines in the plotting area's pixels), sampled every few pixels along each segment
/// so that a steep jump between two points counts where it crosses.
pub fn least_hiding(
    lines: &[Vec<(f64, f64)>],
    legend: (i32, i32),
    area: (i32, i32),
) -> SeriesLabelPosition {
    let boxes: Vec<(f64, f64, f64, f64)> = CANDIDATES
        .iter()
        .map(|c| {
            let (x, y) = legend_origin(c, legend, area);
            (
                x as f64,
                y as f64,
                (x + legend.0) as f64,
                (y + legend.1) as f64,
            )
        })
        .collect();
    let mut hidden = vec![0usize; boxes.len()];
    let mut count = |p: (f64, f64)| {
        for (h, b) in hidden.iter_mut().zip(&boxes) {
            if p.0 >= b.0 && p.0 <= b.2 && p.1 >= b.1 && p.1 <= b.3 {
                *h += 1;
            }
        }
    };
    for line in lines {
        if let [only] = line.as_slice() {
            count(*only);
        }
        for w in line.windows(2) {
            let (a, b) = (w[0], w[1]);
            let length = (b.0 - a.0).hypot(b.1 - a.1);
            let n = (length / SAMPLE_PX).ceil().clamp(1.0, 400.0) as usize;
            for i in 0..n {
                let t = i as f64 / n as f64;
                count((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
            }
        }
        if let Some(last) = line.last().filter(|_| line.len() > 1) {
            count(*last);
        }
    }
    let best = (0..boxes.len())
        .min_by_key(|&i| (hidden[i], i))
        .unwrap_or(0);
    CANDIDATES[best].clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    const AREA: (i32, i32) = (1000, 250);
    const LEGEND: (i32, i32) = (200, 60);

    fn name(p: &SeriesLabelPosition) -> &'static str {
        match p {
            SeriesLabelPosition::UpperRight => "upper right",
            SeriesLabelPosition::UpperLeft => "upper left",
            SeriesLabelPosition::LowerRight => "lower right",
            SeriesLabelPosition::LowerLeft => "lower left",
            SeriesLabelPosition::MiddleRight => "middle right",
            _ => "elsewhere",
        }
    }

    #[test]
    fn a_falling_cost_keeps_its_last_values_in_sight() {
        // from the upper left to the lower right (y grows downwards in pixels), as a cost
        // that falls over the run: both of those corners hide the line
        let falling = vec![(0.0, 0.0), (1000.0, 250.0)];
        let p = least_hiding(&[falling], LEGEND, AREA);
        assert_eq!(name(&p), "upper right");
        // a line along the top and down the right edge leaves the lower left
        let along = vec![(0.0, 10.0), (990.0, 10.0), (990.0, 245.0)];
        let p = least_hiding(&[along], LEGEND, AREA);
        assert_eq!(name(&p), "lower left");
    }

    #[test]
    fn a_jump_between_two_points_counts_where_it_crosses() {
        // two points only, far below and far above the upper right box: the vertical jump
        // between them passes through it, and through the middle right one
        let jump = vec![(900.0, 240.0), (900.0, 1.0), (1000.0, 1.0)];
        let p = least_hiding(&[jump], LEGEND, AREA);
        assert_eq!(name(&p), "upper left");
    }

    #[test]
    fn the_legend_lies_where_plotters_lays_it_out() {
        let (w, h) = LEGEND;
        assert_eq!(
            legend_origin(&SeriesLabelPosition::UpperRight, LEGEND, AREA),
            (AREA.0 - w - 5, 5)
        );
        assert_eq!(
            legend_origin(&SeriesLabelPosition::MiddleRight, LEGEND, AREA),
            (AREA.0 - w - 5, (AREA.1 - h) / 2)
        );
        assert_eq!(
            legend_origin(&SeriesLabelPosition::LowerLeft, LEGEND, AREA),
            (5, AREA.1 - h - 5)
        );
    }
}
