//! Sweep definitions: which input values a study varies and the grid of points they make.
//!
//! A sweep entry names one numeric field of the model input by its dotted JSON path
//! (`orthoses.right.angle_deg`, `heel_lift_mm.left`, `strength.right.plantarflexion.percent`)
//! and gives its values either as a range (`from`, `to`, `step`) or as a list (`values`). One
//! entry gives a line of points, two entries the Cartesian grid (first entry varying slowest).
//! Whether the path names a numeric field of the model is decided by the model's own validation
//! of every point's input (see `crate::api::studies`); here only the shape is checked.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::models::FieldError;

/// Most points a study may have (all entries multiplied).
pub const MAX_POINTS: usize = 201;
/// Most sweep entries.
pub const MAX_ENTRIES: usize = 2;

/// One swept input: a range or a list of values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"path": "orthoses.right.angle_deg", "from": -10, "to": 15, "step": 1}))]
pub struct SweepEntry {
    /// Dotted path of a numeric input field, e.g. `orthoses.right.angle_deg` or
    /// `heel_lift_mm.left` (segments: letters, digits, `_`).
    pub path: String,
    /// First value of a range (with `to` and `step`).
    #[serde(default)]
    pub from: Option<f64>,
    /// Last value of a range; included when `(to - from) / step` is a whole number.
    #[serde(default)]
    pub to: Option<f64>,
    /// Distance between range values, greater than 0 (the range runs from `from` towards `to`).
    #[serde(default)]
    pub step: Option<f64>,
    /// Explicit values, 1 to 201 distinct finite numbers (instead of `from`/`to`/`step`).
    #[serde(default)]
    pub values: Option<Vec<f64>>,
}

/// A validated sweep: per entry its path segments and values.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub paths: Vec<String>,
    pub values: Vec<Vec<f64>>,
}

/// One point of the grid: its index per entry and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Index into each entry's values (the grid coordinates).
    pub grid: Vec<usize>,
    pub values: Vec<f64>,
}

fn bad(field: String, message: impl Into<String>) -> FieldError {
    FieldError::new(field, message)
}

/// Values of a range, rounded to 1e-9 so that `0.1` steps give `0.3`, not `0.30000000000000004`.
fn range_values(f: String, from: f64, to: f64, step: f64) -> Result<Vec<f64>, FieldError> {
    if !from.is_finite() {
        return Err(bad(format!("{f}.from"), "must be a finite number"));
    }
    if !to.is_finite() {
        return Err(bad(format!("{f}.to"), "must be a finite number"));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(bad(
            format!("{f}.step"),
            format!("must be greater than 0, got {step}"),
        ));
    }
    let n = ((to - from).abs() / step + 1e-9).floor() + 1.0;
    if n > MAX_POINTS as f64 {
        return Err(bad(
            format!("{f}.step"),
            format!(
                "the range {from} to {to} in steps of {step} has {n} points; at most {MAX_POINTS} are allowed"
            ),
        ));
    }
    let dir = if to >= from { 1.0 } else { -1.0 };
    Ok((0..n as usize)
        .map(|i| round9(from + dir * step * i as f64))
        .collect())
}

fn round9(v: f64) -> f64 {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 { 0.0 } else { r }
}

fn check_path(f: &str, path: &str) -> Result<(), FieldError> {
    let ok = !path.is_empty()
        && path.len() <= 200
        && path
            .split('.')
            .all(|s| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
    if ok {
        Ok(())
    } else {
        Err(bad(
            format!("{f}.path"),
            format!(
                "must be a dotted path of a numeric input field such as orthoses.right.angle_deg \
                 (segments of letters, digits and _), got '{path}'"
            ),
        ))
    }
}

impl Sweep {
    /// Checks the entries (field paths in errors are `sweep[i].step`, `sweep[i].values[j]`, ...).
    pub fn parse(entries: &[SweepEntry]) -> Result<Sweep, FieldError> {
        if entries.is_empty() || entries.len() > MAX_ENTRIES {
            return Err(bad(
                "sweep".into(),
                format!(
                    "must list 1 or {MAX_ENTRIES} swept values, got {}",
                    entries.len()
                ),
            ));
        }
        let mut paths = Vec::new();
        let mut values = Vec::new();
        for (i, e) in entries.iter().enumerate() {
            let f = format!("sweep[{i}]");
            check_path(&f, &e.path)?;
            if paths.contains(&e.path) {
                return Err(bad(
                    format!("{f}.path"),
                    format!("'{}' is swept twice", e.path),
                ));
            }
            let v = match (&e.values, e.from, e.to, e.step) {
                (Some(list), None, None, None) => {
                    if list.is_empty() || list.len() > MAX_POINTS {
                        return Err(bad(
                            format!("{f}.values"),
                            format!("must list 1 to {MAX_POINTS} values, got {}", list.len()),
                        ));
                    }
                    for (j, v) in list.iter().enumerate() {
                        if !v.is_finite() {
                            return Err(bad(format!("{f}.values[{j}]"), "must be a finite number"));
                        }
                        if list[..j].contains(v) {
                            return Err(bad(
                                format!("{f}.values[{j}]"),
                                format!("{v} is listed twice"),
                            ));
                        }
                    }
                    list.clone()
                }
                (None, Some(from), Some(to), Some(step)) => {
                    range_values(f.clone(), from, to, step)?
                }
                (Some(_), ..) => {
                    return Err(bad(
                        format!("{f}.values"),
                        "give either values or from/to/step, not both",
                    ));
                }
                (None, from, to, _) => {
                    let missing = if from.is_none() {
                        "from"
                    } else if to.is_none() {
                        "to"
                    } else {
                        "step"
                    };
                    return Err(bad(
                        format!("{f}.{missing}"),
                        "is required for a range (or give values)",
                    ));
                }
            };
            paths.push(e.path.clone());
            values.push(v);
        }
        let total: usize = values.iter().map(Vec::len).product();
        if total > MAX_POINTS {
            return Err(bad(
                "sweep".into(),
                format!(
                    "the sweep has {total} points ({}); at most {MAX_POINTS} are allowed",
                    values
                        .iter()
                        .map(|v| v.len().to_string())
                        .collect::<Vec<_>>()
                        .join(" x ")
                ),
            ));
        }
        Ok(Sweep { paths, values })
    }

    /// The grid points, first entry varying slowest.
    pub fn points(&self) -> Vec<Point> {
        let mut out = vec![Point {
            grid: vec![],
            values: vec![],
        }];
        for vals in &self.values {
            let mut next = Vec::with_capacity(out.len() * vals.len());
            for p in &out {
                for (k, v) in vals.iter().enumerate() {
                    let mut q = p.clone();
                    q.grid.push(k);
                    q.values.push(*v);
                    next.push(q);
                }
            }
            out = next;
        }
        out
    }

    /// Number of values per entry (the grid shape).
    pub fn shape(&self) -> Vec<usize> {
        self.values.iter().map(Vec::len).collect()
    }
}

/// Sets the number at dotted `path` in `target`, creating missing objects on the way.
/// Fails (naming the segment) when a segment on the way is not an object.
pub fn set_path(target: &mut serde_json::Value, path: &str, value: f64) -> Result<(), String> {
    let mut cur = target;
    let segs: Vec<&str> = path.split('.').collect();
    for (i, s) in segs.iter().enumerate() {
        let Some(obj) = cur.as_object_mut() else {
            return Err(format!(
                "'{}' is not an object in the input",
                segs[..i].join(".")
            ));
        };
        if i + 1 == segs.len() {
            // Whole numbers are written as integers so that integer fields accept them.
            let v = if value.fract() == 0.0 && value.abs() < 9.0e15 {
                serde_json::json!(value as i64)
            } else {
                serde_json::json!(value)
            };
            obj.insert((*s).to_string(), v);
            return Ok(());
        }
        cur = obj
            .entry((*s).to_string())
            .or_insert_with(|| serde_json::Value::Object(Default::default()));
    }
    Ok(())
}

/// A label for a swept path with its unit, e.g. `orthoses.right.angle_deg` ->
/// "Right orthosis angle (deg)", `heel_lift_mm.left` -> "Left heel lift (mm)".
pub fn path_label(path: &str) -> String {
    let mut side = None;
    let mut unit = None;
    let mut words: Vec<String> = Vec::new();
    for seg in path.split('.') {
        match seg {
            "right" | "left" => side = Some(seg),
            "percent" => unit = Some("% of normal"),
            _ => {
                let mut s = seg;
                for (suffix, u) in [
                    ("_nm_per_deg", "N m/deg"),
                    ("_deg", "deg"),
                    ("_mm", "mm"),
                    ("_kg", "kg"),
                    ("_m", "m"),
                ] {
                    if let Some(b) = s.strip_suffix(suffix) {
                        s = b;
                        unit = Some(u);
                        break;
                    }
                }
                let w = match s {
                    "orthoses" => "orthosis".to_string(),
                    "rom" => "range of motion".to_string(),
                    other => other.replace('_', " "),
                };
                words.push(w);
            }
        }
    }
    // The container ("orthosis", "heel lift") reads before the quantity ("angle").
    let mut text = words.join(" ");
    if let Some(s) = side {
        text = format!("{s} {text}");
    }
    let mut c = text.chars();
    let mut out: String = match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => path.to_string(),
    };
    if let Some(u) = unit {
        out.push_str(&format!(" ({u})"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn entry(v: serde_json::Value) -> SweepEntry {
        serde_json::from_value(v).unwrap()
    }

    #[test]
    fn range_includes_both_ends_and_rounds() {
        let s = Sweep::parse(&[entry(
            json!({"path": "orthoses.right.angle_deg", "from": -10, "to": 15, "step": 1}),
        )])
        .unwrap();
        assert_eq!(s.values[0].len(), 26);
        assert_eq!(s.values[0][0], -10.0);
        assert_eq!(*s.values[0].last().unwrap(), 15.0);
        let s = Sweep::parse(&[entry(
            json!({"path": "a", "from": 0, "to": 0.3, "step": 0.1}),
        )])
        .unwrap();
        assert_eq!(s.values[0], vec![0.0, 0.1, 0.2, 0.3]);
        // Descending, and an end not on the step grid is left out.
        let s =
            Sweep::parse(&[entry(json!({"path": "a", "from": 10, "to": 0, "step": 4}))]).unwrap();
        assert_eq!(s.values[0], vec![10.0, 6.0, 2.0]);
    }

    #[test]
    fn bad_entries_name_the_field() {
        let cases = [
            (
                json!({"path": "a", "from": 0, "to": 1, "step": 0}),
                "sweep[0].step",
            ),
            (
                json!({"path": "a", "from": 0, "to": 1, "step": -1}),
                "sweep[0].step",
            ),
            (
                json!({"path": "a", "from": 0, "to": 1000, "step": 1}),
                "sweep[0].step",
            ),
            (json!({"path": "a", "from": 0, "to": 1}), "sweep[0].step"),
            (json!({"path": "a", "to": 1, "step": 1}), "sweep[0].from"),
            (json!({"path": "a b", "values": [1]}), "sweep[0].path"),
            (json!({"path": "a..b", "values": [1]}), "sweep[0].path"),
            (json!({"path": "a", "values": []}), "sweep[0].values"),
            (
                json!({"path": "a", "values": [1, 2, 1]}),
                "sweep[0].values[2]",
            ),
            (
                json!({"path": "a", "values": [1], "step": 1}),
                "sweep[0].values",
            ),
        ];
        for (e, field) in cases {
            let err = Sweep::parse(&[entry(e.clone())]).unwrap_err();
            assert_eq!(err.field, field, "{e}: {}", err.message);
        }
        let err = Sweep::parse(&[]).unwrap_err();
        assert_eq!(err.field, "sweep");
        let two = [
            entry(json!({"path": "a", "values": [1, 2]})),
            entry(json!({"path": "a", "values": [3]})),
        ];
        assert_eq!(Sweep::parse(&two).unwrap_err().field, "sweep[1].path");
        let big = [
            entry(json!({"path": "a", "from": 0, "to": 20, "step": 1})),
            entry(json!({"path": "b", "from": 0, "to": 10, "step": 1})),
        ];
        let e = Sweep::parse(&big).unwrap_err();
        assert_eq!(e.field, "sweep");
        assert!(e.message.contains("231"), "{}", e.message);
    }

    #[test]
    fn grid_is_cartesian_first_entry_slowest() {
        let s = Sweep::parse(&[
            entry(json!({"path": "a", "values": [1, 2]})),
            entry(json!({"path": "b", "values": [10, 20, 30]})),
        ])
        .unwrap();
        let p = s.points();
        assert_eq!(p.len(), 6);
        assert_eq!(p[0].values, vec![1.0, 10.0]);
        assert_eq!(p[2].values, vec![1.0, 30.0]);
        assert_eq!(p[3].values, vec![2.0, 10.0]);
        assert_eq!(p[5].grid, vec![1, 2]);
    }

    #[test]
    fn set_path_creates_objects_and_refuses_non_objects() {
        let mut v = json!({"orthoses": {"right": {"type": "rigid_afo"}}});
        set_path(&mut v, "orthoses.right.angle_deg", 5.0).unwrap();
        set_path(&mut v, "heel_lift_mm.left", 10.0).unwrap();
        assert_eq!(
            v["orthoses"]["right"],
            json!({"type": "rigid_afo", "angle_deg": 5})
        );
        assert_eq!(v["heel_lift_mm"]["left"], json!(10));
        set_path(&mut v, "heel_lift_mm.left", 2.5).unwrap();
        assert_eq!(v["heel_lift_mm"]["left"], json!(2.5));
        let mut w = json!({"a": 3});
        assert!(set_path(&mut w, "a.b", 1.0).is_err());
    }

    #[test]
    fn labels_carry_side_and_unit() {
        assert_eq!(
            path_label("orthoses.right.angle_deg"),
            "Right orthosis angle (deg)"
        );
        assert_eq!(path_label("heel_lift_mm.left"), "Left heel lift (mm)");
        assert_eq!(
            path_label("strength.right.plantarflexion.percent"),
            "Right strength plantarflexion (% of normal)"
        );
    }
}
