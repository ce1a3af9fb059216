//! Reading a scenario file (contract §2) into the validated SI form of [`Scenario`].
//!
//! The text is read twice: serde_json parses it into a [`Value`] (and reports syntax errors with
//! its own line and column), and [`locate`] indexes the same text with byte offsets, so that
//! every later complaint (an unknown key, a bad unit, a step of the wrong sign, a missing file)
//! points at `file:line:col` of the value concerned. The two trees are walked together.
//!
//! Units are resolved here ([`parse_quantity`]); names of joints and links are kept with their
//! positions ([`Named`]) and resolved when the scene is built, where the mechanism is known.

mod csv;
pub mod locate;

use self::csv::Csv;
use self::locate::{Kind, Member, Node};
use super::{
    Attach, Drive, ForceTable, ForceValue, Load, Named, Scenario, TableAxis, Trajectory,
    TrajectoryColumn,
};
use crate::error::{Error, Result, SourcePos};
use crate::text::edit_distance;
use crate::units::{parse_quantity, Dim, Quantity};
use nalgebra::{Unit, Vector3};
use serde_json::Value;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

/// The only `schema` this reader accepts (a missing `schema` is accepted too).
pub const SCHEMA: &str = "tribo.scenario/1";

/// Gravity when the scenario gives none: the ROS convention, z up.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.80665];

const TOP_KEYS: &[&str] = &[
    "schema",
    "description",
    "gravity",
    "drive",
    "trajectory",
    "loads",
];
const DRIVE_KEYS: &[&str] = &["joint", "speed", "start", "step", "steps"];
const LOAD_KEYS: &[&str] = &["link", "point", "force", "direction", "magnitude", "spring"];
const TABLE_KEYS: &[&str] = &[
    "csv", "points", "against", "unit", "column", "scale", "periodic",
];
const SPRING_KEYS: &[&str] = &["a", "b", "stiffness", "rest_length", "damping"];

/// Read and validate the scenario file at `path`. Relative paths inside it (CSV files) are
/// resolved against the file's directory.
pub fn read_scenario(path: &Path) -> Result<Scenario> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Error::input(format!(
            "cannot read the scenario file {}: {e}",
            path.display()
        ))
    })?;
    parse_scenario(&text, path)
}

/// Parse scenario `text` as if read from `path` (used in messages and to resolve the CSV files
/// the scenario names).
pub fn parse_scenario(text: &str, path: &Path) -> Result<Scenario> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text).map_err(|e| syntax_error(text, path, &e))?;
    let doc = Doc {
        text,
        file: path,
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
    };
    // serde_json accepted the text, so the indexer does too; the error is only a safeguard.
    let root = locate::index(text).map_err(|offset| doc.error(offset, "malformed JSON"))?;
    scenario(At {
        doc: &doc,
        value: &value,
        node: &root,
        name: String::new(),
    })
}

/// Read a trajectory CSV (`time,J1,J2,…` with optional `J.vel`, `J.acc` columns) outside a
/// scenario, e.g. for a command-line flag.
pub fn read_trajectory(file: &Path) -> Result<Trajectory> {
    let text = std::fs::read_to_string(file).map_err(|e| {
        Error::input(format!(
            "cannot read the trajectory file {}: {e}",
            file.display()
        ))
    })?;
    trajectory_from(&Csv::parse(&text, file)?, None)
}

/// A serde_json error at its position. serde_json counts columns in bytes up to and including the
/// offending byte; the position is converted to characters like every other position.
fn syntax_error(text: &str, path: &Path, e: &serde_json::Error) -> Error {
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full);
    let pos = if e.line() == 0 {
        SourcePos::new(path, 1, 1)
    } else {
        let line_start: usize = text
            .split_inclusive('\n')
            .take(e.line() - 1)
            .map(str::len)
            .sum();
        let mut offset = (line_start + e.column().saturating_sub(1)).min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        SourcePos::from_offset(path, text, offset)
    };
    Error::input_at(pos, format!("invalid JSON: {message}"))
}

/// The scenario text and where it came from.
struct Doc<'a> {
    text: &'a str,
    file: &'a Path,
    /// Directory that relative paths in the scenario are resolved against.
    dir: PathBuf,
}

impl Doc<'_> {
    fn pos(&self, offset: usize) -> SourcePos {
        SourcePos::from_offset(self.file, self.text, offset)
    }

    fn error(&self, offset: usize, message: impl Into<String>) -> Error {
        Error::input_at(self.pos(offset), message)
    }
}

/// A value of the scenario together with its extent in the text and its path (`loads[2].force`).
#[derive(Clone)]
struct At<'a> {
    doc: &'a Doc<'a>,
    value: &'a Value,
    node: &'a Node,
    /// Path from the root, as the user would write it; empty at the root.
    name: String,
}

/// What a quantity may be: the dimensions its unit may have, for messages.
struct Expect {
    dims: &'static [Dim],
    what: &'static str,
    example: &'static str,
}

const SPEED: Expect = Expect {
    dims: &[Dim::AngularSpeed, Dim::LinearSpeed],
    what: "an angular or linear speed",
    example: "\"2000rpm\"",
};
const POSITION: Expect = Expect {
    dims: &[Dim::Angle, Dim::Length],
    what: "an angle or a length",
    example: "\"5deg\"",
};
const LENGTH: Expect = Expect {
    dims: &[Dim::Length],
    what: "a length",
    example: "\"7.62cm\"",
};

fn dim_name(dim: Dim) -> &'static str {
    match dim {
        Dim::Angle => "an angle",
        Dim::Length => "a length",
        Dim::AngularSpeed => "an angular speed",
        Dim::LinearSpeed => "a linear speed",
        Dim::Time => "a time",
    }
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

impl<'a> At<'a> {
    fn pos(&self) -> SourcePos {
        self.doc.pos(self.node.start)
    }

    /// The value as written in the file.
    fn raw(&self) -> &'a str {
        &self.doc.text[self.node.start..self.node.end]
    }

    /// How messages name this value.
    fn label(&self) -> String {
        if self.name.is_empty() {
            "the scenario".to_string()
        } else {
            format!("`{}`", self.name)
        }
    }

    /// An error at this value: "`drive.step` {what}".
    fn fail(&self, what: impl std::fmt::Display) -> Error {
        Error::input_at(self.pos(), format!("{} {what}", self.label()))
    }

    fn child(&self, value: &'a Value, node: &'a Node, step: String) -> At<'a> {
        let name = if self.name.is_empty() || step.starts_with('[') {
            format!("{}{step}", self.name)
        } else {
            format!("{}.{step}", self.name)
        };
        At {
            doc: self.doc,
            value,
            node,
            name,
        }
    }

    /// This value as an object whose keys are all in `accepted` and none repeated.
    fn object(&self, accepted: &[&str]) -> Result<Obj<'a>> {
        let members = match (self.value, &self.node.kind) {
            (Value::Object(_), Kind::Object(members)) => members,
            _ => {
                return Err(self.fail(format_args!(
                    "must be an object, not {}",
                    type_name(self.value)
                )))
            }
        };
        for (k, m) in members.iter().enumerate() {
            if let Some(first) = members[..k].iter().find(|f| f.key == m.key) {
                let p = self.doc.pos(first.key_start);
                return Err(self.doc.error(
                    m.key_start,
                    format!(
                        "duplicate key `{}` in {} (first at line {}, column {})",
                        m.key,
                        self.label(),
                        p.line,
                        p.col
                    ),
                ));
            }
            if !accepted.contains(&m.key.as_str()) {
                let hint = suggest(&m.key, accepted)
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                return Err(self.doc.error(
                    m.key_start,
                    format!(
                        "unknown key `{}` in {}{hint}; the accepted keys are: {}",
                        m.key,
                        self.label(),
                        accepted.join(", ")
                    ),
                ));
            }
        }
        Ok(Obj {
            at: self.clone(),
            members,
        })
    }

    /// The items of an array.
    fn items(&self) -> Result<Vec<At<'a>>> {
        match (self.value, &self.node.kind) {
            (Value::Array(values), Kind::Array(nodes)) => Ok(values
                .iter()
                .zip(nodes)
                .enumerate()
                .map(|(i, (v, n))| self.child(v, n, format!("[{i}]")))
                .collect()),
            _ => Err(self.fail(format_args!(
                "must be an array, not {}",
                type_name(self.value)
            ))),
        }
    }

    fn string(&self) -> Result<&'a str> {
        self.value.as_str().ok_or_else(|| {
            self.fail(format_args!(
                "must be a string, not {}",
                type_name(self.value)
            ))
        })
    }

    fn boolean(&self) -> Result<bool> {
        self.value.as_bool().ok_or_else(|| {
            self.fail(format_args!(
                "must be true or false, not {}",
                type_name(self.value)
            ))
        })
    }

    /// A plain number (serde_json only produces finite ones).
    fn number(&self) -> Result<f64> {
        self.value.as_f64().ok_or_else(|| {
            self.fail(format_args!(
                "must be a number, not {}",
                type_name(self.value)
            ))
        })
    }

    /// A number ≥ 0.
    fn non_negative(&self, unit: &str) -> Result<f64> {
        let v = self.number()?;
        if v < 0.0 {
            return Err(self.fail(format_args!("must be ≥ 0 ({unit}), not {}", self.raw())));
        }
        Ok(v)
    }

    /// A bare number (SI) or a string with a unit of one of the `expect`ed dimensions.
    fn quantity(&self, expect: &Expect) -> Result<Quantity> {
        let q = match self.value {
            Value::Number(_) => Quantity::si(self.number()?),
            Value::String(s) => parse_quantity(s)
                .map_err(|m| Error::input_at(self.pos(), format!("{}: {m}", self.label())))?,
            other => {
                return Err(self.fail(format_args!(
                    "must be a number (SI) or a string with a unit such as {}, not {}",
                    expect.example,
                    type_name(other)
                )))
            }
        };
        if let Some(dim) = q.dim {
            if !expect.dims.contains(&dim) {
                return Err(self.fail(format_args!(
                    "must be {}, but {} is {}",
                    expect.what,
                    self.raw(),
                    dim_name(dim)
                )));
            }
        }
        if !q.value.is_finite() {
            return Err(self.fail(format_args!("is not finite: {}", self.raw())));
        }
        Ok(q)
    }

    /// An array of three numbers; with `lengths`, each may also be a length such as `"5cm"`.
    fn vec3(&self, lengths: bool) -> Result<Vector3<f64>> {
        let items = self.items().map_err(|_| self.vec3_error())?;
        if items.len() != 3 {
            return Err(self.vec3_error());
        }
        let mut v = Vector3::zeros();
        for (k, item) in items.iter().enumerate() {
            v[k] = if lengths {
                item.quantity(&LENGTH)?.value
            } else {
                item.number()?
            };
        }
        Ok(v)
    }

    fn vec3_error(&self) -> Error {
        let found = match self.value {
            Value::Array(a) => format!("an array of {}", a.len()),
            other => type_name(other).to_string(),
        };
        self.fail(format_args!(
            "must be an array of 3 numbers [x, y, z], not {found}"
        ))
    }

    /// A non-empty name, kept with its position.
    fn named(&self) -> Result<Named> {
        let name = self.string()?;
        if name.trim().is_empty() {
            return Err(self.fail("must not be empty"));
        }
        Ok(Named {
            name: name.to_string(),
            pos: Some(self.pos()),
        })
    }

    /// A positive integer count.
    fn count(&self) -> Result<usize> {
        match self.value.as_u64() {
            Some(n) if n > 0 => usize::try_from(n).map_err(|_| self.fail("is too large")),
            _ => Err(self.fail(format_args!(
                "must be a positive integer, not {}",
                self.raw()
            ))),
        }
    }

    /// Read the CSV file named by this string value, relative to the scenario's directory. A
    /// missing file is reported here, problems inside it at their place in the CSV file.
    fn csv_file(&self, what: &str) -> Result<Csv> {
        let name = self.string()?;
        if name.is_empty() {
            return Err(self.fail("must name a file"));
        }
        let path = self.doc.dir.join(name);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            self.fail(format_args!(
                "names the {what} file {}, which cannot be read: {e}",
                path.display()
            ))
        })?;
        Csv::parse(&text, &path)
    }
}

/// An object whose keys have been checked.
struct Obj<'a> {
    at: At<'a>,
    members: &'a [Member],
}

impl<'a> Obj<'a> {
    fn member(&self, key: &str) -> Option<&'a Member> {
        self.at.node.member(key)
    }

    fn get(&self, key: &str) -> Option<At<'a>> {
        let m = self.member(key)?;
        Some(
            self.at
                .child(&self.at.value[key], &m.value, key.to_string()),
        )
    }

    /// A required member; its absence is reported at the object.
    fn req(&self, key: &str, hint: &str) -> Result<At<'a>> {
        self.get(key)
            .ok_or_else(|| self.at.fail(format_args!("needs `{key}` ({hint})")))
    }

    /// An error at `key` (for keys that conflict with others).
    fn key_error(&self, key: &str, message: impl Into<String>) -> Error {
        let m = self.member(key).expect("key_error on a present key");
        self.at.doc.error(m.key_start, message)
    }

    /// Of two keys that exclude each other, the one written last (where the conflict shows).
    fn later<'k>(&self, a: &'k str, b: &'k str) -> &'k str {
        let start = |k| self.member(k).map_or(0, |m| m.key_start);
        if start(a) > start(b) {
            a
        } else {
            b
        }
    }
}

/// The accepted key closest to a misspelt one, if any is close.
fn suggest<'k>(key: &str, accepted: &[&'k str]) -> Option<&'k str> {
    accepted
        .iter()
        .map(|&a| (edit_distance(key, a), a))
        .filter(|&(d, a)| d <= 2 && d < a.len())
        .min_by_key(|&(d, _)| d)
        .map(|(_, a)| a)
}

fn scenario(at: At) -> Result<Scenario> {
    let o = at.object(TOP_KEYS)?;
    if let Some(s) = o.get("schema") {
        let v = s.string()?;
        if v != SCHEMA {
            return Err(s.fail(format_args!(
                "is \"{v}\", but this version of tribo reads \"{SCHEMA}\""
            )));
        }
    }
    if let Some(d) = o.get("description") {
        d.string()?;
    }
    let gravity = match o.get("gravity") {
        Some(g) => g.vec3(false)?,
        None => Vector3::from(DEFAULT_GRAVITY),
    };
    let drive = match (o.get("drive"), o.get("trajectory")) {
        (Some(d), None) => drive(d)?,
        (None, Some(t)) => trajectory(t)?,
        (Some(_), Some(_)) => {
            return Err(o.key_error(
                o.later("drive", "trajectory"),
                "`drive` and `trajectory` exclude each other: give one of them",
            ))
        }
        (None, None) => {
            return Err(at.fail(
                "needs a `drive` (one joint at constant speed) or a `trajectory` (a CSV file of joint positions)",
            ))
        }
    };
    let loads = match o.get("loads") {
        Some(l) => l
            .items()?
            .into_iter()
            .map(load)
            .collect::<Result<Vec<_>>>()?,
        None => Vec::new(),
    };
    Ok(Scenario {
        gravity,
        drive,
        loads,
        source: Some(at.doc.file.to_path_buf()),
    })
}

fn drive(at: At) -> Result<Drive> {
    let o = at.object(DRIVE_KEYS)?;
    let joint = o.req("joint", "the name of the driven joint")?.named()?;
    let speed_at = o.req("speed", "e.g. \"2000rpm\"")?;
    let speed = speed_at.quantity(&SPEED)?;
    if speed.value == 0.0 {
        return Err(speed_at.fail("must not be zero"));
    }
    let start_at = o.get("start");
    let start = match &start_at {
        Some(s) => s.quantity(&POSITION)?,
        None => Quantity::si(0.0),
    };
    let step_at = o.req(
        "step",
        "the position increment between samples, e.g. \"5deg\"",
    )?;
    let step = step_at.quantity(&POSITION)?;
    if step.value == 0.0 {
        return Err(step_at.fail("must not be zero"));
    }
    if (step.value > 0.0) != (speed.value > 0.0) {
        return Err(step_at.fail(format_args!(
            "({}) must have the same sign as `{}` ({}): the samples follow the motion",
            step_at.raw(),
            speed_at.name,
            speed_at.raw()
        )));
    }
    // A rotation and a translation cannot be mixed; which one the joint is, the scene checks.
    let rotates = |d: Option<Dim>| match d {
        Some(Dim::Angle | Dim::AngularSpeed) => Some(true),
        Some(Dim::Length | Dim::LinearSpeed) => Some(false),
        _ => None,
    };
    for (q, q_at) in [(start, start_at.as_ref()), (step, Some(&step_at))] {
        if let (Some(a), Some(b), Some(q_at)) = (rotates(q.dim), rotates(speed.dim), q_at) {
            if a != b {
                return Err(q_at.fail(format_args!(
                    "is {} but `{}` is {}",
                    dim_name(q.dim.unwrap()),
                    speed_at.name,
                    dim_name(speed.dim.unwrap())
                )));
            }
        }
    }
    let steps_at = o.req("steps", "the number of samples")?;
    let steps = steps_at.count()?;
    if steps > super::MAX_STEPS {
        return Err(steps_at.fail(format_args!(
            "is more than the {} samples tribo analyses in one run",
            super::MAX_STEPS
        )));
    }
    Ok(Drive::Constant {
        joint,
        speed,
        start,
        step,
        steps,
        pos: Some(at.pos()),
        value_pos: super::ValuePositions {
            speed: Some(speed_at.pos()),
            start: start_at.as_ref().map(|s| s.pos()),
            step: Some(step_at.pos()),
        },
    })
}

fn trajectory(at: At) -> Result<Drive> {
    let o = at.object(&["csv"])?;
    let file = o.req(
        "csv",
        "the CSV file of joint positions, relative to the scenario file",
    )?;
    let csv = file.csv_file("trajectory")?;
    Ok(Drive::Trajectory(trajectory_from(&csv, Some(at.pos()))?))
}

/// Columns `time, J…, J.vel…, J.acc…` to a [`Trajectory`]; `pos` is where the scenario named it.
fn trajectory_from(csv: &Csv, pos: Option<SourcePos>) -> Result<Trajectory> {
    let header = &csv.header;
    if header[0].text != "time" {
        return Err(csv.error(
            &header[0],
            format!(
                "the first column of a trajectory must be `time` (s), not `{}`",
                header[0].text
            ),
        ));
    }
    // Position columns: (csv column, joint).
    let mut columns: Vec<(usize, Named)> = Vec::new();
    for (c, cell) in header.iter().enumerate().skip(1) {
        if !(cell.text.ends_with(".vel") || cell.text.ends_with(".acc")) {
            let joint = Named {
                name: cell.text.clone(),
                pos: Some(csv.pos(cell)),
            };
            columns.push((c, joint));
        }
    }
    if columns.is_empty() {
        return Err(csv.error(
            &header[0],
            "a trajectory needs a column of positions for at least one joint after `time`",
        ));
    }
    // Where each column's numbers go: (csv column, trajectory column, 0 position / 1 vel / 2 acc).
    let mut targets: Vec<(usize, usize, usize)> = Vec::new();
    for (k, (c, _)) in columns.iter().enumerate() {
        targets.push((*c, k, 0));
    }
    for (c, cell) in header.iter().enumerate().skip(1) {
        let (base, kind) = match (
            cell.text.strip_suffix(".vel"),
            cell.text.strip_suffix(".acc"),
        ) {
            (Some(b), _) => (b, 1),
            (_, Some(b)) => (b, 2),
            _ => continue,
        };
        let Some(k) = columns.iter().position(|(_, joint)| joint.name == base) else {
            return Err(csv.error(
                cell,
                format!("column `{}` has no position column `{base}`", cell.text),
            ));
        };
        targets.push((c, k, kind));
    }
    if csv.rows.is_empty() {
        return Err(csv.error(&header[0], "the trajectory has no samples, only a header"));
    }
    let n = csv.rows.len();
    let mut data: Vec<[Vec<f64>; 3]> = vec![Default::default(); columns.len()];
    let mut time = Vec::with_capacity(n);
    for (r, row) in csv.rows.iter().enumerate() {
        let t = csv.number(row, 0)?;
        if r > 0 && t <= time[r - 1] {
            let prev = &csv.rows[r - 1][0];
            return Err(csv.error(
                &row[0],
                format!(
                    "time {} is not after the previous sample's time {} (line {}): times must increase strictly",
                    row[0].text, prev.text, prev.line
                ),
            ));
        }
        time.push(t);
        for &(c, k, kind) in &targets {
            data[k][kind].push(csv.number(row, c)?);
        }
    }
    let mut out = Vec::with_capacity(columns.len());
    for ((c, joint), [position, velocity, acceleration]) in columns.into_iter().zip(data) {
        if n < 2 && (velocity.is_empty() || acceleration.is_empty()) {
            let missing: Vec<String> = [(&velocity, "vel"), (&acceleration, "acc")]
                .iter()
                .filter(|(v, _)| v.is_empty())
                .map(|(_, s)| format!("`{}.{s}`", joint.name))
                .collect();
            return Err(csv.error(
                &header[c],
                format!(
                    "joint `{}` has no {} column, so it is differentiated from the positions, which needs at least two samples; this file has one",
                    joint.name,
                    missing.join(" or ")
                ),
            ));
        }
        out.push(TrajectoryColumn {
            joint,
            position,
            velocity: (!velocity.is_empty()).then_some(velocity),
            acceleration: (!acceleration.is_empty()).then_some(acceleration),
        });
    }
    Ok(Trajectory {
        file: csv.file.clone(),
        time,
        columns: out,
        pos,
    })
}

fn load(at: At) -> Result<Load> {
    let o = at.object(LOAD_KEYS)?;
    if let Some(spring_at) = o.get("spring") {
        if let Some(m) = o.members.iter().find(|m| m.key != "spring") {
            return Err(o.key_error(
                &m.key,
                format!(
                    "a spring load has only the key `spring`; `{}` does not belong beside it (the ends are `spring.a` and `spring.b`)",
                    m.key
                ),
            ));
        }
        return spring(spring_at);
    }
    let link = o
        .req("link", "the name of the link the force acts on")?
        .named()?;
    let point = match o.get("point") {
        Some(p) => p.vec3(true)?,
        None => Vector3::zeros(),
    };
    let force = match (o.get("force"), o.get("magnitude")) {
        (Some(f), None) => {
            if o.get("direction").is_some() {
                return Err(o.key_error(
                    "direction",
                    "`direction` goes with a tabulated `magnitude`; a constant `force` is a vector with its own direction",
                ));
            }
            ForceValue::Constant(f.vec3(false)?)
        }
        (None, Some(m)) => {
            let d = o.req("direction", "the world-frame direction of the tabulated force")?;
            let direction = d.vec3(false)?;
            let norm = direction.norm();
            if norm == 0.0 || !norm.is_finite() {
                return Err(d.fail("must be a non-zero vector"));
            }
            ForceValue::Table(table(m, Unit::new_normalize(direction))?)
        }
        (Some(_), Some(_)) => {
            return Err(o.key_error(
                o.later("force", "magnitude"),
                "`force` and `magnitude` exclude each other: a load is either constant (`force`) or tabulated (`magnitude` with `direction`)",
            ))
        }
        (None, None) => {
            return Err(at.fail(
                "needs `force` (a constant force), `magnitude` with `direction` (a tabulated force) or `spring`",
            ))
        }
    };
    Ok(Load::Force { link, point, force })
}

fn table(at: At, direction: Unit<Vector3<f64>>) -> Result<ForceTable> {
    let o = at.object(TABLE_KEYS)?;
    let against = o.req("against", "\"angle\" (the drive's position) or \"time\"")?;
    let axis = match against.string()? {
        "angle" => TableAxis::DriveAngle,
        "time" => TableAxis::Time,
        other => {
            return Err(against.fail(format_args!(
                "must be \"angle\" or \"time\", not \"{other}\""
            )))
        }
    };
    let (factor, unit_dim, unit) = match o.get("unit") {
        Some(u) => {
            let (factor, dim) = table_unit(&u, axis)?;
            (factor, dim, Some((dim, Some(u.pos()))))
        }
        None if axis == TableAxis::DriveAngle => (1.0, Dim::Angle, None),
        None => (1.0, Dim::Time, None),
    };
    let scale = match o.get("scale") {
        Some(s) => s.number()?,
        None => 1.0,
    };
    let full_turn = axis == TableAxis::DriveAngle && unit_dim == Dim::Angle;
    let periodic = match o.get("periodic") {
        Some(p) => p.boolean()?,
        None => full_turn,
    };
    let (data, x, y) = match (o.get("csv"), o.get("points")) {
        (Some(c), None) => {
            let (x, y) = csv_table(&c, o.get("column").as_ref(), factor, scale)?;
            (c, x, y)
        }
        (None, Some(p)) => {
            if o.get("column").is_some() {
                return Err(o.key_error(
                    "column",
                    "`column` names a column of a `csv` table; inline `points` have none",
                ));
            }
            let (x, y) = points_table(&p, factor, scale)?;
            (p, x, y)
        }
        (Some(_), Some(_)) => {
            return Err(o.key_error(
                o.later("csv", "points"),
                "`csv` and `points` exclude each other: give the table in a file or inline",
            ))
        }
        (None, None) => {
            return Err(at.fail("needs `csv` (a file) or `points` (inline [[x, y], …])"))
        }
    };
    let span = x[x.len() - 1] - x[0];
    let period = match (periodic, full_turn) {
        (false, _) => None,
        (true, true) => {
            if span > TAU * (1.0 + 1e-9) {
                return Err(data.fail(format_args!(
                    "spans {:.6} rad, more than one revolution, but a periodic angle table repeats every revolution; set `periodic` to false to clamp at its ends instead",
                    span
                )));
            }
            Some(TAU)
        }
        (true, false) => {
            if x.len() < 2 {
                return Err(data.fail("needs at least two points to be periodic (its period is the span of its abscissae)"));
            }
            Some(span)
        }
    };
    Ok(ForceTable {
        direction,
        axis,
        x,
        y,
        period,
        unit,
        against_pos: Some(against.pos()),
    })
}

/// The factor to SI and the dimension of a table's `unit`.
fn table_unit(u: &At, axis: TableAxis) -> Result<(f64, Dim)> {
    let s = u.string()?;
    let (dims, list): (&[Dim], _) = match axis {
        TableAxis::DriveAngle => (
            &[Dim::Angle, Dim::Length],
            "rad, deg or rev (m, cm or mm for a prismatic drive)",
        ),
        TableAxis::Time => (&[Dim::Time], "s or ms"),
    };
    // A unit name alone: "1" + unit parses as one of that unit. No unit has digits, signs or
    // points, and without them "e3s" cannot turn into the number "1e3" with unit "s".
    let unit = s.trim();
    let is_a_unit_name =
        !unit.is_empty() && !unit.contains(|c: char| c.is_ascii_digit() || "+-.".contains(c));
    match parse_quantity(&format!("1{unit}")) {
        Ok(Quantity {
            value,
            dim: Some(dim),
        }) if is_a_unit_name && dims.contains(&dim) => Ok((value, dim)),
        _ => Err(u.fail(format_args!("must be one of {list}, not \"{s}\""))),
    }
}

fn csv_table(
    file: &At,
    column: Option<&At>,
    factor: f64,
    scale: f64,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let csv = file.csv_file("load table")?;
    let header = &csv.header;
    if header.len() < 2 {
        return Err(csv.error(
            &header[0],
            "a load table needs two columns, the abscissa and the magnitude (the separator is a comma)",
        ));
    }
    let yc = match column {
        None => 1,
        Some(c) => {
            let name = c.string()?;
            match csv.column(name) {
                Some(0) => {
                    return Err(c.fail(format_args!(
                        "names `{name}`, the abscissa (the first column of {}); name the magnitude column",
                        csv.file.display()
                    )))
                }
                Some(k) => k,
                None => {
                    return Err(c.fail(format_args!(
                        "names `{name}`, but {} has the columns {}",
                        csv.file.display(),
                        csv.names()
                    )))
                }
            }
        }
    };
    if csv.rows.is_empty() {
        return Err(csv.error(&header[0], "the table has no rows, only a header"));
    }
    let (mut x, mut y) = (
        Vec::with_capacity(csv.rows.len()),
        Vec::with_capacity(csv.rows.len()),
    );
    for (r, row) in csv.rows.iter().enumerate() {
        let xi = csv.number(row, 0)? * factor;
        if r > 0 && xi <= x[r - 1] {
            let prev = &csv.rows[r - 1][0];
            return Err(csv.error(
                &row[0],
                format!(
                    "{} is not greater than the previous abscissa {} (line {}): the first column must increase strictly",
                    row[0].text, prev.text, prev.line
                ),
            ));
        }
        let yi = csv.number(row, yc)? * scale;
        if !yi.is_finite() {
            return Err(csv.error(&row[yc], "times `scale` is not finite"));
        }
        x.push(xi);
        y.push(yi);
    }
    Ok((x, y))
}

fn points_table(points: &At, factor: f64, scale: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    let items = points.items()?;
    if items.is_empty() {
        return Err(points.fail("must not be empty"));
    }
    let (mut x, mut y) = (
        Vec::with_capacity(items.len()),
        Vec::with_capacity(items.len()),
    );
    for (r, item) in items.iter().enumerate() {
        let pair = item
            .items()
            .ok()
            .filter(|p| p.len() == 2)
            .ok_or_else(|| item.fail("must be a pair [x, y] of numbers"))?;
        let xi = pair[0].number()? * factor;
        if r > 0 && xi <= x[r - 1] {
            return Err(item.fail(format_args!(
                "has x = {}, not greater than the previous point's: x must increase strictly",
                pair[0].raw()
            )));
        }
        let yi = pair[1].number()? * scale;
        if !yi.is_finite() {
            return Err(pair[1].fail("times `scale` is not finite"));
        }
        x.push(xi);
        y.push(yi);
    }
    Ok((x, y))
}

fn spring(at: At) -> Result<Load> {
    let o = at.object(SPRING_KEYS)?;
    let a = attach(o.req("a", "the first end, {\"link\": …, \"point\": […]}")?)?;
    let b = attach(o.req("b", "the second end, {\"link\": …, \"point\": […]}")?)?;
    let stiffness = o.req("stiffness", "N/m")?.non_negative("N/m")?;
    let l0 = o.req("rest_length", "m")?;
    let rest_length = l0.quantity(&LENGTH)?.value;
    if rest_length < 0.0 {
        return Err(l0.fail(format_args!("must be ≥ 0, not {}", l0.raw())));
    }
    let damping = match o.get("damping") {
        Some(c) => c.non_negative("N·s/m")?,
        None => 0.0,
    };
    Ok(Load::Spring {
        a,
        b,
        stiffness,
        rest_length,
        damping,
    })
}

fn attach(at: At) -> Result<Attach> {
    let o = at.object(&["link", "point"])?;
    let link = o
        .req("link", "a link name, or \"world\" for a fixed point")?
        .named()?;
    let point = match o.get("point") {
        Some(p) => p.vec3(true)?,
        None => Vector3::zeros(),
    };
    Ok(Attach { link, point })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_are_close_keys_only() {
        assert_eq!(suggest("forse", LOAD_KEYS), Some("force"));
        assert_eq!(suggest("pont", LOAD_KEYS), Some("point"));
        assert_eq!(suggest("colour", LOAD_KEYS), None);
        assert_eq!(suggest("x", &["a", "b"]), None);
    }

    #[test]
    fn syntax_error_positions_count_characters() {
        let p = Path::new("s.json");
        let text = "{\n  \"é\": 1,\n  \"b\": x\n}";
        let e = serde_json::from_str::<Value>(text).unwrap_err();
        let err = syntax_error(text, p, &e).to_string();
        assert_eq!(err, "s.json:3:8: invalid JSON: expected value");
        let text = "{\"é\": 1 2}";
        let e = serde_json::from_str::<Value>(text).unwrap_err();
        assert_eq!(
            syntax_error(text, p, &e).to_string(),
            "s.json:1:9: invalid JSON: expected `,` or `}`"
        );
    }
}
