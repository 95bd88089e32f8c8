//! The states file of `sbfc dynamics` (a JSON array of `{q, qd, qdd, tau}`), and what is
//! computed at each state: `M`, `C q̇ + G`, `G`, RNEA and ABA — for comparing a model with
//! other tools.

use std::path::Path;

use serde::Serialize;
use serde_json::Value;

use sbfc::dynamics::LaneDynamics;

use crate::{Robot, RobotVisitor, ScenarioError};

/// One state, checked: `n` finite numbers each.
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicsState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub tau: Vec<f64>,
}

/// What is computed at one state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Dynamics {
    /// `M(q)`, row by row.
    #[serde(rename = "M")]
    pub m: Vec<Vec<f64>>,
    /// `C(q, q̇) q̇ + G(q)`.
    pub nle: Vec<f64>,
    /// `G(q)`.
    pub g: Vec<f64>,
    /// `M q̈ + C q̇ + G` (RNEA).
    pub rnea: Vec<f64>,
    /// `M⁻¹ (τ − C q̇ − G)` (ABA).
    pub aba: Vec<f64>,
}

/// Reads `path` (at most [`MAX_DATA_BYTES`](crate::limits::MAX_DATA_BYTES)) and checks its
/// states ([`parse_states`]).
pub fn read_states(path: &Path, robot: &Robot) -> Result<Vec<DynamicsState>, ScenarioError> {
    let text = crate::limits::read_text(path, crate::limits::MAX_DATA_BYTES, "states file")?;
    parse_states(path, &text, robot)
}

/// Reads and checks the states of `robot` from the text of `path`: a JSON array of objects
/// with `q`, `qd`, `qdd`, `tau`, each one finite number per moving joint (other keys are
/// ignored, so a fixture can be fed back), or an object whose `states` key is such an array.
pub fn parse_states(
    path: &Path,
    text: &str,
    robot: &Robot,
) -> Result<Vec<DynamicsState>, ScenarioError> {
    let fail = |key: String, message: String| ScenarioError {
        file: path.to_path_buf(),
        line: None,
        key,
        message,
    };
    let value: Value = serde_json::from_str(text)
        .map_err(|e| fail(String::new(), format!("not valid JSON: {e}")))?;
    // `{"states": [...]}` (the fixtures' layout) is accepted too.
    let value = match value {
        Value::Object(mut o) if o.get("states").is_some_and(Value::is_array) => {
            o.remove("states").expect("checked")
        }
        v => v,
    };
    let Value::Array(items) = value else {
        return Err(fail(
            String::new(),
            "expected a JSON array of states [{\"q\": [...], \"qd\": [...], \"qdd\": [...], \
             \"tau\": [...]}, ...]"
                .into(),
        ));
    };
    let (n, names) = (robot.dof(), robot.joint_names());
    let vector = |i: usize, obj: &serde_json::Map<String, Value>, key: &str| {
        let at = |message: String| fail(format!("states[{i}].{key}"), message);
        let arr = obj
            .get(key)
            .ok_or_else(|| at("missing (each state needs q, qd, qdd and tau)".into()))?
            .as_array()
            .ok_or_else(|| at("expected an array of numbers".into()))?;
        if arr.len() != n {
            return Err(at(format!(
                "has {} values, expected {n} (one per moving joint: {})",
                arr.len(),
                names.join(", ")
            )));
        }
        arr.iter()
            .enumerate()
            .map(|(j, x)| {
                x.as_f64()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| at(format!("entry {j} is not a finite number (got {x})")))
            })
            .collect::<Result<Vec<f64>, _>>()
    };
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let obj = item.as_object().ok_or_else(|| {
                fail(
                    format!("states[{i}]"),
                    "expected an object with keys q, qd, qdd, tau".into(),
                )
            })?;
            Ok(DynamicsState {
                q: vector(i, obj, "q")?,
                qd: vector(i, obj, "qd")?,
                qdd: vector(i, obj, "qdd")?,
                tau: vector(i, obj, "tau")?,
            })
        })
        .collect()
}

/// `M, C q̇ + G, G`, RNEA and ABA of `robot` at every state of `path`. A state whose results
/// are not finite (values too large for the dynamics, e.g. q̇ = 1e308) is an error naming it
/// and the quantity: JSON has no inf or NaN, and a result that overflowed is no result.
pub fn evaluate(
    path: &Path,
    robot: &Robot,
    states: &[DynamicsState],
) -> Result<Vec<Dynamics>, ScenarioError> {
    let out = robot.visit(Evaluate(states));
    for (i, d) in out.iter().enumerate() {
        let m: Vec<f64> = d.m.iter().flatten().copied().collect();
        let quantities = [
            ("M", &m),
            ("nle", &d.nle),
            ("g", &d.g),
            ("rnea", &d.rnea),
            ("aba", &d.aba),
        ];
        for (what, values) in quantities {
            if let Some(k) = values.iter().position(|x| !x.is_finite()) {
                return Err(ScenarioError {
                    file: path.to_path_buf(),
                    line: None,
                    key: format!("states[{i}]"),
                    message: format!(
                        "{what} entry {k} is {} (not finite): the state's values are too large \
                         for the dynamics to represent",
                        values[k]
                    ),
                });
            }
        }
    }
    Ok(out)
}

struct Evaluate<'a>(&'a [DynamicsState]);

impl RobotVisitor for Evaluate<'_> {
    type Output = Vec<Dynamics>;

    fn visit<M: LaneDynamics + Clone + 'static>(self, robot: &M) -> Vec<Dynamics> {
        let n = robot.dof();
        let mut ws = robot.workspace();
        let mut m = vec![0.0; n * n];
        self.0
            .iter()
            .map(|s| {
                robot.mass_matrix(&mut ws, &s.q, &mut m);
                let mut e = Dynamics {
                    m: (0..n)
                        .map(|i| (0..n).map(|j| m[i + n * j]).collect())
                        .collect(),
                    nle: vec![0.0; n],
                    g: vec![0.0; n],
                    rnea: vec![0.0; n],
                    aba: vec![0.0; n],
                };
                robot.nonlinear_effects(&mut ws, &s.q, &s.qd, &mut e.nle);
                robot.gravity_torque(&mut ws, &s.q, &mut e.g);
                robot.inverse_dynamics(&mut ws, &s.q, &s.qd, &s.qdd, &mut e.rnea);
                robot.forward_dynamics(&mut ws, &s.q, &s.qd, &s.tau, &mut e.aba);
                e
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// serde_json's default float parser is best-effort (off by an ulp for some numbers);
    /// states must be read exactly, as `str::parse` does, or the dynamics differ from
    /// Pinocchio's and the Python package's in the last bits (the `float_roundtrip` feature).
    #[test]
    fn states_numbers_are_read_exactly() {
        let robot = Robot::TwoLink(sbfc::dynamics::TwoLink::cdc2024());
        // Numbers from fixtures/pinocchio/ur5.json, states[0].q; the first was read one
        // ulp off before.
        let numbers = [
            "3.8327797782478292",
            "3.8696980911074874",
            "0.09629333996427691",
            "-2.6916992428968443",
            "-5.605472113559358",
            "-1.465629869216782",
        ];
        for pair in numbers.chunks(2) {
            let text = format!(
                r#"[{{"q": [{0}, {1}], "qd": [{0}, {1}], "qdd": [0, 0], "tau": [0, 0]}}]"#,
                pair[0], pair[1]
            );
            let states = parse_states(Path::new("s.json"), &text, &robot).unwrap();
            let exact: Vec<f64> = pair.iter().map(|s| s.parse().unwrap()).collect();
            assert_eq!(states[0].q, exact, "{text}");
        }
    }
}
