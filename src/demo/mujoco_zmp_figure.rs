//! The ZMP figure of a MuJoCo HAL run: the measured ZMP (the HAL's fz-weighted
//! centre of pressure of the loaded feet, world) in x and y over time with the
//! soles beside it, the reference ZMP when the gait node logged one
//! (`gait_log.csv`, dashed), and the measured ZMP's margin to the support
//! polygon (+ inside). Time is the gait's (`gait_time_s` of the HAL log, the
//! clock `gait_log.csv` is stamped in).
//!
//! Offline code after the run (allocates, writes files).

use std::error::Error;
use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::mujoco_figures::{GaitZmpLog, HalTrace};
use crate::figure::finite_extent;

const LEG_COLOURS: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];
const REFERENCE: RGBColor = RGBColor(44, 160, 44);

fn padded(values: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = finite_extent(values);
    if lo > hi {
        return -1.0..1.0;
    }
    (lo - pad)..(hi + pad)
}

/// Runs of consecutive finite points (a path must not bridge the gaps where no
/// foot carried the robot).
fn finite_runs(points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for p in points {
        if p.0.is_finite() && p.1.is_finite() {
            if let Some(last) = runs.last_mut() {
                last.push(p);
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// A black line through the finite `points`, broken where they are not, with
/// `label` in the legend once. One pixel wide: plotters' bitmap backend draws
/// a vertical segment of a wider line (the ZMP jumps at a touchdown) as a stray
/// line across the whole figure.
fn draw_with_gaps<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: impl Iterator<Item = (f64, f64)>,
    label: &str,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    for (i, run) in finite_runs(points).into_iter().enumerate() {
        let s = chart.draw_series(std::iter::once(PathElement::new(
            run,
            BLACK.stroke_width(1),
        )))?;
        if i == 0 {
            s.label(label)
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        }
    }
    Ok(())
}

/// The time axis: the gait's time where logged, else the HAL's.
fn times(h: &HalTrace) -> Vec<f64> {
    if h.gait_time_s.len() == h.time_s.len() && h.gait_time_s.iter().all(|t| t.is_finite()) {
        h.gait_time_s.clone()
    } else {
        h.time_s.clone()
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &HalTrace,
    reference: Option<&GaitZmpLog>,
    title: &str,
    text: bool,
) -> Result<(), Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let t = times(h);
    let t_range = padded(t.iter().copied(), 0.0);
    let panels = root.split_evenly((3, 1));
    for (axis, area) in panels.iter().enumerate() {
        let mut b = ChartBuilder::on(area);
        b.margin(12);
        if text {
            if axis == 0 {
                b.caption(title, ("sans-serif", 20));
            }
            b.x_label_area_size(35).y_label_area_size(70);
        }
        let y_values: Vec<f64> = if axis < 2 {
            h.zmp_m
                .iter()
                .map(|z| z[axis])
                .chain(h.sole_m.iter().flatten().map(|p| p[axis]))
                .chain(
                    reference
                        .iter()
                        .flat_map(|r| r.zmp_ref_m.iter().map(|z| z[axis])),
                )
                .collect()
        } else {
            h.zmp_margin_m
                .iter()
                .map(|m| m * 1e3)
                .chain([0.0])
                .collect()
        };
        let mut chart =
            b.build_cartesian_2d(t_range.clone(), padded(y_values.into_iter(), 0.005))?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(WHITE);
        if text {
            mesh.x_desc("gait time (s)").y_desc(
                [
                    "ZMP x, world (m)",
                    "ZMP y, world (m)",
                    "ZMP margin (mm, + inside)",
                ][axis],
            );
        } else {
            mesh.disable_x_axis().disable_y_axis();
        }
        mesh.draw()?;
        if axis == 2 {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(t_range.start, 0.0), (t_range.end, 0.0)],
                BLACK.stroke_width(1),
            )))?;
            draw_with_gaps(
                &mut chart,
                t.iter().zip(&h.zmp_margin_m).map(|(t, m)| (*t, m * 1e3)),
                "margin of the measured ZMP to the support polygon",
            )?;
        } else {
            for leg in 0..2 {
                let colour = LEG_COLOURS[leg];
                let s = chart.draw_series(std::iter::once(PathElement::new(
                    t.iter()
                        .zip(&h.sole_m[leg])
                        .map(|(t, p)| (*t, p[axis]))
                        .collect::<Vec<_>>(),
                    colour.stroke_width(1),
                )))?;
                s.label(format!("{} sole, MuJoCo", ["left", "right"][leg]))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            }
            if let Some(r) = reference {
                chart
                    .draw_series(std::iter::once(DashedPathElement::new(
                        r.time_s
                            .iter()
                            .zip(&r.zmp_ref_m)
                            .map(|(t, z)| (*t, z[axis]))
                            .collect::<Vec<_>>(),
                        6,
                        4,
                        REFERENCE.stroke_width(1),
                    )))?
                    .label("reference ZMP (gait_log.csv)")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], REFERENCE));
            }
            draw_with_gaps(
                &mut chart,
                t.iter().zip(&h.zmp_m).map(|(t, z)| (*t, z[axis])),
                "measured ZMP, MuJoCo",
            )?;
        }
        if text {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}

/// Writes `<stem>_mujoco_zmp` (SVG and PNG) into `dir`; `reference` is the
/// gait node's log when it wrote one (the caption says when it did not).
pub fn write_zmp_figure(
    dir: &Path,
    stem: &str,
    hal: &HalTrace,
    reference: Option<&GaitZmpLog>,
) -> Result<Vec<PathBuf>, String> {
    let text = crate::figure::fonts_available();
    let title = match reference {
        Some(_) => format!("{stem}: ZMP measured in MuJoCo and the gait's reference"),
        None => format!("{stem}: ZMP measured in MuJoCo (no gait_log.csv: no reference ZMP)"),
    };
    let size = (1400, 1100);
    let svg_path = dir.join(format!("{stem}_mujoco_zmp.svg"));
    let svg = crate::figure::svg_string(size, |root| draw(root, hal, reference, &title, text))
        .map_err(|e| format!("{}: {e}", svg_path.display()))?;
    std::fs::write(&svg_path, svg).map_err(|e| format!("{}: {e}", svg_path.display()))?;
    let png_path = dir.join(format!("{stem}_mujoco_zmp.png"));
    {
        let root = BitMapBackend::new(&png_path, size).into_drawing_area();
        draw(&root, hal, reference, &title, text)
            .map_err(|e| format!("{}: {e}", png_path.display()))?;
    }
    Ok(vec![svg_path, png_path])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gait_log_is_read_when_present_and_gaps_break_the_line() {
        let dir = std::env::temp_dir().join(format!("sidestep-zmp-figure-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let _ = std::fs::remove_file(dir.join("gait_log.csv"));
        assert!(GaitZmpLog::read(&dir).is_none());
        // The stabiliser's log (`sidestep gait --log`): only three columns are used.
        std::fs::write(
            dir.join("gait_log.csv"),
            "tick,time_s,support_planned,support_measured,zmp_ref_x_m,zmp_ref_y_m,\
             zmp_measured_x_m,zmp_measured_y_m,zmp_valid,normal_force_n,com_offset_x_m,\
             com_offset_y_m,com_offset_z_m,pelvis_roll_measured_rad,pelvis_pitch_measured_rad\n\
             0,0.0,0,0,0.02,0.0,0.021,0.001,1,314.0,0,0,0,0,0\n\
             1,0.005,0,0,0.025,-0.01,nan,nan,0,0.0,0,0,0,0,0\n",
        )
        .unwrap();
        let log = GaitZmpLog::read(&dir).unwrap();
        assert_eq!(log.time_s, vec![0.0, 0.005]);
        assert_eq!(log.zmp_ref_m, vec![[0.02, 0.0], [0.025, -0.01]]);
        std::fs::remove_dir_all(&dir).ok();
        let runs = finite_runs(
            [
                (0.0, 1.0),
                (1.0, f64::NAN),
                (2.0, 2.0),
                (3.0, 3.0),
                (4.0, f64::NAN),
            ]
            .into_iter(),
        );
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
