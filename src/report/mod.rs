//! The report (contract §4) and its renderings: JSON, CSV, a terminal table.

pub mod compare;
mod csv;
pub mod metrics;
pub mod plot;
pub mod schema;
mod table;
pub(crate) use table::aligned_rows;

pub use self::csv::write_csv;
pub use table::write_table;

use crate::scene::Warning;
use schemars::JsonSchema;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

/// The schema tag of the report.
pub const SCHEMA: &str = "tribo.report/1";

/// Name → value pairs that serialize as a JSON object in their order (URDF order for joints).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Ordered<T>(pub Vec<(String, T)>);

impl<T> FromIterator<(String, T)> for Ordered<T> {
    fn from_iter<I: IntoIterator<Item = (String, T)>>(iter: I) -> Self {
        Ordered(iter.into_iter().collect())
    }
}

impl<T: Serialize> Serialize for Ordered<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Ordered<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Entries<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for Entries<T> {
            type Value = Ordered<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of named values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Ordered<T>, A::Error> {
                let mut out = Vec::with_capacity(map.size_hint().unwrap_or(0));
                while let Some(entry) = map.next_entry::<String, T>()? {
                    out.push(entry);
                }
                Ok(Ordered(out))
            }
        }
        // The file's order is kept (URDF order in reports that tribo wrote).
        d.deserialize_map(Entries(std::marker::PhantomData))
    }
}

impl<T: JsonSchema> JsonSchema for Ordered<T> {
    fn inline_schema() -> bool {
        true
    }

    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("Ordered_{}", T::schema_name()).into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "type": "object",
            "description": "Values by URDF name (joints in URDF order).",
            "additionalProperties": generator.subschema_for::<T>(),
        })
    }
}

impl<T> Ordered<T> {
    /// The value named `name`, if any.
    pub fn get(&self, name: &str) -> Option<&T> {
        self.0.iter().find(|(k, _)| k == name).map(|(_, v)| v)
    }
}

/// The report of one analysis (contract §4; `to_json` adds the `schema` tag).
///
/// Made by [`Analysis::run`](crate::analysis::Analysis::run) (see the
/// [crate example](crate#example)); [`Report::to_json`] gives the contract's document,
/// [`write_csv`] and [`write_table`] the other formats. A report read back with serde_json (a
/// baseline for [`compare`]) keeps the joints' order.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
pub struct Report {
    /// `"planar"` or `"spatial"`: the constraint model used.
    pub model: String,
    /// The friction method: `"newton"`, `"paper"` or `"fixed-point"`.
    pub method: String,
    /// One entry per sample solved, in trajectory order.
    pub steps: Vec<Step>,
    /// Totals and warnings.
    pub summary: Summary,
}

/// One sample of the trajectory.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
pub struct Step {
    /// The sample's index in the schedule, from 0.
    pub index: usize,
    /// s, from 0 at the first sample.
    pub time: f64,
    /// Position of each driven joint, rad or m.
    pub drive_positions: Ordered<f64>,
    /// Effort of each driver on its child about/along the axis, friction included, N·m or N.
    pub drive_efforts: Ordered<f64>,
    /// Extension: the drive efforts of the same motion without friction (the damping and constant
    /// friction of `<dynamics>` excluded too), for comparison.
    #[serde(default)]
    pub frictionless_drive_efforts: Ordered<f64>,
    /// Every joint, tree and loop, by URDF name, in URDF order (tree joints, then loop joints).
    pub joints: Ordered<JointResult>,
    /// Friction iterations of this sample (0 where none were needed).
    pub iterations: usize,
    /// Final relative residual of the dynamic equations.
    pub residual: f64,
    /// What the user should know about this sample, e.g. `near_singular_position`,
    /// `zero_relative_velocity:JOINT`.
    pub flags: Vec<String>,
    /// Extension (`--link-states`): each moving link's centre-of-mass motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub links: Option<Ordered<LinkState>>,
}

/// A joint's reaction and friction at one sample.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
pub struct JointResult {
    /// Reaction of the parent on the child at the joint frame's origin, world frame, N.
    pub force: [f64; 3],
    /// Reaction moment about that origin, world frame, N·m.
    pub moment: [f64; 3],
    /// Friction on the child about/along the axis (N·m or N).
    pub friction: f64,
    /// Child relative to parent about/along the axis (rad/s or m/s).
    pub relative_velocity: f64,
    /// Extension, only at a sample where the joint is at rest with load-dependent friction
    /// (flag `zero_relative_velocity`): the range [min, max] of friction Coulomb's law admits
    /// there, from the solutions with that friction fully on either side (`friction` is 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_range: Option<[f64; 2]>,
}

/// A moving link's centre-of-mass motion, world frame (extension `--link-states`).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
pub struct LinkState {
    /// Centre of mass, m.
    pub com: [f64; 3],
    /// Velocity of the centre of mass, m/s.
    pub velocity: [f64; 3],
    /// Acceleration of the centre of mass, m/s².
    pub acceleration: [f64; 3],
    /// Angular velocity, rad/s.
    pub angular_velocity: [f64; 3],
    /// Angular acceleration, rad/s².
    pub angular_acceleration: [f64; 3],
}

/// Totals of the analysis.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
pub struct Summary {
    /// Number of samples in `steps`.
    pub samples: usize,
    /// Sum of the steps' `iterations`.
    pub total_iterations: usize,
    /// Wall time spent solving, s, without reading input or writing output.
    pub solve_seconds: f64,
    /// Warnings about the whole analysis (redundant constraints, out-of-plane loads, skipped
    /// samples).
    #[serde(deserialize_with = "deserialize_warnings")]
    #[schemars(with = "Vec<WarningDoc>")]
    pub warnings: Vec<Warning>,
    /// Extension: `tree` when every sample took the fully driven tree's fast path (one backward
    /// pass, no friction iteration); absent, meaning `general`, otherwise.
    #[serde(default, skip_serializing_if = "Dynamics::is_general")]
    pub dynamics: Dynamics,
}

/// How the dynamics of an analysis were solved (report extension `summary.dynamics`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Dynamics {
    /// A fully driven tree: every sample by one backward pass over the tree, O(n) in the bodies,
    /// with zero friction iterations (friction at a driven joint changes only its drive effort).
    Tree,
    /// The friction solve of `method` on the whole system (loop joints, `<mimic>`, redundant
    /// constraints).
    #[default]
    General,
}

impl Dynamics {
    /// The general path (the field is then left out of the report).
    pub fn is_general(&self) -> bool {
        *self == Dynamics::General
    }

    /// `Tree` when every one of `samples` (at least one) took the tree's fast path.
    pub fn of(fast_samples: usize, samples: usize) -> Self {
        if samples > 0 && fast_samples >= samples {
            Dynamics::Tree
        } else {
            Dynamics::General
        }
    }
}

/// The JSON form of a [`Warning`], for the schema and for reading reports back.
#[derive(Deserialize, JsonSchema)]
#[schemars(rename = "Warning")]
struct WarningDoc {
    /// A stable code, e.g. `gravity_out_of_plane`.
    code: String,
    message: String,
}

fn deserialize_warnings<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Warning>, D::Error> {
    Ok(Vec::<WarningDoc>::deserialize(d)?
        .into_iter()
        .map(|w| Warning {
            code: w.code,
            message: w.message,
        })
        .collect())
}

/// Replaces every −0.0 in `v` by 0.0: the same number, but `-0.0` in a report reads like a sign
/// that means something (a frictionless effort of a joint at rest, −1 × 0).
fn positive_zeros(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Number(n) if n.as_f64() == Some(0.0) && n.is_f64() => {
            *v = serde_json::Value::from(0.0);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(positive_zeros),
        serde_json::Value::Object(map) => map.values_mut().for_each(positive_zeros),
        _ => {}
    }
}

impl Report {
    /// The contract's JSON document.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).expect("reports serialize");
        positive_zeros(&mut v);
        if let serde_json::Value::Object(map) = &mut v {
            let mut out = serde_json::Map::new();
            out.insert("schema".into(), SCHEMA.into());
            for (k, val) in std::mem::take(map) {
                out.insert(k, val);
            }
            return serde_json::Value::Object(out);
        }
        v
    }
}
