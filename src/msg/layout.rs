//! Machine-readable layout of every wire type (size, alignment, and offset,
//! size, scalar type and array dimensions of each field), with the constants,
//! codes and fault bits the bindings define. `tests/bindings_layout.rs` compares
//! it with `bindings/c/sidestep.h` and `bindings/python/sidestep_msgs.py`; the
//! CLI prints it as `sidestep layout --json`. Setup code: allocates.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{
    Contact, GaitReferenceV1, JointTargetsV1, LandingUpdateV1, Leg, MessageHeader, Obstacle,
    ObstaclesV1, RejectCounters, SensorSnapshotV2, SolvePath, SolverStatus, Support, TelemetryV2,
    WireMessage, FORMAT_VERSION, MAX_JOINTS, MAX_OBSTACLES, MAX_PAIRS,
};
use crate::control::FaultFlags;

/// One field of a wire type.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct FieldLayout {
    /// Field name, the same in Rust, C and Python.
    pub name: &'static str,
    /// Byte offset from the start of the type.
    pub offset: usize,
    /// Size in bytes.
    pub size: usize,
    /// Innermost element type: `u8`, `u16`, `u32`, `u64`, `i64`, `f64`, or the
    /// Rust name of a nested struct (`MessageHeader`, ...).
    pub scalar: &'static str,
    /// Array dimensions, outermost first; empty for a scalar.
    pub dims: Vec<usize>,
}

/// One wire type.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct TypeLayout {
    /// Rust name; the C struct is `Sidestep<name>`, the Python class `<name>`.
    pub name: &'static str,
    /// iceoryx2 type name for payloads, `None` for nested structs.
    pub type_name: Option<&'static str>,
    /// `size_of` in bytes.
    pub size: usize,
    /// `align_of` in bytes.
    pub align: usize,
    /// Every field in declaration (= offset) order.
    pub fields: Vec<FieldLayout>,
}

/// Everything a binding must agree on.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Layout {
    /// Integer constants and enumeration codes by binding name (`MAX_JOINTS`,
    /// `SUPPORT_DOUBLE`, ...); C prefixes them with `SIDESTEP_`.
    pub constants: BTreeMap<String, u64>,
    /// Fault bits by name ([`FaultFlags::NAMES`]); C prefixes `SIDESTEP_FAULT_`.
    pub fault_flags: BTreeMap<&'static str, u32>,
    /// Nested structs first, then the payloads.
    pub types: Vec<TypeLayout>,
}

/// A type that may appear in a wire struct, with its layout vocabulary.
trait WireType {
    const SCALAR: &'static str;
    fn push_dims(_dims: &mut Vec<usize>) {}
}

macro_rules! scalar {
    ($($t:ty => $name:literal),*) => {
        $(impl WireType for $t { const SCALAR: &'static str = $name; })*
    };
}

scalar!(u8 => "u8", u16 => "u16", u32 => "u32", u64 => "u64", i64 => "i64", f64 => "f64",
    MessageHeader => "MessageHeader", Obstacle => "Obstacle", RejectCounters => "RejectCounters");

impl<T: WireType, const N: usize> WireType for [T; N] {
    const SCALAR: &'static str = T::SCALAR;
    fn push_dims(dims: &mut Vec<usize>) {
        dims.push(N);
        T::push_dims(dims);
    }
}

/// Layout of the field reached by `_get` (the accessor only fixes the type).
fn field<T, F: WireType>(name: &'static str, offset: usize, _get: fn(&T) -> &F) -> FieldLayout {
    let mut dims = Vec::new();
    F::push_dims(&mut dims);
    FieldLayout {
        name,
        offset,
        size: core::mem::size_of::<F>(),
        scalar: F::SCALAR,
        dims,
    }
}

/// A `TypeLayout` listing the given fields. The destructuring pattern fails to
/// compile when a field of the struct is missing from the list.
macro_rules! type_layout {
    ($t:ident, $type_name:expr, [$($f:ident),+ $(,)?]) => {{
        let _all_fields_listed = |m: &$t| {
            let $t { $($f: _),+ } = m;
        };
        TypeLayout {
            name: stringify!($t),
            type_name: $type_name,
            size: core::mem::size_of::<$t>(),
            align: core::mem::align_of::<$t>(),
            fields: vec![$(field::<$t, _>(stringify!($f), core::mem::offset_of!($t, $f), |m| &m.$f)),+],
        }
    }};
}

/// The layout of every wire type, constant and fault bit.
#[must_use]
pub fn layout() -> Layout {
    let mut constants = BTreeMap::new();
    for (name, value) in [
        ("FORMAT_VERSION", u64::from(FORMAT_VERSION)),
        ("MAX_JOINTS", MAX_JOINTS as u64),
        ("MAX_OBSTACLES", MAX_OBSTACLES as u64),
        ("MAX_PAIRS", MAX_PAIRS as u64),
    ] {
        constants.insert(name.to_owned(), value);
    }
    fn codes<T: Copy>(
        out: &mut BTreeMap<String, u64>,
        prefix: &str,
        all: &[(T, &str)],
        code: fn(T) -> u8,
    ) {
        for (v, name) in all {
            out.insert(format!("{prefix}_{name}"), u64::from(code(*v)));
        }
    }
    codes(
        &mut constants,
        Support::PREFIX,
        Support::ALL,
        Support::as_u8,
    );
    codes(&mut constants, Leg::PREFIX, Leg::ALL, Leg::as_u8);
    codes(
        &mut constants,
        Contact::PREFIX,
        Contact::ALL,
        Contact::as_u8,
    );
    codes(
        &mut constants,
        SolvePath::PREFIX,
        SolvePath::ALL,
        SolvePath::as_u8,
    );
    codes(
        &mut constants,
        SolverStatus::PREFIX,
        SolverStatus::ALL,
        SolverStatus::as_u8,
    );

    let fault_flags = FaultFlags::NAMES.iter().map(|(f, n)| (*n, f.0)).collect();

    let types = vec![
        type_layout!(
            MessageHeader,
            None,
            [
                format_version,
                _pad0,
                sequence,
                publisher_epoch,
                source_timestamp_ns,
                publish_timestamp_ns,
            ]
        ),
        type_layout!(
            Obstacle,
            None,
            [id, _pad0, world_p_center_m, world_q, half_extents_m]
        ),
        type_layout!(
            RejectCounters,
            None,
            [
                non_finite,
                out_of_range,
                wrong_version,
                sequence,
                stale,
                implausible,
            ]
        ),
        type_layout!(
            SensorSnapshotV2,
            Some(SensorSnapshotV2::TYPE_NAME),
            [
                header,
                joint_count,
                foot_contact,
                imu_valid,
                _pad0,
                q_rad,
                qdot_rad_s,
                world_q_pelvis,
                pelvis_omega_rad_s,
                pelvis_acceleration_m_s2,
                sole_wrench_valid,
                _pad1,
                sole_force_n,
                sole_torque_n_m,
            ]
        ),
        type_layout!(
            GaitReferenceV1,
            Some(GaitReferenceV1::TYPE_NAME),
            [
                header,
                step_index,
                support,
                landing_modification_armed,
                support_leg,
                _pad0,
                swing_progress,
                time_s,
                pelvis_p_sole_m,
                pelvis_q_sole,
                pelvis_twist_sole,
                w_e,
                world_p_support_sole_m,
                world_q_support_sole,
                world_landing_xy_m,
            ]
        ),
        type_layout!(
            ObstaclesV1,
            Some(ObstaclesV1::TYPE_NAME),
            [header, count, _pad0, obstacles]
        ),
        type_layout!(
            JointTargetsV1,
            Some(JointTargetsV1::TYPE_NAME),
            [
                header,
                joint_count,
                fault_flags,
                solve_path,
                solver_status,
                _pad0,
                tick,
                input_sensor_sequence,
                q_target_rad,
                qdot_target_rad_s,
            ]
        ),
        type_layout!(
            LandingUpdateV1,
            Some(LandingUpdateV1::TYPE_NAME),
            [
                header,
                step_index,
                swing_leg,
                active,
                _pad0,
                world_shift_xy_m,
                tick,
            ]
        ),
        type_layout!(
            TelemetryV2,
            Some(TelemetryV2::TYPE_NAME),
            [
                header,
                tick,
                period_ns,
                wake_latency_ns,
                compute_ns,
                end_to_deadline_ns,
                sensor_age_ns,
                gait_age_ns,
                obstacles_age_ns,
                deadline_misses,
                missed_cycles,
                fault_flags,
                solver_status,
                solve_path,
                solver_iterations,
                pair_count,
                obstacle_count,
                min_distance_m,
                pair_distance_m,
                active_collision_rows,
                present_collision_rows,
                active_lower_bounds,
                active_upper_bounds,
                snapshot_to_target_ns,
                receive_ns,
                supervise_ns,
                assemble_ns,
                solve_ns,
                publish_ns,
                _pad1,
                sensor_source_timestamp_ns,
                targets_publish_timestamp_ns,
                sensor_rejects,
                gait_rejects,
                obstacle_rejects,
                hold_ticks,
                qp_failures,
                relaxed_ticks,
                clarabel_ticks,
                warm_ticks,
                targets_published,
                allocations_other_ticks,
                allocations_clarabel_ticks,
            ]
        ),
    ];
    Layout {
        constants,
        fault_flags,
        types,
    }
}

/// [`layout`] as pretty-printed JSON (the output of `sidestep layout --json`).
#[must_use]
pub fn layout_json() -> String {
    serde_json::to_string_pretty(&layout())
        .unwrap_or_else(|e| format!("{{\"error\": \"layout serialisation failed: {e}\"}}"))
}

/// Checks that `t`'s fields tile it exactly, in order: no implicit padding, no
/// overlap, nothing past the end. Returns a description of the first gap.
pub fn check_tiling(t: &TypeLayout) -> Result<(), String> {
    let mut end = 0;
    for f in &t.fields {
        if f.offset != end {
            return Err(format!(
                "{}.{} at {} but previous field ends at {end}",
                t.name, f.name, f.offset
            ));
        }
        end = f.offset + f.size;
    }
    if end != t.size {
        return Err(format!(
            "{}: fields end at {end}, size is {}",
            t.name, t.size
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_type_is_tiled_without_implicit_padding() {
        for t in layout().types {
            assert_eq!(check_tiling(&t), Ok(()));
            assert_eq!(t.align, 8, "{}", t.name);
        }
    }

    #[test]
    fn tiling_check_finds_a_gap() {
        let mut t = layout().types.remove(3);
        t.fields.remove(2);
        assert!(check_tiling(&t).is_err());
        let mut t = layout().types.remove(0);
        t.size += 8;
        assert!(check_tiling(&t).is_err());
    }

    #[test]
    fn array_dims_and_scalars_are_described() {
        let l = layout();
        let gait = l
            .types
            .iter()
            .find(|t| t.name == "GaitReferenceV1")
            .unwrap();
        let twist = gait
            .fields
            .iter()
            .find(|f| f.name == "pelvis_twist_sole")
            .unwrap();
        assert_eq!(
            (twist.scalar, twist.dims.as_slice(), twist.size),
            ("f64", &[2, 6][..], 96)
        );
        let obstacles = l.types.iter().find(|t| t.name == "ObstaclesV1").unwrap();
        let list = obstacles.fields.last().unwrap();
        assert_eq!(
            (list.scalar, list.dims.as_slice()),
            ("Obstacle", &[MAX_OBSTACLES][..])
        );
    }

    #[test]
    fn json_round_trips_and_lists_every_fault_flag() {
        let v: serde_json::Value = serde_json::from_str(&layout_json()).unwrap();
        assert_eq!(v["constants"]["MAX_PAIRS"], 55);
        assert_eq!(v["constants"]["SOLVER_STATUS_SOLVED"], 1);
        assert_eq!(
            v["fault_flags"].as_object().unwrap().len(),
            FaultFlags::NAMES.len()
        );
        assert_eq!(v["types"][3]["type_name"], "sidestep::SensorSnapshotV2");
        assert!(v["types"][0]["type_name"].is_null());
    }
}
