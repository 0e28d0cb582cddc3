//! Top view of the feet (paper Figs 5, 6, 8, 10): sole trajectories (reference dashed,
//! measured solid; left blue, right red), planned and landed footprints, footsteps
//! moved by eq 31 and the obstacles' footprints, x forward, y left, equal aspect.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::clip::clip_to_box;
use super::render::{FigResult, Figure};
use super::style::{
    above_legend, bounds, clipped_polygon, equal_aspect, grid_chart, leg_color, leg_paths, legend,
};
use super::style::{outline_path, run_title, Mark, MOVED, OBSTACLE, TITLE_PX};
use super::style::{LEGEND_PX, MARGIN_PX, RIGHT_MARGIN_PX, X_LABELS_PX, Y_LABELS_PX};
use crate::gait::Footstep;
use crate::scenario::ScenarioRun;

/// Canvas width (px); the height follows the data's aspect.
const WIDTH_PX: u32 = 1500;
/// Obstacles are shown up to this far beyond the feet's extent (m).
const OBSTACLE_REACH_M: f64 = 0.06;

/// The top-view figure of a run.
pub(crate) struct TopView<'a> {
    run: &'a ScenarioRun,
    /// Sole trajectories thinned to 0.5 mm steps: [leg][reference, measured] (m).
    paths: [[Vec<(f64, f64)>; 2]; 2],
    /// Bounds of everything drawn (m), before the equal-aspect growth.
    x_m: std::ops::Range<f64>,
    y_m: std::ops::Range<f64>,
}

impl<'a> TopView<'a> {
    /// Gathers the run's paths and the extent of the figure.
    pub(crate) fn new(run: &'a ScenarioRun) -> Self {
        let paths = [0, 1].map(|leg| {
            [
                thin(
                    run.records
                        .iter()
                        .map(|r| (r.sole_ref_m[leg][0], r.sole_ref_m[leg][1])),
                ),
                thin(
                    run.records
                        .iter()
                        .map(|r| (r.sole_m[leg][0], r.sole_m[leg][1])),
                ),
            ]
        });
        let rect = run.foot;
        let mut pts: Vec<[f64; 2]> = paths
            .iter()
            .flatten()
            .flatten()
            .map(|p| [p.0, p.1])
            .collect();
        for f in footprints(run) {
            pts.extend(rect.corners_world(&f.1).iter().map(|c| [c.x, c.y]));
        }
        // Obstacles count only near the feet: a long bar would squash the figure.
        let (fx, fy) = bounds(pts.iter().copied(), OBSTACLE_REACH_M);
        for o in &run.obstacles {
            let c = clip_to_box(
                &o.footprint_world().map(|c| [c.x, c.y]),
                (fx.start, fx.end),
                (fy.start, fy.end),
            );
            pts.extend(c);
        }
        let (x_m, y_m) = bounds(pts, 0.03);
        Self {
            run,
            paths,
            x_m,
            y_m,
        }
    }

    fn plot_px(&self) -> (u32, u32) {
        let w = WIDTH_PX - MARGIN_PX - RIGHT_MARGIN_PX - Y_LABELS_PX;
        let ratio = (self.y_m.end - self.y_m.start) / (self.x_m.end - self.x_m.start).max(1e-6);
        (w, ((f64::from(w) * ratio) as u32).clamp(260, 900))
    }
}

/// Every footprint to draw: (leg, pose, kind).
fn footprints(run: &ScenarioRun) -> Vec<(usize, Footstep, Kind)> {
    let mut out = Vec::new();
    for (leg, f) in run.initial_footsteps.iter().enumerate() {
        out.push((leg, *f, Kind::Landed));
    }
    for (k, plan) in run.planned_footsteps.iter().enumerate() {
        out.push((plan.leg, plan.pose, Kind::Planned));
        if let Some(fin) = run.final_footsteps.get(k) {
            if (fin.pose.position_m - plan.pose.position_m).norm() > 1e-3 {
                out.push((fin.leg, fin.pose, Kind::Moved));
            }
        }
    }
    for l in &run.landings {
        let yaw_rad = run
            .final_footsteps
            .get(l.step)
            .map_or(0.0, |s| s.pose.yaw_rad);
        let pose = Footstep {
            position_m: nalgebra::Vector2::new(l.landed_m[0], l.landed_m[1]),
            yaw_rad,
        };
        out.push((l.leg, pose, Kind::Landed));
    }
    out
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Planned,
    Moved,
    Landed,
}

/// Drops points closer than 0.5 mm to the last kept one (stance phases repeat).
pub(crate) fn thin(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for p in points.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        match out.last() {
            Some(q) if (p.0 - q.0).hypot(p.1 - q.1) < 5e-4 => {}
            _ => out.push(p),
        }
    }
    out
}

impl Figure for TopView<'_> {
    const SUFFIX: &'static str = "top";

    fn title(&self) -> String {
        let min = ("min distance", self.run.metrics.min_distance_m);
        run_title(self.run, "top view of the feet", Some(min))
    }

    fn size_px(&self) -> (u32, u32) {
        let (_, h) = self.plot_px();
        (
            WIDTH_PX,
            h + 2 * MARGIN_PX + TITLE_PX + X_LABELS_PX + LEGEND_PX,
        )
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, text: bool) -> FigResult
    where
        DB::ErrorType: 'static,
    {
        let run = self.run;
        let (w, h) = area.dim_in_pixel();
        let (chart_area, legend_area) = above_legend(area);
        let (lx, ly) = if text {
            (Y_LABELS_PX, X_LABELS_PX)
        } else {
            (0, 0)
        };
        let plot = (
            w.saturating_sub(MARGIN_PX + RIGHT_MARGIN_PX + lx),
            (h.saturating_sub(LEGEND_PX)).saturating_sub(2 * MARGIN_PX + ly),
        );
        let (xr, yr) = equal_aspect(self.x_m.clone(), self.y_m.clone(), plot);
        let (bx, by) = ((xr.start, xr.end), (yr.start, yr.end));
        let mut chart = grid_chart(&chart_area, xr, yr, ("x (m)", "y (m)"), text)?;
        for o in &run.obstacles {
            let footprint = o.footprint_world().map(|c| [c.x, c.y]);
            let edge = Some(RGBColor(90, 90, 90).into());
            clipped_polygon(
                &mut chart,
                &footprint,
                (bx, by),
                OBSTACLE.mix(0.8).filled(),
                edge,
            )?;
        }
        let rect = run.foot;
        // Landed (solid) first, so the planned and moved outlines stay visible on top.
        let mut prints = footprints(run);
        prints.sort_by_key(|p| match p.2 {
            Kind::Landed => 0,
            Kind::Planned => 1,
            Kind::Moved => 2,
        });
        for (leg, pose, kind) in prints {
            let ring = outline_path(&rect.corners_world(&pose).map(|c| [c.x, c.y]));
            match kind {
                Kind::Planned => {
                    let s = leg_color(leg).mix(0.9).stroke_width(1);
                    chart.draw_series(std::iter::once(DashedPathElement::new(ring, 6, 4, s)))?;
                }
                Kind::Moved => {
                    let s = MOVED.stroke_width(2);
                    chart.draw_series(std::iter::once(DashedPathElement::new(ring, 6, 4, s)))?;
                }
                Kind::Landed => {
                    chart.draw_series(std::iter::once(PathElement::new(
                        ring,
                        leg_color(leg).stroke_width(2),
                    )))?;
                }
            }
        }
        leg_paths(&mut chart, &self.paths)?;
        if text {
            let mut entries = vec![
                ("left reference / planned", leg_color(0), Mark::Dashed),
                ("left measured / landed", leg_color(0), Mark::Solid),
                ("right reference / planned", leg_color(1), Mark::Dashed),
                ("right measured / landed", leg_color(1), Mark::Solid),
            ];
            if footprints(run).iter().any(|f| f.2 == Kind::Moved) {
                entries.push(("footstep moved by eq 31", MOVED, Mark::Dashed));
            }
            if !run.obstacles.is_empty() {
                entries.push(("obstacle", OBSTACLE, Mark::Filled));
            }
            legend(&legend_area, &entries)?;
        }
        Ok(())
    }
}
