//! `tribo schema report|scenario`: the JSON Schemas of the report and of the scenario file.

use super::args::{SchemaArgs, SchemaKind};
use crate::error::{Error, Result};
use crate::report::schema::{report_schema, scenario_schema};

pub fn run(a: &SchemaArgs) -> Result<()> {
    let schema = match a.which {
        SchemaKind::Report => report_schema(),
        SchemaKind::Scenario => scenario_schema(),
    };
    let mut buf = serde_json::to_vec_pretty(&schema).map_err(|e| Error::Io(e.to_string()))?;
    buf.push(b'\n');
    super::write_output(None, &buf)
}
