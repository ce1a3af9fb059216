//! JSON Schemas (draft 2020-12) of the report and of the scenario file, as `tribo schema` prints
//! them.
//!
//! The report's is generated from the report types (schemars), with the `schema` tag that
//! [`Report::to_json`](super::Report::to_json) adds. The scenario's is written by hand after the
//! reader (`src/scenario/read.rs`), whose values are more flexible than a Rust type: numbers or
//! strings with units, keys that exclude each other. It checks the structure, the key names and
//! the units; what needs the mechanism (joint and link names, whether a unit fits the joint) or
//! other files (the CSV tables) is left to the reader.
//!
//! ```
//! let schema = tribo::report::schema::report_schema();
//! assert_eq!(schema["properties"]["schema"]["const"], "tribo.report/1");
//! let scenario = tribo::report::schema::scenario_schema();
//! assert_eq!(scenario["properties"]["schema"]["const"], "tribo.scenario/1");
//! ```

use super::{Report, SCHEMA};
use serde_json::{json, Value};

/// The hand-written schema of the scenario file (contract §2 and the README's details).
const SCENARIO_SCHEMA: &str = include_str!("scenario.schema.json");

/// The JSON Schema of `tribo analyse --format json` (contract §4 with the extensions).
pub fn report_schema() -> Value {
    let schema = schemars::generate::SchemaSettings::draft2020_12()
        .into_generator()
        .into_root_schema_for::<Report>();
    let mut v = schema.to_value();
    if let Some(obj) = v.as_object_mut() {
        obj.insert("$id".into(), json!("urn:tribo:schema:report:1"));
        obj.insert("title".into(), json!("tribo report (tribo.report/1)"));
        obj.insert(
            "description".into(),
            json!("The report of `tribo analyse --format json`: contract §4, with tribo's extensions."),
        );
        if let Some(Value::Object(props)) = obj.get_mut("properties") {
            let mut ordered = serde_json::Map::new();
            ordered.insert(
                "schema".into(),
                json!({"const": SCHEMA, "description": "The report's schema version."}),
            );
            ordered.extend(std::mem::take(props));
            *props = ordered;
        }
        if let Some(Value::Array(req)) = obj.get_mut("required") {
            req.insert(0, json!("schema"));
        }
    }
    v
}

/// The JSON Schema of the scenario file (`tribo.scenario/1`).
pub fn scenario_schema() -> Value {
    serde_json::from_str(SCENARIO_SCHEMA).expect("the shipped scenario schema is valid JSON")
}
