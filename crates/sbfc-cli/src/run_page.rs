//! `index.html`: the one page to open after `sbfc run` — the run's status, the per-phase table,
//! the recoveries, the arm moving (animation.html) and every figure of the run, each from its
//! file beside the page.

use std::fmt::Write as _;

use sbfc::sim::summary::Summary;
use sbfc_scenario::Scenario;

/// The figures of a run, in reading order, with what each shows.
const FIGURES: [(&str, &str); 5] = [
    ("joints.png", "joint positions against the reference"),
    (
        "tracking_error.png",
        "tracking error ‖e1‖∞, with the phases and fault onsets",
    ),
    (
        "torques.png",
        "commanded and applied torques with their bounds",
    ),
    ("faults.png", "fault levels ε(t) (the paper's Fig. 2)"),
    ("adaptation.png", "the adaptive estimates φ̂1, φ̂2"),
];

/// The page; `has` says whether a figure file is written beside it.
pub fn page(scenario: &Scenario, summary: &Summary, has: impl Fn(&str) -> bool) -> String {
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{name}: sbfc run</title>\n\
         <style>body{{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;margin:1.5em auto;max-width:1200px;color:#222}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:.3em .7em;text-align:right}}\
         th:first-child,td:first-child{{text-align:left}}img{{max-width:100%;border:1px solid #eee}}\
         iframe{{width:100%;height:700px;border:1px solid #ccc;box-sizing:border-box}}figure{{margin:1em 0}}</style></head><body>\n\
         <h1>{name}</h1>\n<p>{description}</p>\n<p>Status: <b>{status}</b>, simulated [0, {t} s).</p>\n",
        name = esc(scenario.name()),
        description = esc(&scenario.file().description),
        status = summary.status.as_str(),
        t = summary.t_stop,
    );
    h += "<h2>Per phase</h2>\n<table><tr><th>phase</th><th>window (s)</th>\
          <th>tracking error (rad, ‖e1‖∞ over the last quarter)</th><th>tracking speed (s)</th>\
          <th>RMS ‖e1‖ (rad)</th><th>peak |S| (N·m)</th><th>saturated</th></tr>\n";
    for p in &summary.phases {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>[{}, {})</td><td>{:.3e}</td><td>{}</td><td>{:.3e}</td><td>{:.1}</td><td>{:.1} %</td></tr>",
            esc(&p.name),
            p.start,
            p.end,
            p.tracking_error,
            p.tracking_speed
                .map_or("not settled".into(), |s| format!("{s:.4}")),
            p.rms_e1,
            p.peak_torque,
            100.0 * p.saturated_fraction
        );
    }
    h += "</table>\n";
    // The per-joint figures, with `[metrics] per_joint` (docs/metrics.md, "Per joint").
    let blocks: Vec<(&str, &sbfc::sim::metrics::JointMetrics)> = summary
        .phases
        .iter()
        .filter_map(|p| Some((p.name.as_str(), p.joints.as_ref()?)))
        .chain(summary.joints.as_ref().map(|m| ("whole run", m)))
        .collect();
    if !blocks.is_empty() {
        h += "<h2>Per joint</h2>\n<table><tr><th>phase</th><th>joint</th><th>RMS e1 (rad)</th>\
              <th>max |e1| (rad)</th><th>RMS S (N·m)</th><th>energy ∫|S q̇| dt (J)</th>\
              <th>at a limit (s)</th><th>saturated samples</th></tr>\n";
        for (name, m) in blocks {
            for j in 0..m.rms_e1.len() {
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td>{}</td><td>{:.3e}</td><td>{:.3e}</td><td>{:.2}</td><td>{:.4}</td><td>{}</td><td>{}</td></tr>",
                    esc(name),
                    j + 1,
                    m.rms_e1[j],
                    m.max_e1[j],
                    m.rms_torque[j],
                    m.energy[j],
                    m.time_at_limit[j].map_or("–".into(), |t| format!("{t:.4}")),
                    m.saturated_samples[j]
                );
            }
        }
        h += "</table>\n";
    }
    if !summary.recoveries.is_empty() {
        h += "<h2>Faults</h2>\n<ul>\n";
        for (k, r) in summary.recoveries.iter().enumerate() {
            let _ = writeln!(
                h,
                "<li>fault {} on joint {} at {} s: {}</li>",
                k + 1,
                r.joint + 1,
                r.start,
                r.recovery_time.map_or("not recovered".into(), |t| format!(
                    "back within {:.2e} rad after {t:.4} s",
                    r.threshold
                ))
            );
        }
        h += "</ul>\n";
    }
    if has("animation.html") {
        h +=
            "<h2>The arm</h2>\n<iframe src=\"animation.html\" title=\"the arm moving\"></iframe>\n";
    }
    h += "<h2>Figures</h2>\n";
    for (file, what) in FIGURES.iter().filter(|(f, _)| has(f)) {
        let _ = writeln!(
            h,
            "<figure><img src=\"{file}\" alt=\"{what}\"><figcaption>{what}</figcaption></figure>"
        );
    }
    h += "<p>Data: <a href=\"timeseries.csv\">timeseries.csv</a>, <a href=\"summary.json\">summary.json</a> (docs/simulation.md).</p>\n</body></html>\n";
    h
}
