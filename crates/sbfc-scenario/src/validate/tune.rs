//! `[tune]` → the tuning settings: the optimizer, its budget, the cost and the search box
//! (both modes), and the library's online settings.

use sbfc::autotune::{OnlineSettings, OnlineStrategy, RolloutModel, Start};
use sbfc::sim::metrics::CostKind;
use sbfc::sim::summary::Evaluation;
use sbfc::tune::{Algorithm, Optimizer};

use super::{Context, samples_in};
use crate::ScenarioError;
use crate::file::{ModelKind, StartKind, StrategyKind, TuneMode, TuneSection};
use crate::limits::{MAX_GENERATIONS, MAX_POPULATION};
use crate::setup::{OnlineSetup, TuneSetup};

pub(crate) fn tune(
    cx: &Context<'_>,
    t: &TuneSection,
    evaluation: &Evaluation,
    dt: f64,
    seed: u64,
    defaults: &[(&str, f64, f64)],
) -> Result<TuneSetup, ScenarioError> {
    let online = t.mode == TuneMode::Online;
    let algorithm = t.algorithm;
    let population = t.population.unwrap_or(20);
    if !(2..=MAX_POPULATION).contains(&population) {
        return Err(cx.fail(
            "tune",
            "population",
            format!(
                "expected at least 2 and at most {MAX_POPULATION} candidates, got {population}"
            ),
        ));
    }
    for (key, v) in [
        ("generations", t.generations),
        ("evaluations", t.evaluations),
        ("stall", t.stall),
        ("updates", t.updates),
    ] {
        if v == Some(0) {
            return Err(cx.fail("tune", key, "expected a budget ≥ 1"));
        }
    }
    // Each generation is a row of the history, held in memory and in the checkpoint.
    let rows = t
        .generations
        .or(t.evaluations.map(|e| e / population as u64))
        .unwrap_or(0);
    if rows > MAX_GENERATIONS {
        let key = if t.generations.is_some() {
            "generations"
        } else {
            "evaluations"
        };
        return Err(cx.fail(
            "tune",
            key,
            format!(
                "a budget of {rows} generations, more than the {MAX_GENERATIONS} a tuning may \
                 have (each is a row of its history)"
            ),
        ));
    }
    let cost_window = match t.cost_window {
        Some(w) => super::window(cx, "tune", "cost_window", w)?,
        None => evaluation.cost_window,
    };
    let episode = t.episode.map_or(cost_window.1, |e| e.0);
    if episode < cost_window.1 {
        return Err(cx.fail(
            "tune",
            "episode",
            format!(
                "expected an episode of at least the cost window's end ({} s), got {episode}",
                cost_window.1
            ),
        ));
    }
    let steps = (episode / dt).round() as u64;
    if samples_in(dt, steps, cost_window) == 0 {
        return Err(cx.fail(
            "tune",
            "cost_window",
            format!(
                "[{}, {}) s holds no sample of an episode of {episode} s at dt = {dt} s: every \
                 candidate's J would be +∞",
                cost_window.0, cost_window.1
            ),
        ));
    }
    if let Some(unknown) = t
        .bounds
        .keys()
        .find(|k| !defaults.iter().any(|(n, ..)| n == k))
    {
        return Err(cx.fail(
            "tune.bounds",
            unknown,
            format!(
                "unknown gain, expected one of {:?}",
                defaults.iter().map(|b| b.0).collect::<Vec<_>>()
            ),
        ));
    }
    let mut bounds = Vec::new();
    for &(name, lo, hi) in defaults {
        let (lo, hi) = t.bounds.get(name).map_or((lo, hi), |[a, b]| (a.0, b.0));
        if lo > hi {
            return Err(cx.fail(
                "tune.bounds",
                name,
                format!("expected [lower, upper] with lower ≤ upper, got [{lo}, {hi}]"),
            ));
        }
        bounds.push((name.to_string(), lo, hi));
    }
    let cost = t.cost.unwrap_or(evaluation.cost);
    let online = if online {
        Some(online_setup(cx, t, algorithm, seed, cost, &bounds)?)
    } else {
        None
    };
    Ok(TuneSetup {
        online,
        algorithm,
        population,
        // Without any budget: 30 generations.
        generations: t.generations.or(if t.evaluations.is_none() {
            Some(30)
        } else {
            None
        }),
        evaluations: t.evaluations,
        stall: t.stall,
        target: t.target.map(|v| v.0),
        episode,
        cost,
        cost_window,
        include_start: t.include_scenario_gains,
        bounds,
    })
}

/// The online keys of `[tune]` as the library's settings.
fn online_setup(
    cx: &Context<'_>,
    t: &TuneSection,
    algorithm: Algorithm,
    seed: u64,
    cost: CostKind,
    bounds: &[(String, f64, f64)],
) -> Result<OnlineSetup, ScenarioError> {
    let model = match t.model {
        ModelKind::Estimated => RolloutModel::Estimated { memory: t.memory.0 },
        ModelKind::Nominal => RolloutModel::Nominal,
        ModelKind::Oracle => RolloutModel::Oracle,
    };
    let strategy = match t.strategy {
        StrategyKind::Live => OnlineStrategy::Live { window: t.window.0 },
        StrategyKind::Lookahead => OnlineStrategy::Lookahead {
            period: t.period.0,
            horizon: t.horizon.0,
            model,
        },
    };
    let start = match t.start {
        StartKind::Scenario => Start::Base,
        StartKind::Random => Start::Random,
    };
    let mut s = OnlineSettings::new(strategy, bounds.iter().map(|b| (b.1, b.2)).collect());
    s.algorithm = algorithm;
    if let Some(p) = t.population {
        s.population = p;
    }
    if s.population < algorithm.min_population() {
        return Err(cx.fail(
            "tune",
            "population",
            format!(
                "{algorithm} needs at least {} candidates, got {}",
                algorithm.min_population(),
                s.population
            ),
        ));
    }
    s.seed = seed;
    s.cost = cost;
    s.start = start;
    s.margin = t.margin.0;
    s.local = t.local.0;
    s.spread = t.spread.0;
    s.score_from = t.score_from.0;
    s.stall = (t.idle_after.0 > 0.0).then_some(t.idle_after.0);
    s.rearm = (t.rearm.0 > 0.0).then_some(t.rearm.0);
    if let Some(w) = t.watch_window {
        s.watch_window = w.0;
    }
    s.trust = t.trust.0;
    s.guard = t.guard.0;
    s.max_updates = t.updates;
    s.tune_until = t.until.map(|v| v.0);
    Ok(OnlineSetup {
        settings: s,
        model_mass_scale: t.model_mass_scale.0,
    })
}
