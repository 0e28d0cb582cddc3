//! The sole rectangle a scenario walks with: plain data (a scenario key), so
//! the scenario types can name it without the geometry that places it in the
//! world (`foot_geometry`, which reads the footstep plan built from scenarios).

use nalgebra::Vector2;

/// The sole rectangle about the ankle axis, in the sole frame (m).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
pub struct FootRectangle {
    /// Rear edge (m, sole x).
    pub x_min_m: f64,
    /// Front edge (m, sole x).
    pub x_max_m: f64,
    /// Half width (m, sole y).
    pub half_width_m: f64,
    /// Height of the foot volume above the sole (m).
    pub height_m: f64,
}

impl Default for FootRectangle {
    /// COMAN's foot, [`FootRectangle::PAPER`].
    fn default() -> Self {
        Self::PAPER
    }
}

impl FootRectangle {
    /// The paper's foot: 0.14 × 0.09 m, x from −0.06 to 0.08 m, 0.04 m thick
    /// (`config/robots/coman.toml` foot volumes).
    pub const PAPER: FootRectangle = FootRectangle {
        x_min_m: -0.06,
        x_max_m: 0.08,
        half_width_m: 0.045,
        height_m: 0.04,
    };

    /// Centre of the rectangle in the sole frame (m): the ZMP reference point.
    pub fn center_sole_m(&self) -> Vector2<f64> {
        Vector2::new(0.5 * (self.x_min_m + self.x_max_m), 0.0)
    }
}
