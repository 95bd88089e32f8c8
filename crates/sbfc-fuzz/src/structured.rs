//! Structure-aware mutations: an input read as the document it is (TOML, JSON), one value
//! changed, dropped, duplicated or added, and written again — so that most mutated inputs get
//! past the syntax to the checks behind it. For scenarios, half of the edits are `--set`
//! overrides of a key the file has, which fuzzes the override path too.

use crate::Target;
use crate::mutate::Rng;

/// TOML values that find edge cases (as `--set` writes them).
const TOML_VALUES: &[&str] = &[
    "0",
    "-1",
    "1",
    "0.0",
    "-0.5",
    "1e-300",
    "1e300",
    "1e999",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "100000000",
    "true",
    "\"\"",
    "\"auto\"",
    "\"x\"",
    "[]",
    "[0.0]",
    "[0.1, 0.5, -99]",
    "[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]",
    "[[1.0]]",
    "{}",
    "{ a = 1 }",
];

/// JSON values that find edge cases; tune_state.json writes its floats as strings.
const JSON_VALUES: &[&str] = &[
    "0",
    "-1",
    "1.5",
    "1e308",
    "-1e308",
    "5e-324",
    "18446744073709551616",
    "-9223372036854775809",
    "null",
    "true",
    "\"\"",
    "\"NaN\"",
    "\"inf\"",
    "\"-1\"",
    "\"1e999\"",
    "\"0.1.0\"",
    "[]",
    "[0.0]",
    "[1e308, -1e308]",
    "{}",
];

/// `input` with one structural edit, or `None` if it is not a document of its format.
pub(crate) fn mutate(target: Target, rng: &mut Rng, input: &[u8]) -> Option<Vec<u8>> {
    let text = std::str::from_utf8(input).ok()?;
    match target {
        Target::Scenario => scenario(rng, text),
        Target::Urdf => None,
        Target::States => {
            // The robot's name on the first line stays.
            let (head, json) = match text.split_once('\n') {
                Some((h, j)) if !h.trim_start().starts_with(['[', '{']) => (h, j),
                _ => ("", text),
            };
            let json = self::json(rng, json)?;
            Some(
                if head.is_empty() {
                    json
                } else {
                    format!("{head}\n{json}")
                }
                .into_bytes(),
            )
        }
        Target::TuneState => json(rng, text).map(String::into_bytes),
    }
}

fn scenario(rng: &mut Rng, text: &str) -> Option<Vec<u8>> {
    let (file, overrides) = text.split_once('\0').unwrap_or((text, ""));
    let mut doc: toml::Table = toml::from_str(file).ok()?;
    let mut leaves = Vec::new();
    toml_leaves(&toml::Value::Table(doc.clone()), String::new(), &mut leaves);
    if leaves.is_empty() {
        return None;
    }
    let path = leaves[rng.below(leaves.len())].clone();
    let value = TOML_VALUES[rng.below(TOML_VALUES.len())];
    let tail = |o: &str| {
        if o.is_empty() {
            String::new()
        } else {
            format!("\0{o}")
        }
    };
    if rng.below(2) == 0 {
        // An override of a key the file has.
        return Some(format!("{file}{}\0{path}={value}", tail(overrides)).into_bytes());
    }
    let new: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()?
        .remove("v")?;
    edit_toml(&mut doc, &path, rng, new)?;
    let file = toml::to_string(&doc).ok()?;
    Some(format!("{file}{}", tail(overrides)).into_bytes())
}

/// Paths (`a.b[2].c`) of every value that is not a table.
fn toml_leaves(v: &toml::Value, path: String, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                toml_leaves(v, p, out);
            }
        }
        toml::Value::Array(a) if a.iter().all(toml::Value::is_table) && !a.is_empty() => {
            for (i, v) in a.iter().enumerate() {
                toml_leaves(v, format!("{path}[{i}]"), out);
            }
        }
        _ => out.push(path),
    }
}

/// At `path`: the value replaced by `new`, removed, or (an array) an element duplicated or
/// dropped.
fn edit_toml(doc: &mut toml::Table, path: &str, rng: &mut Rng, new: toml::Value) -> Option<()> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let leaf = parts.pop()?;
    let mut table = doc;
    for part in parts {
        let (name, index) = match part.split_once('[') {
            Some((n, i)) => (n, Some(i.trim_end_matches(']').parse::<usize>().ok()?)),
            None => (part, None),
        };
        let v = table.get_mut(name)?;
        table = match index {
            Some(i) => v.as_array_mut()?.get_mut(i)?.as_table_mut()?,
            None => v.as_table_mut()?,
        };
    }
    match (rng.below(4), table.get_mut(leaf)?) {
        (0, _) => {
            table.remove(leaf);
        }
        (1, toml::Value::Array(a)) if !a.is_empty() => {
            let i = rng.below(a.len());
            let e = a[i].clone();
            a.insert(i, e);
        }
        (2, toml::Value::Array(a)) if !a.is_empty() => {
            a.remove(rng.below(a.len()));
        }
        (_, v) => *v = new,
    }
    Some(())
}

fn json(rng: &mut Rng, text: &str) -> Option<String> {
    let mut doc: serde_json::Value = serde_json::from_str(text).ok()?;
    let mut paths = Vec::new();
    json_paths(&doc, &mut Vec::new(), &mut paths);
    if paths.is_empty() {
        return None;
    }
    let path = &paths[rng.below(paths.len())];
    let new: serde_json::Value =
        serde_json::from_str(JSON_VALUES[rng.below(JSON_VALUES.len())]).ok()?;
    let (last, parent) = path.split_last()?;
    let mut node = &mut doc;
    for step in parent {
        node = step.get(node)?;
    }
    let op = rng.below(4);
    match (node, last) {
        (serde_json::Value::Object(o), Step::Key(k)) if op == 0 => {
            o.remove(k);
        }
        (serde_json::Value::Array(a), Step::Index(i)) if op == 0 => {
            a.remove(*i);
        }
        (serde_json::Value::Array(a), Step::Index(i)) if op == 1 => {
            let e = a[*i].clone();
            a.insert(*i, e);
        }
        (node, last) => *last.get(node)? = new,
    }
    serde_json::to_string_pretty(&doc).ok()
}

#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

impl Step {
    fn get<'a>(&self, v: &'a mut serde_json::Value) -> Option<&'a mut serde_json::Value> {
        match self {
            Step::Key(k) => v.get_mut(k.as_str()),
            Step::Index(i) => v.get_mut(*i),
        }
    }
}

/// The path of every node but the root.
fn json_paths(v: &serde_json::Value, at: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    let children: Vec<(Step, &serde_json::Value)> = match v {
        serde_json::Value::Object(o) => o.iter().map(|(k, v)| (Step::Key(k.clone()), v)).collect(),
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, v)| (Step::Index(i), v))
            .collect(),
        _ => return,
    };
    for (step, child) in children {
        at.push(step);
        out.push(at.clone());
        json_paths(child, at, out);
        at.pop();
    }
}
