//! The axes of a plot: the ranges that fit the data, round tick steps and their labels.

use super::LinePlot;

impl LinePlot {
    /// The x range: the fixed one, or the data's (series points and marker positions),
    /// never empty.
    pub(super) fn x_extent(&self) -> (f64, f64) {
        let (lo, hi) = self.x_range.unwrap_or_else(|| {
            let xs = self
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0))
                .chain(self.markers.iter().flat_map(|m| m.xs.iter().copied()));
            extent(xs).unwrap_or((0.0, 1.0))
        });
        widen(lo, hi)
    }

    /// The y axis: the fixed range or the data's; rounded out to whole ticks on a linear
    /// axis, to whole decades on a log axis.
    pub(super) fn y_axis(&self) -> YAxis {
        if self.log_y {
            let (lo, hi) = self
                .y_range
                .filter(|r| r.0 > 0.0 && r.1 > 0.0)
                .map(|(a, b)| (a.log10(), b.log10()))
                .or_else(|| {
                    let ys = self
                        .series
                        .iter()
                        .flat_map(|s| s.points.iter())
                        .map(|p| p.1);
                    extent(ys.filter(|y| *y > 0.0).map(f64::log10))
                })
                .unwrap_or((0.0, 1.0));
            let (lo, hi) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
            let decades = (hi - lo) as i32;
            let mut ticks = Vec::new();
            for decade in lo as i32..=hi as i32 {
                ticks.push((f64::from(decade), decade_label(decade, 1)));
                // With few decades, label 2 and 5 times each power of ten too.
                if decades <= 2 && decade < hi as i32 {
                    for m in [2, 5] {
                        let v = f64::from(decade) + f64::from(m).log10();
                        ticks.push((v, decade_label(decade, m)));
                    }
                }
            }
            YAxis {
                lo,
                hi,
                log: true,
                ticks,
            }
        } else {
            let (lo, hi) = self.y_range.unwrap_or_else(|| {
                let ys = self
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter())
                    .map(|p| p.1);
                extent(ys).unwrap_or((0.0, 1.0))
            });
            let (lo, hi) = widen(lo, hi);
            let step = nice_step(lo, hi);
            let (lo, hi) = if self.y_range.is_some() {
                (lo, hi)
            } else {
                ((lo / step).floor() * step, (hi / step).ceil() * step)
            };
            YAxis {
                lo,
                hi,
                log: false,
                ticks: linear_ticks(lo, hi),
            }
        }
    }
}

/// The plotting area inside the margins, in pixels.
pub(super) struct Area {
    pub(super) left: f32,
    pub(super) top: f32,
    pub(super) right: f32,
    pub(super) bottom: f32,
}

impl Area {
    pub(super) fn width(&self) -> f32 {
        self.right - self.left
    }

    pub(super) fn height(&self) -> f32 {
        self.bottom - self.top
    }
}

/// The y axis: its range (in log10 units on a log axis) and labelled ticks.
pub(super) struct YAxis {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) log: bool,
    pub(super) ticks: Vec<(f64, String)>,
}

impl YAxis {
    /// Where a data value goes on the axis, if it can be drawn.
    pub(super) fn value(&self, y: f64) -> Option<f64> {
        match self.log {
            true if y > 0.0 && y.is_finite() => Some(y.log10()),
            false if y.is_finite() => Some(y),
            _ => None,
        }
    }
}

pub(super) fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |range, v| match range {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}

/// A range that is not empty: a single value gets a unit around it.
pub(super) fn widen(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if hi - lo > 1e-12 * hi.abs().max(1.0) {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    }
}

/// A tick spacing of 1, 2 or 5 times a power of ten giving about six ticks over the range.
pub(super) fn nice_step(lo: f64, hi: f64) -> f64 {
    let raw = (hi - lo) / 6.0;
    let power = 10f64.powf(raw.log10().floor());
    let fraction = raw / power;
    let nice = if fraction < 1.5 {
        1.0
    } else if fraction < 3.5 {
        2.0
    } else if fraction < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * power
}

/// Ticks at multiples of a nice step within `[lo, hi]`, labelled with as many decimals as the
/// step needs.
pub(super) fn linear_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let step = nice_step(lo, hi);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .map(|k| {
            let value = k as f64 * step;
            let label = format!("{value:.decimals$}");
            // "-0" and "-0.0" read oddly.
            let label = if label.trim_start_matches(['-', '0', '.']).is_empty() {
                label.trim_start_matches('-').to_string()
            } else {
                label
            };
            (value, label)
        })
        .collect()
}

/// `m * 10^decade` as plain decimals between 0.001 and 10000, else as `me-5`.
pub(super) fn decade_label(decade: i32, m: u32) -> String {
    if (-3..=4).contains(&decade) {
        let value = f64::from(m) * 10f64.powi(decade);
        format!("{value:.*}", (-decade).max(0) as usize)
    } else {
        format!("{m}e{decade}")
    }
}
