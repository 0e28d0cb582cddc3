//! W_e schedule (paper Sec II-A.1): relaxed sole DoFs take a small weight during
//! swing, reached and left through third-order polynomial blends, so every entry is
//! at the default at lift-off and again at touchdown. Allocation-free.

use super::scenario_spec::{CartesianDof, WeightsSpec};
use super::swing::smoothstep3;

/// Which W_e entries relax and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightSchedule {
    default: f64,
    relaxed: f64,
    blend_s: f64,
    swing_mask: [bool; 6],
    support_mask: [bool; 6],
}

fn mask(dofs: &[CartesianDof]) -> [bool; 6] {
    let mut m = [false; 6];
    for d in dofs {
        if let Some(e) = m.get_mut(d.index()) {
            *e = true;
        }
    }
    m
}

impl WeightSchedule {
    /// From the scenario's `[weights]` table.
    pub fn from_spec(spec: &WeightsSpec) -> Self {
        WeightSchedule {
            default: spec.default,
            relaxed: spec.relaxed,
            blend_s: spec.blend_s,
            swing_mask: mask(&spec.relaxed_swing),
            support_mask: mask(&spec.relaxed_support),
        }
    }

    /// Weight of a relaxed entry `elapsed_s` into a swing of `swing_s`: default at both
    /// ends, `relaxed` between the two cubic blends.
    pub fn relaxed_weight_at(&self, elapsed_s: f64, swing_s: f64) -> f64 {
        let (d, r, b) = (self.default, self.relaxed, self.blend_s);
        if elapsed_s <= 0.0 || elapsed_s >= swing_s {
            d
        } else if elapsed_s < b {
            d + (r - d) * smoothstep3(elapsed_s / b)
        } else if elapsed_s > swing_s - b {
            r + (d - r) * smoothstep3((elapsed_s - (swing_s - b)) / b)
        } else {
            r
        }
    }

    /// Writes W_e (6 per sole, left then right, order vx vy vz wx wy wz) into `out`;
    /// `swing` is `Some((swing_leg, elapsed_s, swing_s))` during single support.
    pub fn write_to(
        &self,
        swing: Option<(usize, f64, f64)>,
        out: &mut [f64; super::sample::W_E_LEN],
    ) {
        out.fill(self.default);
        let Some((swing_leg, elapsed_s, swing_s)) = swing else {
            return;
        };
        let w = self.relaxed_weight_at(elapsed_s, swing_s);
        for (leg, chunk) in out.chunks_exact_mut(6).enumerate() {
            let m = if leg == swing_leg {
                &self.swing_mask
            } else {
                &self.support_mask
            };
            for (e, relaxed) in chunk.iter_mut().zip(m) {
                if *relaxed {
                    *e = w;
                }
            }
        }
    }
}
