//! Drawing one figure twice, to SVG and to PNG, from one backend-generic `draw`; text
//! comes from the system fonts and is dropped (never a panic) when they cannot load.
//! Also the shared styles: leg colours, fonts, equal-aspect ranges, legends.

use std::error::Error;
use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::PlotError;

/// What a figure's `draw` returns; plotters' errors are boxed (offline code).
pub(crate) type FigResult = Result<(), Box<dyn Error>>;

/// Left leg: blue.
pub(crate) const LEFT: RGBColor = RGBColor(31, 90, 200);
/// Right leg: red.
pub(crate) const RIGHT: RGBColor = RGBColor(210, 35, 35);
/// Hip (pelvis).
pub(crate) const HIP: RGBColor = RGBColor(20, 20, 20);
/// Obstacle fill.
pub(crate) const OBSTACLE: RGBColor = RGBColor(150, 150, 150);
/// A footstep as moved by eq 31.
pub(crate) const MOVED: RGBColor = RGBColor(0, 150, 70);

/// Colour of leg 0 (left) or 1 (right).
pub(crate) fn leg_color(leg: usize) -> RGBColor {
    if leg == 0 {
        LEFT
    } else {
        RIGHT
    }
}

/// Font of titles, axis descriptions and legends.
pub(crate) fn font(size_px: u32) -> TextStyle<'static> {
    TextStyle::from((FontFamily::SansSerif, f64::from(size_px)))
}

/// [`font`] anchored at the text's centre.
pub(crate) fn centred_font(size_px: u32) -> TextStyle<'static> {
    font(size_px).pos(Pos::new(HPos::Center, VPos::Center))
}

/// A figure that can be drawn on any plotters backend.
pub(crate) trait Figure {
    /// File-name suffix after the run's stem (`top` → `<stem>_top.svg`).
    fn suffix(&self) -> &'static str;
    /// Canvas size (px).
    fn size_px(&self) -> (u32, u32);
    /// Draws the figure on `root` (already filled white); `text` false draws no text at
    /// all (no fonts).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, text: bool) -> FigResult
    where
        DB::ErrorType: 'static;
}

/// True when the system sans-serif font loads and lays out text.
pub(crate) fn fonts_available() -> bool {
    FontDesc::new(FontFamily::SansSerif, 14.0, FontStyle::Normal)
        .box_size("Ag 0.1 mm")
        .is_ok_and(|(w, h)| w > 0 && h > 0)
}

/// Writes `<stem>_<suffix>.svg` and `.png` into `dir`; a figure whose text fails is
/// drawn again without text.
pub(crate) fn render(fig: &impl Figure, dir: &Path, stem: &str, text: bool) -> Result<Vec<PathBuf>, PlotError> {
    let name = |ext: &str| dir.join(format!("{stem}_{}.{ext}", fig.suffix()));
    let svg_path = name("svg");
    let svg = svg_string(fig, text)
        .or_else(|_| svg_string(fig, false))
        .map_err(|e| PlotError::Draw { file: svg_path.clone(), reason: e.to_string() })?;
    std::fs::write(&svg_path, svg).map_err(|source| PlotError::Io { path: svg_path.clone(), source })?;
    let png_path = name("png");
    write_png(fig, &png_path, text)
        .or_else(|_| write_png(fig, &png_path, false))
        .map_err(|e| PlotError::Draw { file: png_path.clone(), reason: e.to_string() })?;
    Ok(vec![svg_path, png_path])
}

fn svg_string(fig: &impl Figure, text: bool) -> Result<String, Box<dyn Error>> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, fig.size_px()).into_drawing_area();
        root.fill(&WHITE)?;
        fig.draw(&root, text)?;
        root.present()?;
    }
    Ok(s)
}

fn write_png(fig: &impl Figure, path: &Path, text: bool) -> FigResult {
    let root = BitMapBackend::new(path, fig.size_px()).into_drawing_area();
    root.fill(&WHITE)?;
    fig.draw(&root, text)?;
    root.present()?;
    Ok(())
}

/// Grows the shorter of two ranges about its centre so that one metre spans as many
/// pixels along x as along y on a `w_px` × `h_px` plot (equal aspect).
pub(crate) fn equal_aspect(x: Range<f64>, y: Range<f64>, (w_px, h_px): (u32, u32)) -> (Range<f64>, Range<f64>) {
    let (w, h) = (f64::from(w_px.max(2) - 1), f64::from(h_px.max(2) - 1));
    let (dx, dy) = ((x.end - x.start).max(1e-6), (y.end - y.start).max(1e-6));
    let m_per_px = (dx / w).max(dy / h);
    let grow = |r: Range<f64>, px: f64| {
        let c = 0.5 * (r.start + r.end);
        (c - 0.5 * m_per_px * px)..(c + 0.5 * m_per_px * px)
    };
    (grow(x, w), grow(y, h))
}

/// Bounding box of points, padded by `pad_m` on every side.
pub(crate) fn bounds(points: impl IntoIterator<Item = [f64; 2]>, pad_m: f64) -> (Range<f64>, Range<f64>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points.into_iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    if lo[0] > hi[0] {
        return (-1.0..1.0, -1.0..1.0);
    }
    ((lo[0] - pad_m)..(hi[0] + pad_m), (lo[1] - pad_m)..(hi[1] + pad_m))
}

/// How a legend entry is drawn.
#[derive(Clone, Copy)]
pub(crate) enum Mark {
    Solid,
    Dashed,
    Filled,
}

/// Draws a one-line legend centred in `area`: a line or swatch, then its label.
pub(crate) fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[(&str, RGBColor, Mark)]) -> FigResult
where
    DB::ErrorType: 'static,
{
    let style = font(15);
    let (w, h) = area.dim_in_pixel();
    let sample_px = 28;
    let gap_px = 22;
    let widths: Vec<i32> = entries
        .iter()
        .map(|(t, ..)| area.estimate_text_size(t, &style).map(|(w, _)| w as i32))
        .collect::<Result<_, _>>()?;
    let total: i32 = widths.iter().map(|w| sample_px + 6 + w + gap_px).sum::<i32>() - gap_px;
    let mut x = ((w as i32 - total) / 2).max(4);
    let y = h as i32 / 2;
    for ((label, color, mark), tw) in entries.iter().zip(&widths) {
        let line = [(x, y), (x + sample_px, y)];
        match mark {
            Mark::Solid => area.draw(&PathElement::new(line, color.stroke_width(2)))?,
            Mark::Dashed => area.draw(&DashedPathElement::new(line, 5, 4, color.stroke_width(2)))?,
            Mark::Filled => area.draw(&Rectangle::new([(x, y - 6), (x + sample_px, y + 6)], color.filled()))?,
        }
        area.draw_text(label, &style.pos(Pos::new(HPos::Left, VPos::Center)), (x + sample_px + 6, y))?;
        x += sample_px + 6 + tw + gap_px;
    }
    Ok(())
}

/// A closed polygon outline, solid or dashed.
pub(crate) fn outline_path(corners: &[[f64; 2]]) -> Vec<(f64, f64)> {
    corners.iter().chain(corners.first()).map(|c| (c[0], c[1])).collect()
}

/// Draws `title` centred in a strip of `height_px` at the top of `root`; returns the
/// area below it.
pub(crate) fn title_strip<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    height_px: u32,
) -> Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (top, rest) = root.split_vertically(height_px);
    let (w, h) = top.dim_in_pixel();
    top.draw_text(title, &centred_font(21), (w as i32 / 2, h as i32 / 2))?;
    Ok(rest)
}

/// A time-series chart with a light grid on `area`: axis descriptions and number
/// labels when `text`, none (no label areas) otherwise.
pub(crate) fn time_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: Range<f64>,
    y: Range<f64>,
    (x_desc, y_desc): (&str, &str),
    text: bool,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (lx, ly) = if text { (75, 50) } else { (0, 0) };
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(ly)
        .y_label_area_size(lx)
        .build_cartesian_2d(x, y)?;
    let mut mesh = chart.configure_mesh();
    mesh.light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205));
    if text {
        mesh.x_desc(x_desc)
            .y_desc(y_desc)
            .label_style(font(15))
            .axis_desc_style(font(17));
    }
    mesh.draw()?;
    Ok(chart)
}

/// Splits a polyline where it leaves `lo..=hi` in y (interpolating the crossings) or
/// has a non-finite point; returns the pieces inside. Plotters pins points outside
/// the range to the border, so lines must be clipped before drawing.
pub(crate) fn clip_runs(points: &[(f64, Option<f64>)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let flush = |cur: &mut Vec<(f64, f64)>, runs: &mut Vec<Vec<(f64, f64)>>| {
        if cur.len() >= 2 {
            runs.push(std::mem::take(cur));
        }
        cur.clear();
    };
    let valid = |p: &(f64, Option<f64>)| p.1.filter(|y| y.is_finite() && p.0.is_finite()).map(|y| (p.0, y));
    for pair in points.windows(2) {
        let (Some(a), Some(b)) = (valid(&pair[0]), valid(&pair[1])) else {
            flush(&mut cur, &mut runs);
            continue;
        };
        let Some((t0, t1)) = band_interval(a.1, b.1, lo, hi) else {
            flush(&mut cur, &mut runs);
            continue;
        };
        // Exact end points where the segment does not cross a border.
        let at = |t: f64| {
            if t <= 0.0 {
                a
            } else if t >= 1.0 {
                b
            } else {
                (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
            }
        };
        if t0 > 0.0 || cur.is_empty() {
            flush(&mut cur, &mut runs);
            cur.push(at(t0));
        }
        cur.push(at(t1));
        if t1 < 1.0 {
            flush(&mut cur, &mut runs);
        }
    }
    flush(&mut cur, &mut runs);
    runs
}

/// Parameter interval `[t0, t1]` ⊂ [0, 1] of the segment from height `ya` to `yb` that
/// lies within `lo..=hi` (Liang-Barsky in one axis); `None` if it misses the band.
fn band_interval(ya: f64, yb: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    let dy = yb - ya;
    if dy == 0.0 {
        return (ya >= lo && ya <= hi).then_some((0.0, 1.0));
    }
    let (ta, tb) = ((lo - ya) / dy, (hi - ya) / dy);
    let (t0, t1) = (ta.min(tb).max(0.0), ta.max(tb).min(1.0));
    (t0 <= t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Equal aspect: metres per pixel agree on both axes and both ranges only grow.
        #[test]
        fn equal_aspect_is_equal(x0 in -5.0..5.0f64, dx in 0.01..5.0f64, y0 in -5.0..5.0f64,
                                 dy in 0.01..5.0f64, w in 50u32..2000, h in 50u32..2000) {
            let (x, y) = equal_aspect(x0..x0 + dx, y0..y0 + dy, (w, h));
            let sx = (x.end - x.start) / f64::from(w - 1);
            let sy = (y.end - y.start) / f64::from(h - 1);
            prop_assert!((sx - sy).abs() <= 1e-12 * sx.max(sy));
            prop_assert!(x.start <= x0 + 1e-12 && x.end >= x0 + dx - 1e-12);
            prop_assert!(y.start <= y0 + 1e-12 && y.end >= y0 + dy - 1e-12);
        }

        /// Clipped pieces stay inside the band, and every inside sample is kept.
        #[test]
        fn clip_runs_stay_inside(ys in prop::collection::vec(prop::option::weighted(0.9, -2.0..2.0f64), 2..60)) {
            let pts: Vec<(f64, Option<f64>)> = ys.iter().enumerate().map(|(i, y)| (i as f64, *y)).collect();
            let runs = clip_runs(&pts, -1.0, 1.0);
            for p in runs.iter().flatten() {
                prop_assert!(p.1 >= -1.0 - 1e-12 && p.1 <= 1.0 + 1e-12);
            }
            for (i, y) in ys.iter().enumerate() {
                let neighbours_inside = [i.checked_sub(1), Some(i + 1)].iter().flatten()
                    .any(|&j| ys.get(j).copied().flatten().is_some());
                if let Some(y) = y.filter(|y| y.abs() <= 1.0) {
                    if neighbours_inside {
                        prop_assert!(runs.iter().flatten().any(|p| p.0 == i as f64 && p.1 == y));
                    }
                }
            }
        }
    }
}
