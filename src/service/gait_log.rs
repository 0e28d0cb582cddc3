//! `sidestep gait --log FILE`: one CSV row per generator step, what the stabiliser
//! measured and did (columns in [`HEADER`]; ZMPs in the world frame; supports as
//! `left` / `right` / `double`, and `none` for a measured support with no foot
//! loaded). The rows go through a 1 MiB `BufWriter` made at setup: formatting
//! into it does not allocate, and when it fills the kernel write is a system call,
//! not an allocation (tests/gait_alloc.rs counts).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::gait::{GaitSample, StabiliserReport, Support};

/// The CSV header (the figures read these names).
pub const HEADER: &str = "tick,time_s,support_planned,support_measured,zmp_ref_x_m,zmp_ref_y_m,zmp_measured_x_m,zmp_measured_y_m,zmp_valid,normal_force_n,com_offset_x_m,com_offset_y_m,com_offset_z_m,pelvis_roll_measured_rad,pelvis_pitch_measured_rad";

/// Buffer of the log writer (bytes): ~7000 rows between kernel writes.
const BUFFER_BYTES: usize = 1 << 20;

fn support_name(s: Option<Support>) -> &'static str {
    match s {
        Some(Support::Left) => "left",
        Some(Support::Right) => "right",
        Some(Support::Double) => "double",
        None => "none",
    }
}

/// The open log.
pub struct GaitLog<W: Write> {
    out: BufWriter<W>,
    /// The first write error, if any (the rows after it are dropped).
    failed: Option<std::io::Error>,
}

impl GaitLog<File> {
    /// Creates `path` and writes the header (setup).
    pub fn create(path: &Path) -> std::io::Result<Self> {
        GaitLog::new(File::create(path)?)
    }
}

impl<W: Write> GaitLog<W> {
    /// A log on `sink`, header written.
    pub fn new(sink: W) -> std::io::Result<Self> {
        let mut out = BufWriter::with_capacity(BUFFER_BYTES, sink);
        writeln!(out, "{HEADER}")?;
        Ok(GaitLog { out, failed: None })
    }

    /// One row: the sample the step produced and the stabiliser's report of it.
    pub fn row(&mut self, s: &GaitSample, r: &StabiliserReport) {
        if self.failed.is_some() {
            return;
        }
        let (zr, zm, c) = (&s.zmp_ref_world_m, &r.zmp_measured_world_m, &r.com_offset_m);
        let written = writeln!(
            self.out,
            "{},{:.3},{},{},{:.6},{:.6},{:.6},{:.6},{},{:.3},{:.6},{:.6},{:.6},{:.6},{:.6}",
            s.tick,
            s.time_s,
            support_name(Some(s.support)),
            support_name(r.support_measured),
            zr.x,
            zr.y,
            zm.x,
            zm.y,
            u8::from(r.zmp_valid),
            r.normal_force_n,
            c.x,
            c.y,
            c.z,
            r.pelvis_roll_measured_rad,
            r.pelvis_pitch_measured_rad,
        );
        if let Err(e) = written {
            self.failed = Some(e);
        }
    }

    /// Flushes; returns the first error of the run, if any.
    pub fn finish(mut self) -> std::io::Result<W> {
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        self.out.into_inner().map_err(|e| e.into_error())
    }
}
