//! The report (contract §4) and its renderings: JSON, CSV, a terminal table.

mod csv;
mod table;

pub use self::csv::write_csv;
pub use table::write_table;

use crate::scene::Warning;
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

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

impl<T> Ordered<T> {
    pub fn get(&self, name: &str) -> Option<&T> {
        self.0.iter().find(|(k, _)| k == name).map(|(_, v)| v)
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub model: String,
    pub method: String,
    pub steps: Vec<Step>,
    pub summary: Summary,
}

#[derive(Debug, Clone, Serialize)]
pub struct Step {
    pub index: usize,
    /// s, from 0 at the first sample.
    pub time: f64,
    pub drive_positions: Ordered<f64>,
    pub drive_efforts: Ordered<f64>,
    /// Extension: the drive efforts of the same motion without friction (the damping and constant
    /// friction of `<dynamics>` excluded too), for comparison.
    pub frictionless_drive_efforts: Ordered<f64>,
    pub joints: Ordered<JointResult>,
    pub iterations: usize,
    pub residual: f64,
    pub flags: Vec<String>,
    /// Extension (`--link-states`): each moving link's centre-of-mass motion.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub links: Option<Ordered<LinkState>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct JointResult {
    /// Reaction of the parent on the child at the joint frame's origin, world frame, N.
    pub force: [f64; 3],
    /// Reaction moment about that origin, world frame, N·m.
    pub moment: [f64; 3],
    /// Friction on the child about/along the axis (N·m or N).
    pub friction: f64,
    /// Child relative to parent about/along the axis (rad/s or m/s).
    pub relative_velocity: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct LinkState {
    pub com: [f64; 3],
    pub velocity: [f64; 3],
    pub acceleration: [f64; 3],
    pub angular_velocity: [f64; 3],
    pub angular_acceleration: [f64; 3],
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub samples: usize,
    pub total_iterations: usize,
    pub solve_seconds: f64,
    pub warnings: Vec<Warning>,
}

impl Report {
    /// The contract's JSON document.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).expect("reports serialize");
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
