//! Figures of a MuJoCo HAL run: the feet from above (with the footprints where
//! they landed) and the hip and feet heights, each as measured in MuJoCo
//! (solid), the gait reference (dashed) and the kinematic plant of `sidestep
//! scenario` on the same scenario (thin), with the obstacles and the instants
//! MuJoCo's judge reported a contact; and the measured ZMP
//! ([`super::mujoco_zmp_figure`]).
//!
//! Offline code after the run (allocates, reads the HAL's CSV, writes files).

use std::collections::HashMap;
use std::error::Error;
use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::mujoco_graph::GAIT_LOG_FILE;
use crate::figure::finite_extent;
use crate::gait::ObstacleBox;
use crate::scenario::ScenarioRun;

/// The columns of `hal_log.csv` the figures use, by name.
pub struct HalTrace {
    pub time_s: Vec<f64>,
    /// [leg][tick] = (x, y, z) of the sole: MuJoCo and the reference.
    pub sole_m: [Vec<[f64; 3]>; 2],
    pub ref_sole_m: [Vec<[f64; 3]>; 2],
    pub pelvis_m: Vec<[f64; 3]>,
    pub ref_pelvis_m: Vec<[f64; 3]>,
    /// Ticks with a judge contact (capsule set), for the markers.
    pub contact_ticks: Vec<usize>,
    /// [leg][tick] sole yaw (rad, world).
    pub sole_yaw_rad: [Vec<f64>; 2],
    /// The gait's time of each tick (s; the clock of `gait_log.csv`).
    pub gait_time_s: Vec<f64>,
    /// Measured ZMP (x, y, world) and its margin to the support polygon (m, +
    /// inside); NaN where the HAL had none (no foot loaded, or an older log).
    pub zmp_m: Vec<[f64; 2]>,
    pub zmp_margin_m: Vec<f64>,
    /// The landings (`hal_landings.csv`): leg (0 left), tick, planned (x, y).
    pub landings: Vec<(usize, usize, [f64; 2])>,
}

/// The reference ZMP the gait node logged (`gait_log.csv`, when the gait ran
/// with `--log`): gait time (s) and (x, y) world.
pub struct GaitZmpLog {
    pub time_s: Vec<f64>,
    pub zmp_ref_m: Vec<[f64; 2]>,
}

impl GaitZmpLog {
    /// Reads `dir/gait_log.csv`; None when there is none (or it lacks the columns).
    pub fn read(dir: &Path) -> Option<Self> {
        let (header, rows) = parse_csv(&dir.join(GAIT_LOG_FILE)).ok()?;
        let at = |name: &str| header.iter().position(|h| h == name);
        let (t, x, y) = (at("time_s")?, at("zmp_ref_x_m")?, at("zmp_ref_y_m")?);
        let num = |row: &[String], i: usize| row.get(i).and_then(|v| v.parse::<f64>().ok());
        let mut out = GaitZmpLog {
            time_s: Vec::with_capacity(rows.len()),
            zmp_ref_m: Vec::with_capacity(rows.len()),
        };
        for row in &rows {
            if let (Some(t), Some(x), Some(y)) = (num(row, t), num(row, x), num(row, y)) {
                out.time_s.push(t);
                out.zmp_ref_m.push([x, y]);
            }
        }
        Some(out)
    }
}

fn parse_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header = lines
        .next()
        .ok_or_else(|| format!("{}: empty", path.display()))?
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    Ok((header, rows))
}

impl HalTrace {
    /// Reads `hal_log.csv` and `hal_contacts.csv` in `dir`.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let (header, rows) = parse_csv(&dir.join("hal_log.csv"))?;
        let col: HashMap<&str, usize> = header
            .iter()
            .enumerate()
            .map(|(i, h)| (h.as_str(), i))
            .collect();
        let idx = |name: &str| {
            col.get(name)
                .copied()
                .ok_or_else(|| format!("hal_log.csv has no column {name}"))
        };
        let num = |row: &[String], i: usize| row.get(i).and_then(|v| v.parse::<f64>().ok());
        let xyz = |prefix: &str, suffix: &str| -> Result<[usize; 3], String> {
            Ok([
                idx(&format!("{prefix}x_m{suffix}"))?,
                idx(&format!("{prefix}y_m{suffix}"))?,
                idx(&format!("{prefix}z_m{suffix}"))?,
            ])
        };
        let t = idx("time_s")?;
        let sole = [xyz("sole_", ":left")?, xyz("sole_", ":right")?];
        let ref_sole = [xyz("ref_sole_", ":left")?, xyz("ref_sole_", ":right")?];
        let (pelvis, ref_pelvis) = (xyz("pelvis_", "")?, xyz("ref_pelvis_", "")?);
        let mut out = HalTrace {
            time_s: Vec::with_capacity(rows.len()),
            sole_m: [Vec::new(), Vec::new()],
            ref_sole_m: [Vec::new(), Vec::new()],
            pelvis_m: Vec::new(),
            ref_pelvis_m: Vec::new(),
            contact_ticks: Vec::new(),
            sole_yaw_rad: [Vec::new(), Vec::new()],
            gait_time_s: Vec::new(),
            zmp_m: Vec::new(),
            zmp_margin_m: Vec::new(),
            landings: Vec::new(),
        };
        // Columns a log from an older HAL may lack: NaN where missing.
        let optional = |name: &str| col.get(name).copied();
        let yaw = [
            optional("sole_yaw_rad:left"),
            optional("sole_yaw_rad:right"),
        ];
        let gait_t = optional("gait_time_s");
        let zmp = [
            optional("measured_zmp_x_m"),
            optional("measured_zmp_y_m"),
            optional("zmp_margin_m"),
        ];
        let opt =
            |row: &[String], c: Option<usize>| c.and_then(|i| num(row, i)).unwrap_or(f64::NAN);
        let get3 = |row: &[String], c: [usize; 3]| -> Option<[f64; 3]> {
            Some([num(row, c[0])?, num(row, c[1])?, num(row, c[2])?])
        };
        for row in &rows {
            let (Some(time), Some(l), Some(r), Some(rl), Some(rr), Some(p), Some(rp)) = (
                num(row, t),
                get3(row, sole[0]),
                get3(row, sole[1]),
                get3(row, ref_sole[0]),
                get3(row, ref_sole[1]),
                get3(row, pelvis),
                get3(row, ref_pelvis),
            ) else {
                continue;
            };
            out.time_s.push(time);
            out.sole_m[0].push(l);
            out.sole_m[1].push(r);
            out.ref_sole_m[0].push(rl);
            out.ref_sole_m[1].push(rr);
            out.pelvis_m.push(p);
            out.ref_pelvis_m.push(rp);
            out.sole_yaw_rad[0].push(opt(row, yaw[0]));
            out.sole_yaw_rad[1].push(opt(row, yaw[1]));
            out.gait_time_s.push(opt(row, gait_t));
            out.zmp_m.push([opt(row, zmp[0]), opt(row, zmp[1])]);
            out.zmp_margin_m.push(opt(row, zmp[2]));
        }
        if let Ok((_, landings)) = parse_csv(&dir.join("hal_landings.csv")) {
            out.landings = landings
                .iter()
                .filter_map(|r| {
                    let leg = match r.get(1).map(String::as_str) {
                        Some("left") => 0,
                        Some("right") => 1,
                        _ => return None,
                    };
                    Some((leg, r.get(2)?.parse().ok()?, [num(r, 4)?, num(r, 5)?]))
                })
                .collect();
        }
        if let Ok((_, contacts)) = parse_csv(&dir.join("hal_contacts.csv")) {
            let mut ticks: Vec<usize> = contacts
                .iter()
                .filter(|r| r.get(2).is_some_and(|s| s == "capsule"))
                .filter_map(|r| r.first().and_then(|t| t.parse().ok()))
                .collect();
            ticks.dedup();
            out.contact_ticks = ticks;
        }
        Ok(out)
    }
}

const LEG_COLOURS: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];
const KINEMATIC: RGBColor = RGBColor(120, 120, 120);
const CONTACT: RGBColor = RGBColor(255, 127, 14);

fn range(values: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = finite_extent(values);
    if lo > hi {
        return 0.0..1.0;
    }
    (lo - pad)..(hi + pad)
}

fn draw_top<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &HalTrace,
    kin: &ScenarioRun,
    obstacles: &[ObstacleBox],
    title: &str,
    text: bool,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let pts = || h.sole_m.iter().chain(h.ref_sole_m.iter()).flatten();
    let xr = range(pts().map(|p| p[0]), 0.1);
    let yr = range(pts().map(|p| p[1]), 0.08);
    let mut b = ChartBuilder::on(root);
    b.margin(15);
    if text {
        b.caption(title, ("sans-serif", 22))
            .x_label_area_size(40)
            .y_label_area_size(60);
    }
    let mut chart = b.build_cartesian_2d(xr, yr)?;
    let mut mesh = chart.configure_mesh();
    mesh.light_line_style(WHITE);
    if text {
        mesh.x_desc("x (m)").y_desc("y (m)");
    } else {
        mesh.disable_x_axis().disable_y_axis();
    }
    mesh.draw()?;
    for o in obstacles {
        let c: Vec<(f64, f64)> = o.footprint_world().iter().map(|p| (p.x, p.y)).collect();
        chart.draw_series(std::iter::once(Polygon::new(
            c,
            RGBColor(200, 200, 200).filled(),
        )))?;
    }
    for leg in 0..2 {
        let colour = LEG_COLOURS[leg];
        let kin_path: Vec<(f64, f64)> = kin
            .records
            .iter()
            .map(|r| (r.sole_m[leg][0], r.sole_m[leg][1]))
            .collect();
        let reference: Vec<(f64, f64)> = h.ref_sole_m[leg].iter().map(|p| (p[0], p[1])).collect();
        let measured: Vec<(f64, f64)> = h.sole_m[leg].iter().map(|p| (p[0], p[1])).collect();
        let name = ["left", "right"][leg];
        draw_trace(
            &mut chart,
            (measured, reference, kin_path, colour),
            (leg == 0).then(|| "kinematic plant".to_owned()),
            [format!("{name} reference"), format!("{name}, MuJoCo")],
            3,
        )?;
    }
    draw_footprints(&mut chart, h, text)?;
    let marks = h.contact_ticks.iter().filter_map(|&k| {
        let l = h.sole_m[0].get(k)?;
        let r = h.sole_m[1].get(k)?;
        Some([(l[0], l[1]), (r[0], r[1])])
    });
    chart.draw_series(
        marks
            .flatten()
            .map(|p| Cross::new(p, 4, CONTACT.stroke_width(2))),
    )?;
    legend(&mut chart, text)
}

/// Where each swing landed in MuJoCo: the foot rectangle (the paper's foot,
/// `FootRectangle::PAPER`) at the sole's measured pose at the landing tick, and
/// the planned landing point (circle).
fn draw_footprints<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    h: &HalTrace,
    text: bool,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let rect = crate::gait::FootRectangle::PAPER;
    let mut labelled = false;
    for &(leg, tick, planned) in &h.landings {
        let (Some(p), Some(&yaw)) = (h.sole_m[leg].get(tick), h.sole_yaw_rad[leg].get(tick)) else {
            continue;
        };
        let foot = crate::gait::Footstep {
            position_m: nalgebra::Vector2::new(p[0], p[1]),
            yaw_rad: if yaw.is_finite() { yaw } else { 0.0 },
        };
        let mut outline: Vec<(f64, f64)> = rect
            .corners_world(&foot)
            .iter()
            .map(|c| (c.x, c.y))
            .collect();
        outline.push(outline[0]);
        let colour = LEG_COLOURS[leg];
        let label = text && !labelled;
        let drawn = chart.draw_series(std::iter::once(PathElement::new(
            outline,
            colour.stroke_width(2),
        )))?;
        if label {
            drawn
                .label("landed footprint, MuJoCo")
                .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 20, y + 4)], colour));
        }
        let circle = chart.draw_series(std::iter::once(Circle::new(
            (planned[0], planned[1]),
            5,
            BLACK.stroke_width(1),
        )))?;
        if label {
            circle
                .label("planned landing point")
                .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK));
            labelled = true;
        }
    }
    Ok(())
}

/// One height: MuJoCo, reference and kinematic plant (time, z), and its colour.
/// The labelled series' legend (with text only).
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    text: bool,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    if text {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// Measured (MuJoCo), reference and kinematic-plant paths of one trace, and its colour.
type Series = (Vec<(f64, f64)>, Vec<(f64, f64)>, Vec<(f64, f64)>, RGBColor);

/// One trace: the kinematic plant (thin grey; in the legend when labelled), the
/// reference (dashed) and MuJoCo (solid, `width` px), with their labels.
fn draw_trace<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    (measured, reference, kinematic, colour): Series,
    kin_label: Option<String>,
    [ref_label, measured_label]: [String; 2],
    width: u32,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let kin = chart.draw_series(std::iter::once(PathElement::new(
        kinematic,
        KINEMATIC.stroke_width(1),
    )))?;
    if let Some(label) = kin_label {
        kin.label(label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], KINEMATIC));
    }
    chart
        .draw_series(std::iter::once(DashedPathElement::new(
            reference,
            6,
            4,
            colour.stroke_width(1),
        )))?
        .label(ref_label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    chart
        .draw_series(std::iter::once(PathElement::new(
            measured,
            colour.stroke_width(width),
        )))?
        .label(measured_label)
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
        });
    Ok(())
}

fn draw_heights<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &HalTrace,
    kin: &ScenarioRun,
    title: &str,
    text: bool,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let (upper, lower) = root.split_vertically(root.dim_in_pixel().1 / 2);
    let t_end = h.time_s.last().copied().unwrap_or(1.0);
    let panels: [(&DrawingArea<DB, Shift>, &str); 2] = [
        (&upper, "hip (pelvis) height (m)"),
        (&lower, "sole height (m)"),
    ];
    for (panel, (area, label)) in panels.into_iter().enumerate() {
        let values: Vec<f64> = if panel == 0 {
            h.pelvis_m
                .iter()
                .chain(&h.ref_pelvis_m)
                .map(|p| p[2])
                .collect()
        } else {
            h.sole_m
                .iter()
                .chain(&h.ref_sole_m)
                .flatten()
                .map(|p| p[2])
                .collect()
        };
        let yr = range(values.into_iter(), 0.01);
        let mut b = ChartBuilder::on(area);
        b.margin(12);
        if text {
            if panel == 0 {
                b.caption(title, ("sans-serif", 22));
            }
            b.x_label_area_size(35).y_label_area_size(70);
        }
        let mut chart = b.build_cartesian_2d(0.0..t_end, yr)?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(WHITE);
        if text {
            mesh.x_desc("time (s)").y_desc(label);
        } else {
            mesh.disable_x_axis().disable_y_axis();
        }
        mesh.draw()?;
        let series: Vec<Series> = if panel == 0 {
            vec![(
                h.time_s
                    .iter()
                    .zip(&h.pelvis_m)
                    .map(|(t, p)| (*t, p[2]))
                    .collect(),
                h.time_s
                    .iter()
                    .zip(&h.ref_pelvis_m)
                    .map(|(t, p)| (*t, p[2]))
                    .collect(),
                kin.records
                    .iter()
                    .map(|r| (r.time_s, r.pelvis_m[2]))
                    .collect(),
                BLACK,
            )]
        } else {
            (0..2)
                .map(|leg| {
                    (
                        h.time_s
                            .iter()
                            .zip(&h.sole_m[leg])
                            .map(|(t, p)| (*t, p[2]))
                            .collect(),
                        h.time_s
                            .iter()
                            .zip(&h.ref_sole_m[leg])
                            .map(|(t, p)| (*t, p[2]))
                            .collect(),
                        kin.records
                            .iter()
                            .map(|r| (r.time_s, r.sole_m[leg][2]))
                            .collect(),
                        LEG_COLOURS[leg],
                    )
                })
                .collect()
        };
        for (i, (measured, reference, kinematic, colour)) in series.into_iter().enumerate() {
            let name = if panel == 0 {
                "hip"
            } else {
                ["left", "right"][i]
            };
            draw_trace(
                &mut chart,
                (measured, reference, kinematic, colour),
                Some(format!("{name}, kinematic plant")),
                [format!("{name}, reference"), format!("{name}, MuJoCo")],
                2,
            )?;
        }
        legend(&mut chart, text)?;
    }
    Ok(())
}

/// One of the two figures on any backend.
#[allow(clippy::too_many_arguments)]
fn draw_any<DB: DrawingBackend>(
    top: bool,
    root: &DrawingArea<DB, Shift>,
    hal: &HalTrace,
    kinematic: &ScenarioRun,
    obstacles: &[ObstacleBox],
    stem: &str,
    text: bool,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    if top {
        let title = format!("{stem}: feet from above (MuJoCo, reference, kinematic plant)");
        draw_top(root, hal, kinematic, obstacles, &title, text)?;
    } else {
        let title = format!("{stem}: heights (MuJoCo, reference, kinematic plant)");
        draw_heights(root, hal, kinematic, &title, text)?;
    }
    root.present()?;
    Ok(())
}

/// Writes `<stem>_mujoco_top` and `<stem>_mujoco_heights` (SVG and PNG) into `dir`.
pub fn write_mujoco_figures(
    dir: &Path,
    stem: &str,
    hal: &HalTrace,
    kinematic: &ScenarioRun,
    obstacles: &[ObstacleBox],
) -> Result<Vec<PathBuf>, String> {
    let text = crate::figure::fonts_available();
    let mut written = Vec::new();
    for (top, suffix, size) in [
        (true, "mujoco_top", (1500, 700)),
        (false, "mujoco_heights", (1400, 900)),
    ] {
        let svg_path = dir.join(format!("{stem}_{suffix}.svg"));
        let svg = crate::figure::svg_string(size, |root| {
            draw_any(top, root, hal, kinematic, obstacles, stem, text)
        })
        .map_err(|e| format!("{}: {e}", svg_path.display()))?;
        std::fs::write(&svg_path, svg).map_err(|e| format!("{}: {e}", svg_path.display()))?;
        written.push(svg_path);
        let png_path = dir.join(format!("{stem}_{suffix}.png"));
        {
            let root = BitMapBackend::new(&png_path, size).into_drawing_area();
            draw_any(top, &root, hal, kinematic, obstacles, stem, text)
                .map_err(|e| format!("{}: {e}", png_path.display()))?;
        }
        written.push(png_path);
    }
    Ok(written)
}
