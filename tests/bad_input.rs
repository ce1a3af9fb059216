//! The bad-input corpus (issue 5, item 7): one case for every error message the readers can give
//! (`src/urdf/*.rs`, `src/scenario/read*.rs`, `src/scene/*.rs`, `src/cli/scenario.rs`, and the
//! mesh error of `src/geometry`), each run through the command line and checked for its exit
//! code, the exact `file:line:col: ` that starts the message (or `error: ` where the input has no
//! position: a file that cannot be opened, a command-line flag) and the key words of the message.
//!
//! The corpus is `tests/fixtures/bad_input/`: `urdf_*.urdf` for the URDF reader (`tribo check
//! FILE`), `scenario_*.json` with the CSV files they name for the scenario reader (`tribo analyse
//! robots/slider_crank.urdf --scenario FILE`), and a few models of their own for the scene's
//! checks (degrees of freedom, joints that cannot be driven, not planar). The commands run in that
//! directory with relative names, so the positions read `urdf_zero_mass.urdf:5:21: …`.
//!
//! The table is the specification: one row per message, with the file that triggers it. A fixture
//! that no row uses fails the test (`every_fixture_is_used`), so the corpus stays in step.
//!
//! Messages without a case here, and why (see also the report of issue 5):
//! * `src/urdf/build.rs` "its principal moments cannot be computed": the symmetric eigensolver on a
//!   finite matrix scaled to entries ≤ 1 does not fail in practice (unreachable);
//! * `src/scenario/read.rs` "is too large" (a `steps` count above `usize::MAX`): unreachable on
//!   64-bit targets, where every JSON integer fits;
//! * `src/scenario/read.rs` "malformed JSON": a safeguard for the position indexer disagreeing with
//!   serde_json; unreachable by design (the fuzz target `parse_scenario` checks it stays so);
//! * `src/scenario/read.rs` `read_trajectory` "cannot read the trajectory file": not used by the
//!   command line (library only).

use assert_cmd::Command;
use std::path::{Path, PathBuf};

/// How a case runs `tribo` (in `tests/fixtures/bad_input/`).
#[derive(Clone, Copy, Debug)]
enum Run {
    /// `tribo check FILE`.
    Check,
    /// `tribo analyse robots/slider_crank.urdf --scenario FILE --format json`.
    Scenario,
    /// `tribo analyse URDF --scenario FILE --format json EXTRA…`, both fixtures.
    With(&'static str, &'static [&'static str]),
    /// `tribo analyse robots/slider_crank.urdf ARGS… --format json`; `@scenario` stands for
    /// robots/slider_crank.json, `FILE` for the case's file.
    Flags(&'static [&'static str]),
}

use Run::*;

/// One error message: the file that triggers it, how, and what must come out.
struct Case {
    /// The fixture (or a name that must not exist, for "cannot read").
    file: &'static str,
    run: Run,
    /// Exit code: 2 for bad input.
    code: i32,
    /// `file:line:col` the first line of stderr starts with, or None for `error: `.
    at: Option<&'static str>,
    /// Words the message must hold.
    words: &'static [&'static str],
    /// Where the message is made.
    source: &'static str,
}

const fn case(
    source: &'static str,
    file: &'static str,
    run: Run,
    at: Option<&'static str>,
    words: &'static [&'static str],
) -> Case {
    Case {
        file,
        run,
        code: 2,
        at,
        words,
        source,
    }
}

const URDF_MOD: &str = "src/urdf/mod.rs";
const SOURCE: &str = "src/urdf/source.rs";
const CHECK: &str = "src/urdf/check.rs";
const TAGS: &str = "src/urdf/tags.rs";
const BUILD: &str = "src/urdf/build.rs";
const TOPOLOGY: &str = "src/urdf/topology.rs";
const GEOMETRY: &str = "src/urdf/geometry.rs";
const READ: &str = "src/scenario/read.rs";
const UNITS: &str = "src/units.rs (through src/scenario/read.rs)";
const CSV: &str = "src/scenario/read/csv.rs";
const SCENE: &str = "src/scene/mod.rs";
const DRIVE: &str = "src/scene/drive.rs";
const LOADS: &str = "src/scene/loads.rs";
const DOF: &str = "src/scene/dof.rs";
const CLI: &str = "src/cli/scenario.rs";
const MESH: &str = "src/geometry/mod.rs";

#[rustfmt::skip]
const CASES: &[Case] = &[
    // ---- src/urdf/mod.rs
    case(URDF_MOD, "no_such_file.urdf", Check, None, &["no_such_file.urdf: cannot read the URDF file"]),
    case(URDF_MOD, "urdf_not_utf8.urdf", Check, Some("urdf_not_utf8.urdf:4:11"), &["not UTF-8"]),
    case(URDF_MOD, "urdf_empty.urdf", Check, Some("urdf_empty.urdf:1:1"), &["the file is empty", "<robot>"]),
    case(URDF_MOD, "urdf_not_xml.urdf", Check, Some("urdf_not_xml.urdf:4:1"), &["not well-formed XML", "'link'"]),
    case(URDF_MOD, "urdf_undeclared_tribo.urdf", Check, Some("urdf_undeclared_tribo.urdf:4:4"), &["not well-formed XML", "'tribo'", "declare xmlns:tribo=\"urn:tribo:urdf:1\""]),
    case(URDF_MOD, "urdf_not_robot.urdf", Check, Some("urdf_not_robot.urdf:2:1"), &["expected a URDF <robot> element, found <model>"]),
    case(URDF_MOD, "urdf_dtd_entity.urdf", Check, Some("urdf_dtd_entity.urdf:5:1"), &["urdf-rs cannot read this URDF", "invalid entity"]),
    case(URDF_MOD, "urdf_foreign_namespace_link.urdf", Check, Some("urdf_foreign_namespace_link.urdf:2:1"), &["urdf-rs read 2 links", "1 <link>"]),
    // ---- src/urdf/source.rs
    case(SOURCE, "urdf_missing_attribute.urdf", Check, Some("urdf_missing_attribute.urdf:4:3"), &["<link> needs a name=\"...\" attribute"]),
    case(SOURCE, "urdf_count_of_numbers.urdf", Check, Some("urdf_count_of_numbers.urdf:10:13"), &["xyz=\"0.1 0\"", "expected 3 numbers, found 2"]),
    case(SOURCE, "urdf_one_number_expected.urdf", Check, Some("urdf_one_number_expected.urdf:5:21"), &["value=\"1 2\"", "expected one number, found 2"]),
    case(SOURCE, "urdf_not_a_number.urdf", Check, Some("urdf_not_a_number.urdf:10:13"), &["'zero' is not a number"]),
    case(SOURCE, "urdf_not_finite.urdf", Check, Some("urdf_not_finite.urdf:5:21"), &["'inf' is not a finite number"]),
    // ---- src/urdf/check.rs
    case(CHECK, "urdf_malformed_element_name.urdf", Check, Some("urdf_malformed_element_name.urdf:11:5"), &["malformed element name ':axis'"]),
    case(CHECK, "urdf_malformed_closing_tag.urdf", Check, Some("urdf_malformed_closing_tag.urdf:8:5"), &["<visual> (opened at line 6, column 5) is closed by a malformed tag '</:visual>'"]),
    case(CHECK, "urdf_malformed_attribute_name.urdf", Check, Some("urdf_malformed_attribute_name.urdf:11:11"), &["malformed attribute name ':xyz'"]),
    case(CHECK, "urdf_too_deep.urdf", Check, Some("urdf_too_deep.urdf:5:598"), &["nested more than 200 levels"]),
    case(CHECK, "urdf_unexpected_text.urdf", Check, Some("urdf_unexpected_text.urdf:11:23"), &["unexpected text 'up' in <axis>"]),
    case(CHECK, "urdf_negative_size.urdf", Check, Some("urdf_negative_size.urdf:7:22"), &["<box> size must not be negative"]),
    case(CHECK, "urdf_child_twice.urdf", Check, Some("urdf_child_twice.urdf:12:5"), &["<joint> may hold only one <axis>"]),
    case(CHECK, "urdf_child_missing.urdf", Check, Some("urdf_child_missing.urdf:7:3"), &["<joint> needs a <parent> element"]),
    case(CHECK, "urdf_inertial_without_mass.urdf", Check, Some("urdf_inertial_without_mass.urdf:5:5"), &["<inertial> needs a <mass> element"]),
    case(CHECK, "urdf_empty_name.urdf", Check, Some("urdf_empty_name.urdf:4:9"), &["<link> has an empty name"]),
    case(CHECK, "urdf_limit_without_velocity.urdf", Check, Some("urdf_limit_without_velocity.urdf:12:5"), &["<limit> needs a velocity=", "URDF 1.2"]),
    case(CHECK, "urdf_geometry_without_shape.urdf", Check, Some("urdf_geometry_without_shape.urdf:7:7"), &["<geometry> holds no shape"]),
    case(CHECK, "urdf_unknown_geometry.urdf", Check, Some("urdf_unknown_geometry.urdf:7:17"), &["unknown geometry <cone>"]),
    case(CHECK, "urdf_two_shapes.urdf", Check, Some("urdf_two_shapes.urdf:7:36"), &["<geometry> may hold only one shape"]),
    case(CHECK, "urdf_quat_old_version.urdf", Check, Some("urdf_quat_old_version.urdf:10:27"), &["quat_xyzw needs <robot version=\"1.1\">"]),
    case(CHECK, "urdf_quat_and_rpy.urdf", Check, Some("urdf_quat_and_rpy.urdf:10:39"), &["either rpy or quat_xyzw, not both"]),
    case(CHECK, "urdf_quat_zero.urdf", Check, Some("urdf_quat_zero.urdf:10:27"), &["quat_xyzw=\"0 0 0 0\" is not a rotation"]),
    case(CHECK, "urdf_floating_joint.urdf", Check, Some("urdf_floating_joint.urdf:7:23"), &["joint type 'floating' is not supported", "fixed to the world"]),
    case(CHECK, "urdf_unknown_joint_type.urdf", Check, Some("urdf_unknown_joint_type.urdf:7:23"), &["unknown joint type 'hinge'"]),
    // ---- src/urdf/tags.rs
    case(TAGS, "urdf_tribo_attribute.urdf", Check, Some("urdf_tribo_attribute.urdf:3:21"), &["unknown attribute 'mu'", "no attributes on other elements"]),
    case(TAGS, "urdf_tribo_wrong_namespace.urdf", Check, Some("urdf_tribo_wrong_namespace.urdf:4:3"), &["namespace 'urn:tribo:urdf:2'", "xmlns:tribo=\"urn:tribo:urdf:1\""]),
    case(TAGS, "urdf_unknown_tribo_element.urdf", Check, Some("urdf_unknown_tribo_element.urdf:13:5"), &["unknown tribo element 'lubricant'"]),
    case(TAGS, "urdf_loop_joint_misplaced.urdf", Check, Some("urdf_loop_joint_misplaced.urdf:6:5"), &["<tribo:loop_joint> must be a direct child of <robot>"]),
    case(TAGS, "urdf_friction_misplaced.urdf", Check, Some("urdf_friction_misplaced.urdf:6:5"), &["<tribo:friction> belongs inside a <joint> or a <tribo:loop_joint>"]),
    case(TAGS, "urdf_child_origin_misplaced.urdf", Check, Some("urdf_child_origin_misplaced.urdf:13:5"), &["<tribo:child_origin> belongs inside a <tribo:loop_joint>"]),
    case(TAGS, "urdf_tag_with_elements.urdf", Check, Some("urdf_tag_with_elements.urdf:14:7"), &["<tribo:friction> takes attributes only"]),
    case(TAGS, "urdf_friction_twice.urdf", Check, Some("urdf_friction_twice.urdf:14:5"), &["<tribo:friction> appears twice in one joint"]),
    case(TAGS, "urdf_friction_on_fixed.urdf", Check, Some("urdf_friction_on_fixed.urdf:12:5"), &["on fixed joint 'hinge'", "does not move"]),
    case(TAGS, "urdf_unknown_friction_attribute.urdf", Check, Some("urdf_unknown_friction_attribute.urdf:13:48"), &["unknown attribute 'grease' of <tribo:friction>", "pin_radius"]),
    case(TAGS, "urdf_friction_attribute_wrong_joint.urdf", Check, Some("urdf_friction_attribute_wrong_joint.urdf:13:30"), &["pin_radius applies to revolute and continuous joints only", "prismatic joint 'hinge'"]),
    case(TAGS, "urdf_pin_radius_zero.urdf", Check, Some("urdf_pin_radius_zero.urdf:13:30"), &["pin_radius must be positive, got 0"]),
    case(TAGS, "urdf_negative_mu.urdf", Check, Some("urdf_negative_mu.urdf:13:21"), &["mu must not be negative, got -0.3"]),
    case(TAGS, "urdf_friction_without_mu.urdf", Check, Some("urdf_friction_without_mu.urdf:13:5"), &["<tribo:friction> needs mu="]),
    case(TAGS, "urdf_unknown_friction_model.urdf", Check, Some("urdf_unknown_friction_model.urdf:13:48"), &["unknown friction model 'stribeck'"]),
    case(TAGS, "urdf_loop_unknown_attribute.urdf", Check, Some("urdf_loop_unknown_attribute.urdf:14:50"), &["unknown attribute 'damping' of <tribo:loop_joint>", "name and type"]),
    case(TAGS, "urdf_loop_empty_name.urdf", Check, Some("urdf_loop_empty_name.urdf:14:21"), &["<tribo:loop_joint> has an empty name"]),
    case(TAGS, "urdf_loop_without_type.urdf", Check, Some("urdf_loop_without_type.urdf:14:3"), &["<tribo:loop_joint> needs a type=\"...\" attribute"]),
    case(TAGS, "urdf_loop_mimic.urdf", Check, Some("urdf_loop_mimic.urdf:18:5"), &["<mimic> is not supported in a loop joint"]),
    case(TAGS, "urdf_loop_unexpected_child.urdf", Check, Some("urdf_loop_unexpected_child.urdf:18:5"), &["unexpected <calibration> in <tribo:loop_joint>"]),
    case(TAGS, "urdf_loop_without_child.urdf", Check, Some("urdf_loop_without_child.urdf:14:3"), &["<tribo:loop_joint> needs a <child> element"]),
    // ---- src/urdf/build.rs
    case(BUILD, "urdf_zero_mass.urdf", Check, Some("urdf_zero_mass.urdf:5:21"), &["mass must be positive, got 0", "omit <inertial>"]),
    case(BUILD, "urdf_inertia_not_psd.urdf", Check, Some("urdf_inertia_not_psd.urdf:5:32"), &["inertia is not physical", "not positive semi-definite"]),
    case(BUILD, "urdf_inertia_triangle.urdf", Check, Some("urdf_inertia_triangle.urdf:5:32"), &["inertia is not physical", "triangle inequality"]),
    case(BUILD, "urdf_unknown_parent_link.urdf", Check, Some("urdf_unknown_parent_link.urdf:8:13"), &["joint 'hinge': unknown parent link 'bsae'"]),
    case(BUILD, "urdf_unknown_child_link.urdf", Check, Some("urdf_unknown_child_link.urdf:9:12"), &["joint 'hinge': unknown child link 'hand'"]),
    case(BUILD, "urdf_joint_to_itself.urdf", Check, Some("urdf_joint_to_itself.urdf:9:5"), &["joint 'hinge' connects link 'base' to itself"]),
    case(BUILD, "urdf_zero_axis.urdf", Check, Some("urdf_zero_axis.urdf:11:11"), &["revolute joint 'hinge' has a zero axis"]),
    case(BUILD, "urdf_negative_damping.urdf", Check, Some("urdf_negative_damping.urdf:13:15"), &["<dynamics> damping must not be negative, got -0.1"]),
    // ---- src/urdf/topology.rs
    case(TOPOLOGY, "urdf_duplicate_link.urdf", Check, Some("urdf_duplicate_link.urdf:7:9"), &["duplicate link name 'arm'", "line 4"]),
    case(TOPOLOGY, "urdf_duplicate_joint.urdf", Check, Some("urdf_duplicate_joint.urdf:17:10"), &["duplicate joint name 'hinge'", "line 10"]),
    case(TOPOLOGY, "urdf_no_link.urdf", Check, Some("urdf_no_link.urdf:2:1"), &["the robot has no <link>"]),
    case(TOPOLOGY, "urdf_two_parents.urdf", Check, Some("urdf_two_parents.urdf:19:5"), &["link 'arm' has two parents", "joint 'elbow' here and joint 'shoulder' (line 10)", "<tribo:loop_joint>"]),
    case(TOPOLOGY, "urdf_disconnected_link.urdf", Check, Some("urdf_disconnected_link.urdf:7:3"), &["link 'stray' is not connected to the root link 'base'"]),
    case(TOPOLOGY, "urdf_cycle.urdf", Check, Some("urdf_cycle.urdf:26:3"), &["tree joints form a cycle base -> arm -> hand -> base", "joint 'wrist' closes it"]),
    case(TOPOLOGY, "urdf_mimic_unknown.urdf", Check, Some("urdf_mimic_unknown.urdf:13:12"), &["joint 'hinge' mimics unknown joint 'elbow'"]),
    case(TOPOLOGY, "urdf_mimic_itself.urdf", Check, Some("urdf_mimic_itself.urdf:13:12"), &["joint 'hinge' mimics itself"]),
    case(TOPOLOGY, "urdf_mimic_fixed.urdf", Check, Some("urdf_mimic_fixed.urdf:22:12"), &["mimic needs joints with one coordinate", "'weld' is fixed"]),
    // ---- src/urdf/geometry.rs
    case(GEOMETRY, "urdf_no_pin_radius.urdf", Check, Some("urdf_no_pin_radius.urdf:13:5"), &["revolute joint 'hinge' has <tribo:friction> without pin_radius", "no collision cylinder of link 'arm' or 'base'"]),
    case(GEOMETRY, "urdf_no_coaxial_cylinder.urdf", Check, Some("urdf_no_coaxial_cylinder.urdf:14:5"), &["without pin_radius", "the nearest, collision cylinder #1 of link arm, is 5.000e-2 m from the joint origin"]),
    case(GEOMETRY, "urdf_pin_radii_disagree.urdf", Check, Some("urdf_pin_radii_disagree.urdf:15:5"), &["both coaxial with the joint but disagree on the pin radius", "(radius 0.01)", "(radius 0.02)"]),
    // ---- src/scenario/read.rs
    case(READ, "no_such_file.json", Scenario, None, &["cannot read the scenario file no_such_file.json"]),
    case(READ, "scenario_invalid_json.json", Scenario, Some("scenario_invalid_json.json:3:56"), &["invalid JSON: expected `,` or `}`"]),
    case(READ, "scenario_not_an_object.json", Scenario, Some("scenario_not_an_object.json:1:1"), &["the scenario must be an object, not an array"]),
    case(READ, "scenario_duplicate_key.json", Scenario, Some("scenario_duplicate_key.json:4:3"), &["duplicate key `gravity` in the scenario (first at line 3, column 3)"]),
    case(READ, "scenario_unknown_key.json", Scenario, Some("scenario_unknown_key.json:3:3"), &["unknown key `gravty` in the scenario (did you mean `gravity`?)", "the accepted keys are"]),
    case(READ, "scenario_unknown_key_no_hint.json", Scenario, Some("scenario_unknown_key_no_hint.json:4:3"), &["unknown key `colour` in the scenario; the accepted keys are"]),
    case(READ, "scenario_loads_not_array.json", Scenario, Some("scenario_loads_not_array.json:5:12"), &["`loads` must be an array, not an object"]),
    case(READ, "scenario_joint_not_string.json", Scenario, Some("scenario_joint_not_string.json:4:22"), &["`drive.joint` must be a string, not a number"]),
    case(READ, "scenario_periodic_not_bool.json", Scenario, Some("scenario_periodic_not_bool.json:6:123"), &["`loads[0].magnitude.periodic` must be true or false, not a string"]),
    case(READ, "scenario_scale_not_number.json", Scenario, Some("scenario_scale_not_number.json:6:120"), &["`loads[0].magnitude.scale` must be a number, not a string"]),
    case(READ, "scenario_vector_item_not_number.json", Scenario, Some("scenario_vector_item_not_number.json:6:40"), &["`loads[0].force[1]` must be a number, not a string"]),
    case(READ, "scenario_negative_stiffness.json", Scenario, Some("scenario_negative_stiffness.json:6:76"), &["`loads[0].spring.stiffness` must be ≥ 0 (N/m), not -5"]),
    case(READ, "scenario_quantity_wrong_type.json", Scenario, Some("scenario_quantity_wrong_type.json:4:46"), &["`drive.speed` must be a number (SI) or a string with a unit", "not a boolean"]),
    case(READ, "scenario_wrong_dimension.json", Scenario, Some("scenario_wrong_dimension.json:4:46"), &["`drive.speed` must be an angular or linear speed, but \"5deg\" is an angle"]),
    case(READ, "scenario_overflow_to_infinity.json", Scenario, Some("scenario_overflow_to_infinity.json:4:65"), &["`drive.step` is not finite: \"1.7e308rev\""]),
    case(READ, "scenario_gravity_two_numbers.json", Scenario, Some("scenario_gravity_two_numbers.json:3:14"), &["`gravity` must be an array of 3 numbers [x, y, z], not an array of 2"]),
    case(READ, "scenario_empty_name.json", Scenario, Some("scenario_empty_name.json:4:22"), &["`drive.joint` must not be empty"]),
    case(READ, "scenario_steps_not_positive.json", Scenario, Some("scenario_steps_not_positive.json:4:82"), &["`drive.steps` must be a positive integer, not 0"]),
    case(READ, "scenario_steps_too_many.json", Scenario, Some("scenario_steps_too_many.json:4:82"), &["`drive.steps` is more than the 10000000 samples tribo analyses in one run"]),
    case(READ, "scenario_csv_empty_name.json", Scenario, Some("scenario_csv_empty_name.json:2:25"), &["`trajectory.csv` must name a file"]),
    case(READ, "scenario_csv_missing_file.json", Scenario, Some("scenario_csv_missing_file.json:2:25"), &["`trajectory.csv` names the trajectory file no_such_file.csv, which cannot be read"]),
    case(READ, "scenario_drive_needs_key.json", Scenario, Some("scenario_drive_needs_key.json:4:12"), &["`drive` needs `step`"]),
    case(READ, "scenario_wrong_schema.json", Scenario, Some("scenario_wrong_schema.json:2:13"), &["`schema` is \"tribo.scenario/2\", but this version of tribo reads \"tribo.scenario/1\""]),
    case(READ, "scenario_drive_and_trajectory.json", Scenario, Some("scenario_drive_and_trajectory.json:5:3"), &["`drive` and `trajectory` exclude each other"]),
    case(READ, "scenario_no_drive.json", Scenario, Some("scenario_no_drive.json:1:1"), &["the scenario needs a `drive`", "or a `trajectory`"]),
    case(READ, "scenario_speed_zero.json", Scenario, Some("scenario_speed_zero.json:4:46"), &["`drive.speed` must not be zero"]),
    case(READ, "scenario_step_zero.json", Scenario, Some("scenario_step_zero.json:4:65"), &["`drive.step` must not be zero"]),
    case(READ, "scenario_step_sign.json", Scenario, Some("scenario_step_sign.json:4:66"), &["`drive.step` (\"5deg\") must have the same sign as `drive.speed` (\"-2000rpm\")"]),
    case(READ, "scenario_start_mixes_dimensions.json", Scenario, Some("scenario_start_mixes_dimensions.json:4:66"), &["`drive.start` is a length but `drive.speed` is an angular speed"]),
    case(READ, "scenario_trajectory_first_column.json", Scenario, Some("traj_first_column.csv:1:1"), &["the first column of a trajectory must be `time` (s), not `t`"]),
    case(READ, "scenario_trajectory_no_joint.json", Scenario, Some("traj_no_joint.csv:1:1"), &["a trajectory needs a column of positions for at least one joint"]),
    case(READ, "scenario_trajectory_orphan_rate.json", Scenario, Some("traj_orphan_rate.csv:1:18"), &["column `slider.vel` has no position column `slider`"]),
    case(READ, "scenario_trajectory_no_rows.json", Scenario, Some("traj_no_rows.csv:1:1"), &["the trajectory has no samples, only a header"]),
    case(READ, "scenario_trajectory_time_order.json", Scenario, Some("traj_time_order.csv:4:1"), &["time 0.1 is not after the previous sample's time 0.1 (line 3)"]),
    case(READ, "scenario_trajectory_one_sample.json", Scenario, Some("traj_one_sample.csv:1:6"), &["joint `crank_joint` has no `crank_joint.acc` column", "at least two samples"]),
    case(READ, "scenario_spring_with_other_keys.json", Scenario, Some("scenario_spring_with_other_keys.json:6:100"), &["a spring load has only the key `spring`; `link` does not belong beside it"]),
    case(READ, "scenario_direction_with_force.json", Scenario, Some("scenario_direction_with_force.json:6:47"), &["`direction` goes with a tabulated `magnitude`"]),
    case(READ, "scenario_direction_zero.json", Scenario, Some("scenario_direction_zero.json:6:37"), &["`loads[0].direction` must be a non-zero vector"]),
    case(READ, "scenario_force_and_magnitude.json", Scenario, Some("scenario_force_and_magnitude.json:6:47"), &["`force` and `magnitude` exclude each other"]),
    case(READ, "scenario_load_without_force.json", Scenario, Some("scenario_load_without_force.json:6:5"), &["`loads[0]` needs `force`", "`magnitude` with `direction`", "`spring`"]),
    case(READ, "scenario_against_unknown.json", Scenario, Some("scenario_against_unknown.json:6:94"), &["`loads[0].magnitude.against` must be \"angle\" or \"time\", not \"distance\""]),
    case(READ, "scenario_column_with_points.json", Scenario, Some("scenario_column_with_points.json:6:103"), &["`column` names a column of a `csv` table; inline `points` have none"]),
    case(READ, "scenario_csv_and_points.json", Scenario, Some("scenario_csv_and_points.json:6:86"), &["`csv` and `points` exclude each other"]),
    case(READ, "scenario_table_without_data.json", Scenario, Some("scenario_table_without_data.json:6:62"), &["`loads[0].magnitude` needs `csv` (a file) or `points`"]),
    case(READ, "scenario_table_too_long.json", Scenario, Some("scenario_table_too_long.json:6:73"), &["spans 7.000000 rad, more than one revolution", "set `periodic` to false"]),
    case(READ, "scenario_periodic_one_point.json", Scenario, Some("scenario_periodic_one_point.json:6:73"), &["needs at least two points to be periodic"]),
    case(READ, "scenario_table_unit.json", Scenario, Some("scenario_table_unit.json:6:118"), &["`loads[0].magnitude.unit` must be one of s or ms, not \"deg\""]),
    case(READ, "scenario_table_one_column.json", Scenario, Some("table_one_column.csv:1:1"), &["a load table needs two columns"]),
    case(READ, "scenario_column_is_abscissa.json", Scenario, Some("scenario_column_is_abscissa.json:6:116"), &["names `angle`, the abscissa", "name the magnitude column"]),
    case(READ, "scenario_column_unknown.json", Scenario, Some("scenario_column_unknown.json:6:116"), &["names `pressure`, but table_ok.csv has the columns angle, p"]),
    case(READ, "scenario_table_no_rows.json", Scenario, Some("table_no_rows.csv:1:1"), &["the table has no rows, only a header"]),
    case(READ, "scenario_table_order.json", Scenario, Some("table_order.csv:4:1"), &["1 is not greater than the previous abscissa 2 (line 3)"]),
    case(READ, "scenario_table_scale_overflow.json", Scenario, Some("table_ok.csv:3:3"), &["times `scale` is not finite"]),
    case(READ, "scenario_points_scale_overflow.json", Scenario, Some("scenario_points_scale_overflow.json:6:78"), &["`loads[0].magnitude.points[0][1]` times `scale` is not finite"]),
    case(READ, "scenario_points_empty.json", Scenario, Some("scenario_points_empty.json:6:73"), &["`loads[0].magnitude.points` must not be empty"]),
    case(READ, "scenario_points_not_pair.json", Scenario, Some("scenario_points_not_pair.json:6:82"), &["`loads[0].magnitude.points[1]` must be a pair [x, y] of numbers"]),
    case(READ, "scenario_points_order.json", Scenario, Some("scenario_points_order.json:6:82"), &["has x = 0, not greater than the previous point's"]),
    case(READ, "scenario_rest_length_negative.json", Scenario, Some("scenario_rest_length_negative.json:6:94"), &["`loads[0].spring.rest_length` must be ≥ 0, not \"-1cm\""]),
    // ---- src/units.rs, through the scenario reader
    case(UNITS, "scenario_not_a_quantity.json", Scenario, Some("scenario_not_a_quantity.json:4:46"), &["`drive.speed`: `fast` is not a number with a unit"]),
    case(UNITS, "scenario_quantity_not_finite.json", Scenario, Some("scenario_quantity_not_finite.json:4:46"), &["`drive.speed`: `1e999rpm` is not finite"]),
    case(UNITS, "scenario_unknown_unit.json", Scenario, Some("scenario_unknown_unit.json:4:46"), &["`drive.speed`: unknown unit `rpx` in `2000rpx`", "rpm"]),
    // ---- src/scenario/read/csv.rs
    case(CSV, "scenario_csv_row_too_long.json", Scenario, Some("csv_row_too_long.csv:3:9"), &["this row has 3 cells, more than the 2 columns of the header"]),
    case(CSV, "scenario_csv_row_too_short.json", Scenario, Some("csv_row_too_short.csv:3:4"), &["this row has 1 cell, fewer than the 2 columns of the header"]),
    case(CSV, "scenario_csv_empty_file.json", Scenario, Some("csv_empty_file.csv:1:1"), &["the file is empty: it needs a header line"]),
    case(CSV, "scenario_csv_unnamed_column.json", Scenario, Some("csv_unnamed_column.csv:1:6"), &["column 2 of the header has no name"]),
    case(CSV, "scenario_csv_repeated_column.json", Scenario, Some("csv_repeated_column.csv:1:18"), &["column `crank_joint` appears twice in the header (also at column 6)"]),
    case(CSV, "scenario_csv_empty_cell.json", Scenario, Some("csv_empty_cell.csv:3:5"), &["empty cell in column `crank_joint`"]),
    case(CSV, "scenario_csv_not_finite.json", Scenario, Some("csv_not_finite.csv:3:5"), &["`inf` in column `crank_joint` is not a finite number"]),
    case(CSV, "scenario_csv_not_a_number.json", Scenario, Some("csv_not_a_number.csv:3:5"), &["`ten` in column `crank_joint` is not a number"]),
    // ---- src/scene
    case(SCENE, "spatial_arm.json", With("spatial_arm.urdf", &["--model", "planar"]), Some("spatial_arm.urdf:13:3"), &["--model planar: the mechanism is not planar", "`elbow`", "use --model spatial or auto"]),
    case(DRIVE, "scenario_unknown_joint.json", Scenario, Some("scenario_unknown_joint.json:4:22"), &["unknown joint `crank`", "crank_joint, crank_pin, slider, piston_pin"]),
    case(DRIVE, "two_dof_fixed_drive.json", With("two_dof.urdf", &[]), Some("two_dof_fixed_drive.json:3:22"), &["joint `flange` is fixed and cannot be driven"]),
    case(DRIVE, "scenario_drive_dimension.json", Scenario, Some("scenario_drive_dimension.json:4:41"), &["the drive's speed for prismatic joint `slider` must be a linear speed"]),
    case(DRIVE, "scenario_drive_step_dimension.json", Scenario, Some("scenario_drive_step_dimension.json:4:70"), &["the drive's step for prismatic joint `slider` must be a length"]),
    case(DRIVE, "", Flags(&["--drive", "slider=2000rpm"]), None, &["the drive's speed for prismatic joint `slider` must be a linear speed", "set it with --drive JOINT=SPEED"]),
    case(DRIVE, "", Flags(&["--drive", "slider=0.5m/s"]), None, &["the drive's step for prismatic joint `slider` must be a length", "set it with --step (e.g. --step 1mm)", "5deg, which is for revolute joints"]),
    case(DRIVE, "", Flags(&["--scenario", "@scenario", "--start", "5cm"]), None, &["the drive's start for continuous joint `crank_joint` must be an angle", "set it with --start"]),
    case(LOADS, "scenario_unknown_link.json", Scenario, Some("scenario_unknown_link.json:6:14"), &["unknown link `pistn`", "ground, crank, rod, piston)"]),
    case(LOADS, "scenario_unknown_spring_link.json", Scenario, Some("scenario_unknown_spring_link.json:6:31"), &["unknown link `wrld`", "or `world`"]),
    // Regression (angle_table_unit_must_fit_the_drive): an `angle` table's abscissa is the drive's
    // position; its unit was never checked against the driven joint, so a slider's table in deg,
    // or without a unit (rad, periodic over 2π "m"), and a crank's in mm, were silently misread.
    case(LOADS, "scenario_angle_table_slider_default_unit.json", Scenario, Some("scenario_angle_table_slider_default_unit.json:6:108"), &["`loads[0].magnitude` is an `angle` table against the prismatic drive `slider`", "needs a length `unit` (m, cm or mm)"]),
    case(LOADS, "scenario_angle_table_slider_deg.json", Scenario, Some("scenario_angle_table_slider_deg.json:6:124"), &["`loads[0].magnitude.unit` is an angle, but the drive `slider` is prismatic"]),
    case(LOADS, "scenario_angle_table_crank_mm.json", Scenario, Some("scenario_angle_table_crank_mm.json:6:121"), &["`loads[0].magnitude.unit` is a length, but the drive `crank_joint` is continuous"]),
    case(DOF, "two_dof_under_driven.json", With("two_dof.urdf", &[]), Some("two_dof_under_driven.json:3:12"), &["the mechanism has 2 degrees of freedom but the scenario drives 1 (shoulder)"]),
    case(DOF, "scenario_over_driven.json", Scenario, Some("traj_over_driven.csv:1:6"), &["the scenario drives 2 joints (crank_joint, slider): it is over-driven"]),
    case(MESH, "mesh_missing.json", With("mesh_missing.urdf", &[]), Some("mesh_missing.urdf:15:5"), &["prismatic joint 'guide'", "cannot be read", "add reaction_arm="]),
    // ---- src/cli/scenario.rs (flags: no file, no position)
    case(CLI, "", Flags(&["--drive", "crank_joint=fast"]), None, &["--drive: `fast` is not a number with a unit"]),
    case(CLI, "", Flags(&["--drive", "crank_joint"]), None, &["--drive `crank_joint`: expected JOINT=SPEED"]),
    case(CLI, "", Flags(&["--drive", "crank_joint=0rpm"]), None, &["--drive: the speed must not be zero"]),
    case(CLI, "", Flags(&[]), None, &["nothing drives the mechanism", "--scenario FILE or --drive JOINT=SPEED"]),
    case(CLI, "traj_ok.json", Flags(&["--scenario", "FILE", "--steps", "3"]), None, &["--start, --step and --steps apply to a constant-speed drive, not to a trajectory"]),
    case(CLI, "", Flags(&["--scenario", "@scenario", "--steps", "0"]), None, &["--steps must be between 1 and 10000000"]),
    case(CLI, "", Flags(&["--scenario", "@scenario", "--step", "-5deg"]), None, &["--step must be non-zero and have the sign of the drive speed"]),
    case(CLI, "", Flags(&["--scenario", "@scenario", "--gravity", "0,a,0"]), None, &["--gravity `0,a,0`: expected three numbers X,Y,Z"]),
    case(CLI, "", Flags(&["--scenario", "@scenario", "--gravity", "0,1"]), None, &["--gravity `0,1`: expected three numbers X,Y,Z in m/s², not 2"]),
    case(CLI, "", Flags(&["--scenario", "@scenario", "--gravity", "0,inf,0"]), None, &["--gravity `0,inf,0`: the components must be finite numbers"]),
];

fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn corpus() -> PathBuf {
    manifest_dir().join("tests/fixtures/bad_input")
}

fn robot(name: &str) -> String {
    manifest_dir()
        .join("robots")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// The command line of a case.
fn args(c: &Case) -> Vec<String> {
    let s = |x: &str| x.to_string();
    let analyse = |urdf: String| vec![s("analyse"), urdf];
    let mut a = match c.run {
        Check => vec![s("check"), s(c.file)],
        Scenario => {
            let mut a = analyse(robot("slider_crank.urdf"));
            a.extend([s("--scenario"), s(c.file)]);
            a
        }
        With(urdf, extra) => {
            let mut a = analyse(s(urdf));
            a.extend([s("--scenario"), s(c.file)]);
            a.extend(extra.iter().map(|x| s(x)));
            a
        }
        Flags(flags) => {
            let mut a = analyse(robot("slider_crank.urdf"));
            a.extend(flags.iter().map(|&x| match x {
                "@scenario" => robot("slider_crank.json"),
                "FILE" => s(c.file),
                x => s(x),
            }));
            a
        }
    };
    if !matches!(c.run, Check) {
        a.extend([s("--format"), s("json")]);
    }
    a
}

/// Runs one case; the reasons it fails, if any.
fn check(c: &Case) -> Option<String> {
    let args = args(c);
    let out = Command::cargo_bin("tribo")
        .expect("the tribo binary is built")
        .current_dir(corpus())
        .args(&args)
        .output()
        .expect("tribo runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let first = stderr.lines().next().unwrap_or_default();
    let mut why = Vec::new();
    match out.status.code() {
        Some(code) if code == c.code => {}
        code => why.push(format!("exit code {code:?}, expected {}", c.code)),
    }
    if stderr.contains("panicked") {
        why.push("it panicked".to_string());
    }
    let prefix = match c.at {
        Some(at) => format!("{at}: "),
        None => "error: ".to_string(),
    };
    if !first.starts_with(&prefix) {
        why.push(format!("the message does not start with `{prefix}`"));
    }
    for w in c.words {
        if !first.contains(w) {
            why.push(format!("the message does not hold `{w}`"));
        }
    }
    if !out.stdout.is_empty() {
        why.push("a failed run printed on stdout".to_string());
    }
    (!why.is_empty()).then(|| {
        format!(
            "{} ({}), `tribo {}`: {}\n    stderr: {first}",
            c.file,
            c.source,
            args.join(" ")
                .replace(&manifest_dir().to_string_lossy().into_owned(), "."),
            why.join("; ")
        )
    })
}

#[test]
fn every_message_of_the_readers() {
    // Two at a time: each case is a process.
    let failures: Vec<String> = std::thread::scope(|s| {
        let halves: Vec<_> = CASES
            .chunks(CASES.len().div_ceil(2))
            .map(|chunk| s.spawn(move || chunk.iter().filter_map(check).collect::<Vec<_>>()))
            .collect();
        halves
            .into_iter()
            .flat_map(|h| h.join().expect("no panic in the runner"))
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} of {} cases fail:\n  {}",
        failures.len(),
        CASES.len(),
        failures.join("\n  ")
    );
}

/// Every message has exactly one case: no two cases share a file and a command line.
#[test]
fn cases_are_distinct() {
    let mut seen = std::collections::HashSet::new();
    for c in CASES {
        let key = args(c).join(" ");
        assert!(seen.insert(key.clone()), "two cases run `{key}`");
    }
}

/// Every fixture of the corpus is used: a case's file or URDF, or a CSV file a scenario of the
/// corpus names.
#[test]
fn every_fixture_is_used() {
    let mut used: Vec<&str> = Vec::new();
    for c in CASES {
        used.push(c.file);
        if let With(urdf, _) = c.run {
            used.push(urdf);
        }
    }
    let scenarios: String = std::fs::read_dir(corpus())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    let mut unused = Vec::new();
    for e in std::fs::read_dir(corpus()).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        let csv_named = name.ends_with(".csv") && scenarios.contains(&format!("\"{name}\""));
        if !used.contains(&name.as_str()) && !csv_named {
            unused.push(name);
        }
    }
    unused.sort();
    assert!(unused.is_empty(), "fixtures no case uses: {unused:?}");
    for c in CASES {
        let missing_on_purpose = c.file.is_empty() || c.file.starts_with("no_such_file");
        assert!(
            missing_on_purpose || Path::new(&corpus().join(c.file)).exists(),
            "{}: no such fixture",
            c.file
        );
    }
}
