//! Log–log line plots (convergence curves) drawn on a [`Canvas`] and written as PNG.

use std::path::Path;

use crate::canvas::{Canvas, Rgb};

/// Distinct series colours (Okabe–Ito, colour-blind safe).
pub const PALETTE: [Rgb; 8] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
    [0, 0, 0],
    [240, 228, 66],
];

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Colour.
    pub colour: Rgb,
    /// Points (non-positive or non-finite ones are skipped).
    pub points: Vec<(f64, f64)>,
}

/// A log–log plot.
#[derive(Debug, Clone)]
pub struct Plot {
    /// Title.
    pub title: String,
    /// X-axis label.
    pub x_label: String,
    /// Y-axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    // Decades, with 2 and 5 in between when the range spans less than three decades.
    let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let mults: &[f64] = if b - a <= 2 { &[1.0, 2.0, 5.0] } else { &[1.0] };
    let mut t = Vec::new();
    for d in a..=b {
        for m in mults {
            let v = m * 10f64.powi(d);
            if v >= lo * 0.999 && v <= hi * 1.001 {
                t.push(v);
            }
        }
    }
    t
}

fn label(v: f64) -> String {
    if (1e-3..1e5).contains(&v) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

impl Plot {
    // Long on purpose: axes, ticks, labels, series and legend drawn in order on one canvas;
    // every step uses the same scales.
    /// Draws the plot on a `w`×`h` canvas.
    pub fn draw(&self, w: usize, h: usize) -> Canvas {
        let mut c = Canvas::new(w, h, [255; 3]);
        let (l, r, t, b) = (72.0, 16.0, 34.0, 46.0);
        let (pw, ph) = (w as f64 - l - r, h as f64 - t - b);
        let pts: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
            .collect();
        let title_x = (w as i64 - Canvas::text_width(&self.title, 1)) / 2;
        c.text(title_x.max(0), 10, 1, &self.title, [0; 3]);
        if pts.is_empty() {
            c.text(l as i64, (t + ph / 2.0) as i64, 1, "no data", [0; 3]);
            return c;
        }
        let fold = |f: fn(f64, f64) -> f64, init: f64, sel: fn(&(f64, f64)) -> f64| {
            pts.iter().map(sel).fold(init, f)
        };
        let (mut x0, mut x1) = (
            fold(f64::min, f64::MAX, |p| p.0),
            fold(f64::max, 0.0, |p| p.0),
        );
        let (mut y0, mut y1) = (
            fold(f64::min, f64::MAX, |p| p.1),
            fold(f64::max, 0.0, |p| p.1),
        );
        // Pad to whole ticks and keep a non-empty range.
        if x1 <= x0 * 1.01 {
            x0 /= 1.5;
            x1 *= 1.5;
        }
        if y1 <= y0 * 1.01 {
            y0 /= 1.5;
            y1 *= 1.5;
        }
        let (lx0, lx1, ly0, ly1) = (
            x0.log10() - 0.03,
            x1.log10() + 0.03,
            y0.log10() - 0.05,
            y1.log10() + 0.05,
        );
        let px = |x: f64| l + (x.log10() - lx0) / (lx1 - lx0) * pw;
        let py = |y: f64| t + (1.0 - (y.log10() - ly0) / (ly1 - ly0)) * ph;
        let grid = [225, 225, 225];
        for v in nice_ticks(10f64.powf(lx0), 10f64.powf(lx1)) {
            let x = px(v);
            c.line((x, t), (x, t + ph), 1, grid);
            let s = label(v);
            c.text(
                x as i64 - Canvas::text_width(&s, 1) / 2,
                (t + ph + 6.0) as i64,
                1,
                &s,
                [0; 3],
            );
        }
        for v in nice_ticks(10f64.powf(ly0), 10f64.powf(ly1)) {
            let y = py(v);
            c.line((l, y), (l + pw, y), 1, grid);
            let s = label(v);
            c.text(
                l as i64 - 6 - Canvas::text_width(&s, 1),
                y as i64 - 4,
                1,
                &s,
                [0; 3],
            );
        }
        c.outline(l as i64, t as i64, pw as i64 + 1, ph as i64 + 1, 1, [0; 3]);
        let xl_x = (l + pw / 2.0) as i64 - Canvas::text_width(&self.x_label, 1) / 2;
        c.text(xl_x, h as i64 - 18, 1, &self.x_label, [0; 3]);
        c.text(4, 18, 1, &self.y_label, [0; 3]);
        for s in &self.series {
            let mut prev: Option<(f64, f64)> = None;
            for &(x, y) in &s.points {
                if !(x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite()) {
                    prev = None;
                    continue;
                }
                let p = (px(x), py(y));
                if let Some(q) = prev {
                    c.line(q, p, 2, s.colour);
                }
                c.fill(p.0 as i64 - 2, p.1 as i64 - 2, 5, 5, s.colour);
                prev = Some(p);
            }
        }
        // Legend, top right inside the frame.
        let lw = self
            .series
            .iter()
            .map(|s| Canvas::text_width(&s.label, 1))
            .max()
            .unwrap_or(0)
            + 34;
        let (lx, ly) = ((l + pw) as i64 - lw - 6, t as i64 + 6);
        c.fill(lx, ly, lw, 14 * self.series.len() as i64 + 6, [255; 3]);
        c.outline(lx, ly, lw, 14 * self.series.len() as i64 + 6, 1, [160; 3]);
        for (i, s) in self.series.iter().enumerate() {
            let y = ly + 5 + 14 * i as i64;
            c.fill(lx + 6, y + 3, 18, 3, s.colour);
            c.text(lx + 28, y, 1, &s.label, [0; 3]);
        }
        c
    }

    /// Draws and writes the plot as a PNG.
    pub fn write_png(&self, path: &Path, w: usize, h: usize) -> Result<(), String> {
        self.draw(w, h).write_png(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_land_where_their_values_say() {
        let p = Plot {
            title: "t".into(),
            x_label: "spp".into(),
            y_label: "error".into(),
            series: vec![
                Series {
                    label: "a".into(),
                    colour: PALETTE[0],
                    points: vec![(1.0, 1.0), (100.0, 0.1)],
                },
                Series {
                    label: "b".into(),
                    colour: PALETTE[1],
                    points: vec![(1.0, 0.5), (10.0, 0.2), (f64::NAN, 1.0), (100.0, 0.05)],
                },
            ],
        };
        let c = p.draw(400, 300);
        let count = |col: Rgb| c.pixels.iter().filter(|p| **p == col).count();
        assert!(count(PALETTE[0]) > 200 && count(PALETTE[1]) > 200);
        // Series a starts above series b at the left edge.
        let first_row =
            |col: Rgb| (0..300).find(|&y| (72..90).any(|x| c.pixels[y * 400 + x] == col));
        assert!(first_row(PALETTE[0]) < first_row(PALETTE[1]));
        assert_eq!(nice_ticks(1.0, 1000.0), vec![1.0, 10.0, 100.0, 1000.0]);
    }
}
