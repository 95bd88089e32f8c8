//! Fault campaigns (docs/campaigns.md): a base scenario and axes to vary — lists, grids,
//! labelled cases, gain sets, uniform or Latin-hypercube samples — expanded into numbered runs,
//! each one closed loop summarised as one row of the results table; and the [`Journal`] that
//! keeps every finished row on disk, so that a campaign killed at any moment resumes where it
//! stopped and ends with the same table.
//!
//! A run is a pure function of the campaign and its index: its overrides, its seed and so its
//! row do not depend on which machine, thread or order ran it. That is what makes the local
//! and the Ray backends give the same table, bit for bit.

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::limits::{MAX_SCENARIO_BYTES, read_text};
use crate::run::Report;
use crate::text::parse;
use crate::{Scenario, ScenarioError};

/// The most runs a campaign may expand to (a results table of a few GB at most).
pub const MAX_RUNS: usize = 10_000_000;

/// A campaign file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    name: String,
    /// The base scenario, relative to the campaign file.
    scenario: String,
    #[serde(default)]
    seed: u64,
    tolerance: Option<f64>,
    /// Overrides for every run (dotted keys; nested tables are flattened to them).
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    axes: Vec<AxisFile>,
    sampling: Option<SamplingFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    name: Option<String>,
    key: Option<String>,
    values: Option<Vec<toml::Value>>,
    grid: Option<(f64, f64, usize)>,
    cases: Option<Vec<CaseFile>>,
    gains: Option<String>,
    uniform: Option<(f64, f64)>,
    log_uniform: Option<(f64, f64)>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseFile {
    label: String,
    set: toml::Table,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SamplingFile {
    count: usize,
    #[serde(default)]
    method: Method,
}

/// How the sampled axes are drawn.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Each draw independent, uniform in the box.
    Uniform,
    /// Latin hypercube: each axis's range cut into `count` equal strata, each stratum drawn
    /// once, the strata of the axes paired at random.
    #[default]
    Lhs,
}

/// The changes one level of an axis makes: `(dotted key, value)`.
pub type Overrides = Vec<(String, toml::Value)>;

/// One axis of a campaign.
#[derive(Clone, Debug)]
pub struct Axis {
    /// The results table's column.
    pub name: String,
    pub levels: Levels,
}

/// The values an axis takes.
#[derive(Clone, Debug)]
pub enum Levels {
    /// A list, grid, cases or gain sets: each level a label and its overrides.
    Discrete(Vec<(String, Overrides)>),
    /// Drawn in `[low, high]` (uniformly in `ln` if `log`), `sampling.count` times.
    Sampled {
        key: String,
        low: f64,
        high: f64,
        log: bool,
    },
}

impl Axis {
    /// Whether the axis is drawn rather than listed.
    pub fn is_sampled(&self) -> bool {
        matches!(self.levels, Levels::Sampled { .. })
    }
}

/// A validated campaign: the base scenario, the axes, the draws of the sampled axes.
#[derive(Clone, Debug)]
pub struct Campaign {
    path: PathBuf,
    text: String,
    name: String,
    seed: u64,
    tolerance: Option<f64>,
    base: Scenario,
    base_path: PathBuf,
    /// `scenario = …` as written: errors in the table name it so, whatever the campaign
    /// file was called when it ran (the table must not depend on it).
    base_written: PathBuf,
    set: Overrides,
    axes: Vec<Axis>,
    /// `draws[k][j]`: draw `k` of the `j`-th sampled axis.
    draws: Vec<Vec<f64>>,
    len: usize,
}

impl Campaign {
    /// Reads and validates a campaign file: its base scenario, every axis, and the first run.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = read_text(path, MAX_SCENARIO_BYTES, "campaign file")?;
        Self::from_toml(&text, path)
    }

    /// A campaign from TOML text; `path` names it in errors and anchors its relative paths.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let f: CampaignFile = parse(path, text)?;
        let fail = |key: &str, message: String| ScenarioError {
            file: path.to_path_buf(),
            line: None,
            key: key.to_string(),
            message,
        };
        let dir = path.parent().unwrap_or_else(|| Path::new(""));
        let base_path = dir.join(&f.scenario);
        let mut base = Scenario::from_file(&base_path)?;
        if let Some(t) = f.tolerance
            && !(t.is_finite() && t > 0.0)
        {
            return Err(fail(
                "tolerance",
                format!("expected a tolerance > 0 (rad), got {t}"),
            ));
        }
        let mut set = Vec::new();
        flatten("", &f.set, &mut set);
        // `[set]` once, on the base: every run starts from it (and the table's phases and
        // faults are its).
        base.set_many(set.clone()).map_err(|e| ScenarioError {
            message: format!("[set] of {}: {}", path.display(), e.message),
            ..e
        })?;
        let mut axes = Vec::with_capacity(f.axes.len());
        for (i, a) in f.axes.iter().enumerate() {
            axes.push(axis(a, &format!("axes[{i}]"), dir, &base, &fail)?);
        }
        let mut names = BTreeSet::new();
        for (i, a) in axes.iter().enumerate() {
            if !names.insert(a.name.as_str()) || RESERVED.contains(&a.name.as_str()) {
                return Err(fail(
                    &format!("axes[{i}].name"),
                    format!(
                        "{:?} is already a column; give the axis another name",
                        a.name
                    ),
                ));
            }
        }
        let sampled = axes.iter().filter(|a| a.is_sampled()).count();
        let draws = match (&f.sampling, sampled) {
            (None, 0) => vec![Vec::new()],
            (None, _) => {
                return Err(fail(
                    "sampling",
                    "missing: sampled axes (uniform, log_uniform) need `[sampling] count = …`"
                        .into(),
                ));
            }
            (Some(_), 0) => {
                return Err(fail(
                    "sampling",
                    "there is no sampled axis (uniform, log_uniform) to draw".into(),
                ));
            }
            (Some(s), n) if (1..=MAX_RUNS).contains(&s.count) => draw(s, n, f.seed),
            (Some(s), _) => {
                return Err(fail(
                    "sampling.count",
                    format!("expected 1 to {MAX_RUNS} draws, got {}", s.count),
                ));
            }
        };
        let mut len = draws.len();
        for a in &axes {
            if let Levels::Discrete(levels) = &a.levels {
                len = len
                    .checked_mul(levels.len())
                    .filter(|&l| l <= MAX_RUNS)
                    .ok_or_else(|| {
                        fail(
                            "axes",
                            format!("more than {MAX_RUNS} runs: split the campaign"),
                        )
                    })?;
            }
        }
        let mut campaign = Self {
            path: path.to_path_buf(),
            text: text.to_string(),
            name: f.name,
            seed: f.seed,
            tolerance: f.tolerance,
            base,
            base_path,
            base_written: PathBuf::from(&f.scenario),
            set,
            axes,
            draws,
            len,
        };
        campaign.scale_draws();
        // The first run must be a valid scenario: most mistakes show there.
        campaign.scenario(0).map_err(|e| ScenarioError {
            message: format!(
                "run 0 of {} ({}): {}",
                campaign.path.display(),
                campaign.set_args(0).join(" "),
                e.message
            ),
            ..e
        })?;
        Ok(campaign)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a campaign has at least one run.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The campaign file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Its text (what a worker on another machine rebuilds it from).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The base scenario with `[set]` applied, and the base scenario's file.
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    pub fn base_path(&self) -> &Path {
        &self.base_path
    }

    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// `tolerance = …` (rad), if set.
    pub fn tolerance(&self) -> Option<f64> {
        self.tolerance
    }

    /// The scenario seed of run `index`: from the campaign seed and the index only.
    pub fn run_seed(&self, index: usize) -> u64 {
        // 63 bits: a TOML integer is an i64.
        splitmix64(self.seed ^ splitmix64(index as u64)) >> 1
    }

    /// Every change run `index` makes to the base scenario, in order: `[set]`, the run's
    /// seed, then each axis's level.
    pub fn overrides(&self, index: usize) -> Overrides {
        let mut out = self.set.clone();
        out.extend(self.own_overrides(index));
        out
    }

    /// Run `index`'s changes after `[set]` (already in the base): its seed, then each axis's
    /// level.
    fn own_overrides(&self, index: usize) -> Overrides {
        assert!(index < self.len, "run {index} of {}", self.len);
        let mut out = vec![("seed".into(), integer(self.run_seed(index)))];
        let (levels, draw) = self.coordinates(index);
        let mut sampled = 0;
        for (axis, level) in self.axes.iter().zip(levels) {
            match &axis.levels {
                Levels::Discrete(l) => out.extend(l[level].1.iter().cloned()),
                Levels::Sampled { key, .. } => {
                    out.push((key.clone(), toml::Value::Float(self.draws[draw][sampled])));
                    sampled += 1;
                }
            }
        }
        out
    }

    /// Run `index`'s value of each axis (a case's or gain set's label), as written in the
    /// results table.
    pub fn labels(&self, index: usize) -> Vec<String> {
        let (levels, draw) = self.coordinates(index);
        let mut sampled = 0;
        self.axes
            .iter()
            .zip(levels)
            .map(|(axis, level)| match &axis.levels {
                Levels::Discrete(l) => l[level].0.clone(),
                Levels::Sampled { .. } => {
                    sampled += 1;
                    format!("{:?}", self.draws[draw][sampled - 1])
                }
            })
            .collect()
    }

    /// [`Campaign::overrides`] as `KEY=VALUE` arguments for `sbfc run BASE --set …`.
    pub fn set_args(&self, index: usize) -> Vec<String> {
        self.overrides(index)
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect()
    }

    /// The scenario of run `index`.
    pub fn scenario(&self, index: usize) -> Result<Scenario, ScenarioError> {
        let mut s = self.base.clone();
        s.set_many(self.own_overrides(index))?;
        Ok(s)
    }

    /// The results table's columns.
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = ["id", "seed", "status"].map(String::from).to_vec();
        h.extend(self.axes.iter().map(|a| a.name.clone()));
        h.extend(["cost", "t_stop"].map(String::from));
        for p in &self.base.file().phases {
            for m in PHASE_METRICS {
                h.push(format!("{}.{m}", p.name));
            }
        }
        h.extend((1..=self.base.file().faults.len()).map(|k| format!("recovery{k}")));
        h.push("error".into());
        h
    }

    /// Runs run `index` and returns its row ([`Campaign::header`]'s fields, unquoted). A run
    /// that cannot be built or fails is a row with status `error` and the message: it would
    /// fail the same way every time, so it is recorded, not retried.
    pub fn run(&self, index: usize) -> Vec<String> {
        self.run_many(&[index]).pop().expect("one row")
    }

    /// How many runs to give [`Campaign::run_many`] at a time: the batched simulator's lanes
    /// per chunk on this CPU (docs/batch.md).
    pub fn batch_size(&self) -> usize {
        sbfc::sim::batch::Width::from_env().lanes()
    }

    /// [`Campaign::run`] for each of `indices`, the rows in that order: the runs that can share
    /// the batched simulator run in lock-step (docs/batch.md, "Campaigns"), with the rows
    /// `run` gives one by one.
    pub fn run_many(&self, indices: &[usize]) -> Vec<Vec<String>> {
        let scenarios: Vec<Result<Scenario, String>> = indices
            .iter()
            .map(|&i| {
                self.scenario(i).map_err(|e| {
                    let file = if e.file == self.base_path {
                        self.base_written.clone()
                    } else {
                        e.file
                    };
                    ScenarioError { file, ..e }.to_string()
                })
            })
            .collect();
        let built: Vec<&Scenario> = scenarios.iter().filter_map(|s| s.as_ref().ok()).collect();
        let mut reports = Scenario::run_batch(&built).into_iter();
        indices
            .iter()
            .zip(&scenarios)
            .map(|(&i, s)| {
                let result = match s {
                    Ok(_) => reports
                        .next()
                        .expect("a report per scenario")
                        .map_err(|e| e.to_string()),
                    Err(message) => Err(message.clone()),
                };
                self.row(i, result)
            })
            .collect()
    }

    /// The row of run `index` from how it ended.
    fn row(&self, index: usize, result: Result<Report, String>) -> Vec<String> {
        let mut row = vec![index.to_string(), self.run_seed(index).to_string()];
        let labels = self.labels(index);
        let phases = &self.base.file().phases;
        let faults = self.base.file().faults.len();
        let blank = 2 + phases.len() * PHASE_METRICS.len() + faults;
        let report = match result {
            Ok(r) => r,
            Err(message) => {
                row.push("error".into());
                row.extend(labels);
                row.extend(std::iter::repeat_n(String::new(), blank));
                row.push(message);
                return row;
            }
        };
        let s = &report.summary;
        row.push(s.status.as_str().into());
        row.extend(labels);
        row.push(number(s.cost.value));
        row.push(number(s.t_stop));
        for p in phases {
            match s.phases.iter().find(|m| m.name == p.name) {
                Some(m) => row.extend([
                    number(m.tracking_error),
                    m.tracking_speed.map(number).unwrap_or_default(),
                    number(m.rms_e1),
                    number(m.peak_torque),
                    number(m.saturated_fraction),
                ]),
                None => row.extend(std::iter::repeat_n(String::new(), PHASE_METRICS.len())),
            }
        }
        for k in 0..faults {
            let r = s.recoveries.get(k).and_then(|r| r.recovery_time);
            row.push(r.map(number).unwrap_or_default());
        }
        row.push(String::new());
        row
    }

    /// The level of each axis (0 for a sampled one) and the draw of run `index`: the draws
    /// fastest, then the axes, the last fastest.
    fn coordinates(&self, index: usize) -> (Vec<usize>, usize) {
        let draw = index % self.draws.len();
        let mut rest = index / self.draws.len();
        let mut levels = vec![0; self.axes.len()];
        for (j, a) in self.axes.iter().enumerate().rev() {
            if let Levels::Discrete(l) = &a.levels {
                levels[j] = rest % l.len();
                rest /= l.len();
            }
        }
        (levels, draw)
    }
}

/// Per phase, the metrics of the results table (docs/metrics.md).
pub const PHASE_METRICS: [&str; 5] = [
    "tracking_error",
    "tracking_speed",
    "rms_e1",
    "peak_torque",
    "saturated_fraction",
];

/// Columns that are not axes.
const RESERVED: [&str; 6] = ["id", "seed", "status", "cost", "t_stop", "error"];

/// A number as the table writes it: shortest round-trip, empty if not finite (CSV has no inf).
fn number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else {
        String::new()
    }
}

fn integer(v: u64) -> toml::Value {
    toml::Value::Integer(i64::try_from(v).unwrap_or(i64::MAX))
}

/// One CSV line of `fields` (quoted where needed), without the newline.
pub fn csv_line(fields: &[String]) -> String {
    let mut line = String::new();
    for (i, f) in fields.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        if f.contains([',', '"', '\n', '\r']) {
            line.push('"');
            line.push_str(&f.replace('"', "\"\""));
            line.push('"');
        } else {
            line.push_str(f);
        }
    }
    line
}

/// SplitMix64 (Steele, Lea, Flood 2014): a seed per run from the campaign seed and its index.
pub(crate) fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// `table` as dotted keys (`[set] simulation.duration = 10` is `"simulation.duration" = 10`).
fn flatten(prefix: &str, table: &toml::Table, out: &mut Overrides) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => flatten(&key, t, out),
            v => out.push((key, v.clone())),
        }
    }
}

/// An axis of the file, checked.
fn axis(
    a: &AxisFile,
    at: &str,
    dir: &Path,
    base: &Scenario,
    fail: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<Axis, ScenarioError> {
    let kinds = [
        a.values.is_some(),
        a.grid.is_some(),
        a.cases.is_some(),
        a.gains.is_some(),
        a.uniform.is_some(),
        a.log_uniform.is_some(),
    ];
    if kinds.iter().filter(|&&k| k).count() != 1 {
        return Err(fail(
            at,
            "expected exactly one of values, grid, cases, gains, uniform, log_uniform".into(),
        ));
    }
    let key = || {
        a.key.clone().ok_or_else(|| {
            fail(
                &format!("{at}.key"),
                "missing: the scenario key it varies".into(),
            )
        })
    };
    let name = |default: String| a.name.clone().unwrap_or(default);
    let single = |key: &str, v: toml::Value| vec![(key.to_string(), v)];
    let levels = if let Some(values) = &a.values {
        let key = key()?;
        if values.is_empty() {
            return Err(fail(
                &format!("{at}.values"),
                "expected at least one value".into(),
            ));
        }
        let levels = values
            .iter()
            .map(|v| (label(v), single(&key, v.clone())))
            .collect();
        return Ok(Axis {
            name: name(key),
            levels: Levels::Discrete(levels),
        });
    } else if let Some((from, to, count)) = a.grid {
        let key = key()?;
        if !(from.is_finite() && to.is_finite()) || count == 0 || count > MAX_RUNS {
            return Err(fail(
                &format!("{at}.grid"),
                format!(
                    "expected [from, to, count] with finite ends and count ≥ 1, got [{from}, {to}, {count}]"
                ),
            ));
        }
        let levels = (0..count)
            .map(|i| {
                let v = if count == 1 {
                    from
                } else {
                    from + (to - from) * i as f64 / (count - 1) as f64
                };
                (format!("{v:?}"), single(&key, toml::Value::Float(v)))
            })
            .collect();
        return Ok(Axis {
            name: name(key),
            levels: Levels::Discrete(levels),
        });
    } else if let Some(cases) = &a.cases {
        if cases.is_empty() {
            return Err(fail(
                &format!("{at}.cases"),
                "expected at least one case".into(),
            ));
        }
        let levels = cases
            .iter()
            .map(|c| {
                let mut o = Vec::new();
                flatten("", &c.set, &mut o);
                (c.label.clone(), o)
            })
            .collect();
        Levels::Discrete(levels)
    } else if let Some(file) = &a.gains {
        Levels::Discrete(gain_sets(
            &dir.join(file),
            base,
            &format!("{at}.gains"),
            fail,
        )?)
    } else {
        let ((low, high), log) = match (a.uniform, a.log_uniform) {
            (Some(r), _) => (r, false),
            (_, Some(r)) => (r, true),
            _ => unreachable!("one kind, checked above"),
        };
        let which = if log { "log_uniform" } else { "uniform" };
        if !(low.is_finite() && high.is_finite() && low <= high && (!log || low > 0.0)) {
            return Err(fail(
                &format!("{at}.{which}"),
                format!(
                    "expected [low, high] with low ≤ high{}, got [{low}, {high}]",
                    if log { " and low > 0" } else { "" }
                ),
            ));
        }
        let key = key()?;
        return Ok(Axis {
            name: name(key.clone()),
            levels: Levels::Sampled {
                key,
                low,
                high,
                log,
            },
        });
    };
    if a.key.is_some() {
        return Err(fail(
            &format!("{at}.key"),
            "cases and gain sets name their own keys; remove `key`".into(),
        ));
    }
    let name = a.name.clone().ok_or_else(|| {
        fail(
            &format!("{at}.name"),
            "missing: the column of this axis".into(),
        )
    })?;
    Ok(Axis { name, levels })
}

/// A value's label in the results table: strings bare, other values as TOML writes them.
fn label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => format!("{f:?}"),
        v => v.to_string(),
    }
}

/// The gain sets of a file: `[sets.NAME]` tables of gains, with an optional `kind` (the
/// controller they are for; default the base scenario's).
fn gain_sets(
    file: &Path,
    base: &Scenario,
    at: &str,
    fail: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<Vec<(String, Overrides)>, ScenarioError> {
    let text = read_text(file, MAX_SCENARIO_BYTES, "gains file")?;
    let table: toml::Table = parse(file, &text)?;
    let sets = match table.get("sets") {
        Some(toml::Value::Table(t)) if !t.is_empty() && table.len() == 1 => t,
        _ => {
            return Err(fail(
                at,
                format!(
                    "{}: expected `[sets.NAME]` tables of gains and nothing else",
                    file.display()
                ),
            ));
        }
    };
    let base_kind = base.file().controller.kind;
    let mut levels = Vec::new();
    for (name, set) in sets {
        let toml::Value::Table(set) = set else {
            return Err(fail(
                at,
                format!("{}: sets.{name}: expected a table of gains", file.display()),
            ));
        };
        let kind = match set.get("kind") {
            None => base_kind,
            Some(toml::Value::String(k)) => k.parse().map_err(|e: String| {
                fail(at, format!("{}: sets.{name}.kind: {e}", file.display()))
            })?,
            Some(v) => {
                return Err(fail(
                    at,
                    format!(
                        "{}: sets.{name}.kind: expected a controller name, got {v}",
                        file.display()
                    ),
                ));
            }
        };
        let table = match kind {
            crate::ControllerKind::Sbfc => "gains",
            k => k.name(),
        };
        let mut o = Vec::new();
        if kind != base_kind || set.contains_key("kind") {
            o.push((
                "controller.kind".to_string(),
                toml::Value::String(kind.name().into()),
            ));
        }
        for (g, v) in set.iter().filter(|(g, _)| g.as_str() != "kind") {
            o.push((format!("controller.{table}.{g}"), v.clone()));
        }
        levels.push((name.clone(), o));
    }
    Ok(levels)
}

/// `count` draws of `n` sampled axes in `[0, 1)`, seeded by the campaign seed.
fn draw(s: &SamplingFile, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let count = s.count;
    let mut u: Vec<Vec<f64>> = (0..count).map(|_| vec![0.0; n]).collect();
    for j in 0..n {
        match s.method {
            Method::Uniform => {
                for row in u.iter_mut() {
                    row[j] = rng.random::<f64>();
                }
            }
            Method::Lhs => {
                // Fisher–Yates: a random stratum per draw, each stratum once.
                let mut strata: Vec<usize> = (0..count).collect();
                for i in (1..count).rev() {
                    strata.swap(i, rng.random_range(0..=i));
                }
                for (row, k) in u.iter_mut().zip(strata) {
                    row[j] = (k as f64 + rng.random::<f64>()) / count as f64;
                }
            }
        }
    }
    u
}

impl Campaign {
    /// The sampled axes' values of every draw, from the unit draws.
    fn scale_draws(&mut self) {
        let ranges: Vec<(f64, f64, bool)> = self
            .axes
            .iter()
            .filter_map(|a| match a.levels {
                Levels::Sampled { low, high, log, .. } => Some((low, high, log)),
                Levels::Discrete(_) => None,
            })
            .collect();
        for row in &mut self.draws {
            for (u, &(low, high, log)) in row.iter_mut().zip(&ranges) {
                *u = if log {
                    (low.ln() + (high.ln() - low.ln()) * *u).exp()
                } else {
                    low + (high - low) * *u
                };
            }
        }
    }
}

/// `DIR/journal.csv`: every finished run's row, appended as it finishes, and `DIR/results.csv`,
/// the table sorted by run id, written whole once every run is done (docs/campaigns.md).
#[derive(Debug)]
pub struct Journal {
    dir: PathBuf,
    file: File,
    done: BTreeSet<usize>,
    len: usize,
}

impl Journal {
    /// Opens `dir` for `campaign`: creates it, or resumes it (the rows already there count as
    /// done; a partial last line, from a kill, is cut off). A folder holding another campaign
    /// is an error.
    pub fn open(dir: &Path, campaign: &Campaign) -> Result<Self, String> {
        let io = |what: &str, e: io::Error| format!("{}: {what}: {e}", dir.display());
        fs::create_dir_all(dir).map_err(|e| io("cannot create", e))?;
        let copy = dir.join("campaign.toml");
        match fs::read_to_string(&copy) {
            Ok(text) if text == campaign.text() => {}
            Ok(_) => {
                return Err(format!(
                    "{} holds another campaign (its campaign.toml differs from {}); choose another --out",
                    dir.display(),
                    campaign.path().display()
                ));
            }
            Err(_) => write_whole(&copy, campaign.text()).map_err(|e| io("campaign.toml", e))?,
        }
        // Where the copy came from: its relative paths (the base scenario, gain files) are
        // relative to that file, not to the copy (the report re-runs runs from it).
        let source = fs::canonicalize(campaign.path()).unwrap_or_else(|_| campaign.path().into());
        let record = serde_json::json!({ "campaign": source, "runs": campaign.len() });
        write_whole(&dir.join("campaign.json"), &format!("{record:#}\n"))
            .map_err(|e| io("campaign.json", e))?;
        let header = csv_line(&campaign.header());
        let path = dir.join("journal.csv");
        let mut done = BTreeSet::new();
        let mut keep = 0;
        if let Ok(text) = fs::read_to_string(&path) {
            let mut lines = text.split_inclusive('\n');
            match lines.next() {
                Some(h) if h.trim_end_matches('\n') == header => keep = h.len(),
                Some(h) if h.ends_with('\n') => {
                    return Err(format!(
                        "{}: its columns are not this campaign's; choose another --out",
                        path.display()
                    ));
                }
                _ => {}
            }
            if keep > 0 {
                for line in lines.filter(|l| l.ends_with('\n')) {
                    let id = line.split(',').next().and_then(|f| f.parse::<usize>().ok());
                    match id {
                        Some(id) if id < campaign.len() && done.insert(id) => keep += line.len(),
                        _ => break,
                    }
                }
            }
        }
        let mut file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|e| io("journal.csv", e))?;
        // Cut what is not a whole row (a kill during a write) and go on after the last one.
        file.set_len(keep as u64)
            .map_err(|e| io("journal.csv", e))?;
        if keep == 0 {
            file.write_all(format!("{header}\n").as_bytes())
                .map_err(|e| io("journal.csv", e))?;
        }
        use std::io::Seek;
        file.seek(io::SeekFrom::End(0))
            .map_err(|e| io("journal.csv", e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            file,
            done,
            len: campaign.len(),
        })
    }

    /// The ids of the runs already in the journal.
    pub fn done(&self) -> &BTreeSet<usize> {
        &self.done
    }

    /// The runs still to do, in id order.
    pub fn pending(&self) -> Vec<usize> {
        (0..self.len).filter(|i| !self.done.contains(i)).collect()
    }

    /// Appends a row (a [`csv_line`] of [`Campaign::run`]'s fields). A row of a run already
    /// done is dropped (false): every run is in the table exactly once.
    pub fn append(&mut self, line: &str) -> io::Result<bool> {
        let id = line
            .split(',')
            .next()
            .and_then(|f| f.parse::<usize>().ok())
            .filter(|&id| id < self.len)
            .ok_or_else(|| io::Error::other(format!("not a row of this campaign: {line:.40}")))?;
        if self.done.contains(&id) {
            return Ok(false);
        }
        // One write per row, so that a kill leaves whole rows and at most one partial line.
        self.file.write_all(format!("{line}\n").as_bytes())?;
        self.done.insert(id);
        Ok(true)
    }

    /// Whether every run is in the journal.
    pub fn is_complete(&self) -> bool {
        self.done.len() == self.len
    }

    /// Writes `DIR/results.csv`: the journal's rows sorted by id, whole or not at all.
    pub fn finish(&mut self) -> Result<PathBuf, String> {
        if !self.is_complete() {
            return Err(format!(
                "{} of {} runs done: the table is written when every run is",
                self.done.len(),
                self.len
            ));
        }
        self.file.sync_all().map_err(|e| e.to_string())?;
        let journal = self.dir.join("journal.csv");
        let text =
            fs::read_to_string(&journal).map_err(|e| format!("{}: {e}", journal.display()))?;
        let mut lines = text.lines();
        let header = lines.next().unwrap_or_default();
        let mut rows: Vec<(usize, &str)> = lines
            .filter_map(|l| Some((l.split(',').next()?.parse().ok()?, l)))
            .collect();
        rows.sort_by_key(|r| r.0);
        rows.dedup_by_key(|r| r.0);
        let mut out = String::with_capacity(text.len());
        out.push_str(header);
        out.push('\n');
        for (_, l) in rows {
            out.push_str(l);
            out.push('\n');
        }
        let path = self.dir.join("results.csv");
        write_whole(&path, &out).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(path)
    }
}

/// `text` into `path` through a temporary file and a rename: whole or not at all.
fn write_whole(path: &Path, text: &str) -> io::Result<()> {
    let tmp = path.with_extension(format!("{}.partial", std::process::id()));
    let mut f = File::create(&tmp)?;
    f.write_all(text.as_bytes())?;
    f.sync_all()?;
    fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Campaign {
        Campaign::from_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../campaigns/small.toml"
        ))
        .unwrap()
    }

    /// `campaigns/small.toml` with its body after the base lines replaced by `axes`.
    fn with_axes(axes: &str) -> Result<Campaign, ScenarioError> {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../campaigns");
        let text = format!(
            "name = \"t\"\nscenario = \"../scenarios/cdc2024.toml\"\n[set]\n\"simulation.duration\" = 0.2\n\"metrics.cost_window\" = [0.0, 0.2]\n{axes}"
        );
        Campaign::from_toml(&text, Path::new(dir).join("t.toml"))
    }

    #[test]
    fn runs_in_lock_step_give_the_rows_of_runs_one_by_one() {
        // SBFC with two gain sets and PD, faults on either joint, drawn onsets: the SBFC runs
        // of one gain set share batches, PD runs alone.
        let c = small();
        let all: Vec<usize> = (0..c.len()).collect();
        let alone: Vec<Vec<String>> = all.iter().map(|&i| c.run(i)).collect();
        assert_eq!(c.run_many(&all), alone);
        let odd: Vec<usize> = all.iter().copied().filter(|i| i % 2 == 1).rev().collect();
        let rows: Vec<Vec<String>> = odd.iter().map(|&i| alone[i].clone()).collect();
        assert_eq!(c.run_many(&odd), rows);
    }

    #[test]
    fn runs_are_the_product_of_the_axes_times_the_draws() {
        let c = small();
        assert_eq!(c.len(), 2 * 2 * 2 * 3);
        // The draws fastest, then the last axis.
        assert_eq!(c.labels(0)[..3], ["pd_gravity", "1", "incipient"]);
        assert_eq!(c.labels(3)[..3], ["pd_gravity", "1", "stuck"]);
        assert_eq!(c.labels(6)[..3], ["pd_gravity", "2", "incipient"]);
        assert_eq!(c.labels(12)[..3], ["sbfc_paper", "1", "incipient"]);
        assert_eq!(c.labels(0)[3], c.labels(3)[3], "the same draw");
        let o = c.overrides(23);
        assert!(o.contains(&("faults[0].joint".into(), toml::Value::Integer(2))));
        assert!(o.contains(&("faults[0].t_sat".into(), toml::Value::Float(10.0))));
        assert!(o.contains(&("controller.gains.delta1".into(), toml::Value::Float(62.0))));
        let s = c.scenario(23).unwrap();
        assert_eq!(s.file().controller.kind, crate::ControllerKind::Sbfc);
        assert_eq!(s.file().faults[0].t_sat.0, 10.0);
        assert_eq!(
            c.scenario(0).unwrap().file().controller.kind.name(),
            "pd_gravity"
        );
    }

    #[test]
    fn latin_hypercube_draws_each_stratum_once() {
        let c = with_axes(
            "[[axes]]\nkey = \"faults[0].start\"\nuniform = [2.0, 4.0]\n\
             [[axes]]\nkey = \"faults[0].gamma\"\nlog_uniform = [0.1, 1000.0]\n\
             [sampling]\ncount = 10\n",
        )
        .unwrap();
        assert_eq!(c.len(), 10);
        let mut start: Vec<usize> = (0..10)
            .map(|i| ((c.labels(i)[0].parse::<f64>().unwrap() - 2.0) / 0.2) as usize)
            .collect();
        let mut gamma: Vec<usize> = (0..10)
            .map(|i| ((c.labels(i)[1].parse::<f64>().unwrap().log10() + 1.0) / 0.4) as usize)
            .collect();
        start.sort();
        gamma.sort();
        assert_eq!(start, (0..10).collect::<Vec<_>>());
        assert_eq!(gamma, (0..10).collect::<Vec<_>>());
    }

    #[test]
    fn a_grid_is_an_inclusive_linspace() {
        let c =
            with_axes("[[axes]]\nkey = \"faults[0].epsilon_max\"\ngrid = [0.1, 0.9, 5]\n").unwrap();
        let labels: Vec<String> = (0..5).map(|i| c.labels(i)[0].clone()).collect();
        assert_eq!(
            labels,
            [
                "0.1",
                "0.30000000000000004",
                "0.5",
                "0.7000000000000001",
                "0.9"
            ]
        );
        assert_eq!(c.header()[3], "faults[0].epsilon_max");
    }

    #[test]
    fn bad_axes_name_the_axis_and_what_was_expected() {
        for (axes, key, message) in [
            (
                "[[axes]]\nkey = \"seed\"\nvalues = [1]\ngrid = [0.0, 1.0, 2]\n",
                "axes[0]",
                "exactly one of",
            ),
            (
                "[[axes]]\nkey = \"faults[0].start\"\nuniform = [1.0, 2.0]\n",
                "sampling",
                "missing",
            ),
            ("[[axes]]\nvalues = [1]\n", "axes[0].key", "missing"),
            (
                "[[axes]]\nkey = \"faults[0].start\"\nuniform = [3.0, 2.0]\n[sampling]\ncount = 2\n",
                "axes[0].uniform",
                "low ≤ high",
            ),
            (
                "[[axes]]\nname = \"id\"\nkey = \"seed\"\nvalues = [1]\n",
                "axes[0].name",
                "already a column",
            ),
            (
                "[[axes]]\nname = \"k\"\ncases = [{ label = \"a\", set = { \"faults[0].gamma\" = -1.0 } }]\n",
                "gamma",
                "run 0 of",
            ),
            (
                "[[axes]]\nkey = \"faults[0].epsilon_max\"\nvalues = [0.1]\n[sampling]\ncount = 2\n",
                "sampling",
                "no sampled axis",
            ),
        ] {
            let e = with_axes(axes).unwrap_err();
            assert!(e.key.contains(key), "{axes}: {e}");
            assert!(e.to_string().contains(message), "{axes}: {e}");
        }
    }

    #[test]
    fn csv_fields_with_commas_or_quotes_are_quoted() {
        let f = ["1", "a,b", "say \"x\"", ""].map(String::from);
        assert_eq!(csv_line(&f), "1,\"a,b\",\"say \"\"x\"\"\",");
    }

    #[test]
    fn a_journal_resumes_drops_a_partial_row_and_keeps_each_run_once() {
        let c = small();
        let dir = std::env::temp_dir().join(format!("sbfc-journal-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let mut j = Journal::open(&dir, &c).unwrap();
        let rows: Vec<String> = [5, 0, 3].iter().map(|&i| csv_line(&c.run(i))).collect();
        for r in &rows {
            assert!(j.append(r).unwrap());
        }
        assert!(!j.append(&rows[0]).unwrap(), "a run already done");
        drop(j);
        // A kill in the middle of a write.
        let mut f = OpenOptions::new()
            .append(true)
            .open(dir.join("journal.csv"))
            .unwrap();
        f.write_all(b"7,12345,compl").unwrap();
        drop(f);
        let mut j = Journal::open(&dir, &c).unwrap();
        assert_eq!(j.done().iter().copied().collect::<Vec<_>>(), [0, 3, 5]);
        assert_eq!(j.pending().len(), 21);
        assert!(j.finish().is_err(), "not every run is done");
        for i in j.pending() {
            j.append(&csv_line(&c.run(i))).unwrap();
        }
        let table = fs::read_to_string(j.finish().unwrap()).unwrap();
        let ids: Vec<&str> = table
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(ids, (0..24).map(|i| i.to_string()).collect::<Vec<_>>());
        assert!(!table.contains("12345,compl"));
        // Another campaign in the same folder is refused.
        let other =
            with_axes("[[axes]]\nkey = \"faults[0].epsilon_max\"\nvalues = [0.1, 0.2]\n").unwrap();
        assert!(
            Journal::open(&dir, &other)
                .unwrap_err()
                .contains("another campaign")
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}
