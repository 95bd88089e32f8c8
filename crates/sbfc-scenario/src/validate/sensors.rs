//! `[sensors]` and `[timing]` → what the controller measures (docs/sensors.md) and when its
//! commands reach the actuators (docs/simulation.md, "Timing"). Their seeds come from the
//! scenario's `seed`, each through its own SplitMix64 mix, so that the noise, the jitter and
//! the tuner draw unrelated numbers.

use std::f64::consts::TAU;

use sbfc::dynamics::JointKind;
use sbfc::sim::{JointSensor, Sensors, Timing, VelocitySource};

use super::Context;
use crate::ScenarioError;
use crate::campaign::splitmix64;
use crate::file::{ScenarioFile, SensorSection, VelocityKind};
use crate::setup::Robot;
use crate::values::{PerJoint, Positive};

/// `[sensors] cutoff` when `velocity = "difference"` leaves it out (Hz).
pub(crate) const DEFAULT_CUTOFF: f64 = 100.0;

/// The noise's seed: `splitmix64(seed ^ "sensors\0")` (the 8 ASCII bytes, big-endian).
pub(crate) fn sensor_seed(seed: u64) -> u64 {
    splitmix64(seed ^ u64::from_be_bytes(*b"sensors\0"))
}

/// The jitter's seed: `splitmix64(seed ^ "timing\0\0")`.
pub(crate) fn timing_seed(seed: u64) -> u64 {
    splitmix64(seed ^ u64::from_be_bytes(*b"timing\0\0"))
}

/// The resolved `[sensors]`: the cut-off in use recorded when the velocity comes from
/// differences.
pub(crate) fn resolve(s: &mut SensorSection) {
    if s.velocity == VelocityKind::Difference {
        s.cutoff.get_or_insert(Positive(DEFAULT_CUTOFF));
    }
}

/// `[sensors]` of `robot`: per joint the encoder quantum (`2π / counts_per_rev` for rotating
/// joints, `1 / counts_per_rev` for prismatic ones, counts per metre), noise and bias.
pub(crate) fn sensors(
    cx: &Context<'_>,
    file: &ScenarioFile,
    robot: &Robot,
) -> Result<Sensors, ScenarioError> {
    let s = &file.sensors;
    if s.is_ideal() {
        return Ok(Sensors::default());
    }
    let joints = robot.joints();
    let n = joints.len();
    let get = |key: &str, v: &Option<PerJoint>, expected: &str, ok: fn(f64) -> bool| {
        let v = match v {
            Some(v) => cx.per_joint("sensors", key, v, n)?,
            None => vec![0.0; n],
        };
        for (i, (x, j)) in v.iter().zip(joints).enumerate() {
            if !ok(*x) {
                return Err(cx.fail(
                    "sensors",
                    key,
                    format!(
                        "joint {} (`{}`): expected {expected}, got {x}",
                        i + 1,
                        j.name
                    ),
                ));
            }
        }
        Ok(v)
    };
    let non_negative = |v: f64| v >= 0.0;
    let counts = get(
        "counts_per_rev",
        &s.counts_per_rev,
        "a count ≥ 0 (0 = not quantised)",
        non_negative,
    )?;
    let noise_q = get(
        "noise_q",
        &s.noise_q,
        "a standard deviation ≥ 0",
        non_negative,
    )?;
    let noise_qd = get(
        "noise_qd",
        &s.noise_qd,
        "a standard deviation ≥ 0",
        non_negative,
    )?;
    let bias = get("bias", &s.bias, "a finite offset", f64::is_finite)?;
    let velocity = match s.velocity {
        VelocityKind::Sensor => {
            if s.cutoff.is_some() {
                cx.warn(
                    "sensors",
                    "cutoff",
                    "is only used with velocity = \"difference\" (a velocity sensor is not \
                     filtered)",
                );
            }
            VelocitySource::Sensor
        }
        VelocityKind::Difference => {
            if s.noise_qd.is_some() && noise_qd.iter().any(|&v| v > 0.0) {
                return Err(cx.fail(
                    "sensors",
                    "noise_qd",
                    "is the noise of a velocity sensor: with velocity = \"difference\" there is \
                     none (the noise of q reaches q̇ through the differences); leave it out",
                ));
            }
            let cutoff = s.cutoff.map_or(DEFAULT_CUTOFF, |c| c.0);
            let nyquist = 0.5 / (file.simulation.dt.0 * f64::from(file.simulation.control_every));
            if cutoff >= nyquist {
                cx.warn(
                    "sensors",
                    "cutoff",
                    format!(
                        "{cutoff} Hz is at or above the control rate's Nyquist frequency \
                         ({nyquist} Hz): the differences are barely filtered"
                    ),
                );
            }
            VelocitySource::Difference { cutoff }
        }
    };
    let sensors = Sensors {
        joints: (0..n)
            .map(|i| JointSensor {
                resolution: match (counts[i], joints[i].kind) {
                    (0.0, _) => 0.0,
                    (c, JointKind::Revolute | JointKind::Continuous) => TAU / c,
                    (c, JointKind::Prismatic) => 1.0 / c,
                },
                noise_q: noise_q[i],
                noise_qd: noise_qd[i],
                bias: bias[i],
            })
            .collect(),
        velocity,
        seed: sensor_seed(file.seed),
    };
    sensors
        .check(joints)
        .map_err(|e| cx.fail("sensors", "", e.to_string()))?;
    Ok(sensors)
}

/// `[timing]`: the delay in control periods and the jitter in plant steps.
pub(crate) fn timing(cx: &Context<'_>, file: &ScenarioFile) -> Result<Timing, ScenarioError> {
    let t = &file.timing;
    if t.is_ideal() {
        return Ok(Timing::default());
    }
    let sim = &file.simulation;
    let steps = (sim.duration.0 / sim.dt.0).round();
    let latency = f64::from(t.delay) * f64::from(sim.control_every);
    if latency >= steps {
        cx.warn(
            "timing",
            "delay",
            format!(
                "{} control periods = {latency} steps, the whole run ({steps} steps): no \
                 command reaches the actuators",
                t.delay
            ),
        );
    }
    Ok(Timing {
        delay: t.delay,
        jitter: t.jitter,
        seed: timing_seed(file.seed),
    })
}

#[cfg(test)]
mod tests {
    use crate::Scenario;

    const BASE: &str = "seed = 5\n[robot]\npreset = \"cdc2024\"\n[reference]\nkind = \
                        \"cdc2024\"\n[simulation]\nduration = 0.3\n";

    fn scenario(extra: &str) -> Result<Scenario, crate::ScenarioError> {
        Scenario::from_toml(&format!("{BASE}{extra}"), "sensors.toml")
    }

    fn error(extra: &str) -> String {
        scenario(extra).map(|_| ()).unwrap_err().to_string()
    }

    #[test]
    fn the_sections_build_the_tasks_sensors_and_timing() {
        let s = scenario(
            "[sensors]\ncounts_per_rev = [4096, 0]\nnoise_q = 1e-4\nbias = [0.01, -0.02]\n\
             velocity = \"difference\"\n[timing]\ndelay = 2\njitter = 3\n",
        )
        .unwrap();
        let task = &s.setup().task;
        let j = &task.sensors.joints;
        assert_eq!(j[0].resolution, std::f64::consts::TAU / 4096.0);
        assert_eq!(j[1].resolution, 0.0);
        assert_eq!((j[0].noise_q, j[1].noise_q), (1e-4, 1e-4));
        assert_eq!((j[0].bias, j[1].bias), (0.01, -0.02));
        assert_eq!(
            task.sensors.velocity,
            sbfc::sim::VelocitySource::Difference {
                cutoff: super::DEFAULT_CUTOFF
            }
        );
        assert_eq!((task.timing.delay, task.timing.jitter), (2, 3));
        // Two streams from the scenario's seed, unrelated to it and to each other.
        assert_eq!(task.sensors.seed, super::sensor_seed(5));
        assert_eq!(task.timing.seed, super::timing_seed(5));
        assert!(task.sensors.seed != task.timing.seed && task.sensors.seed != 5);
        // The resolved scenario records the cut-off in use, and reads back the same.
        let text = s.to_toml();
        assert!(text.contains("cutoff = 100.0"), "{text}");
        let again = Scenario::from_toml(&text, "resolved.toml").unwrap();
        assert_eq!(again.setup().task.sensors, task.sensors);
        assert_eq!(again.setup().task.timing, task.timing);
    }

    #[test]
    fn a_scenario_without_the_sections_resolves_as_before() {
        let s = scenario("").unwrap();
        let text = s.to_toml();
        assert!(
            !text.contains("[sensors]") && !text.contains("[timing]"),
            "{text}"
        );
        assert!(s.setup().task.sensors.is_ideal() && s.setup().task.timing.is_ideal());
        // Empty or all-default sections are the same scenario.
        let empty = scenario("[sensors]\nvelocity = \"sensor\"\n[timing]\ndelay = 0\n").unwrap();
        assert_eq!(empty.to_toml(), text);
    }

    /// Quanta by joint kind: 2π/counts for rotating joints, 1/counts (counts per metre) for
    /// prismatic ones (`fixtures/urdf/mixed.urdf`: a slide, a continuous joint, three revolute).
    #[test]
    fn prismatic_joints_count_per_metre() {
        use sbfc::dynamics::JointKind;
        use std::f64::consts::TAU;
        let text = "[robot]\nurdf = \"../../fixtures/urdf/mixed.urdf\"\n[reference]\nkind = \
                    \"sinusoid\"\n[simulation]\nduration = 0.01\n[sensors]\ncounts_per_rev = 1000\n";
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/mixed.toml");
        let s = Scenario::from_toml(text, path).unwrap();
        let joints = s.setup().robot.joints();
        let sensors = &s.setup().task.sensors.joints;
        assert_eq!(joints.len(), sensors.len());
        assert!(joints.iter().any(|j| j.kind == JointKind::Prismatic));
        assert!(joints.iter().any(|j| j.kind == JointKind::Continuous));
        for (j, sensor) in joints.iter().zip(sensors) {
            let want = match j.kind {
                JointKind::Prismatic => 1e-3,
                JointKind::Revolute | JointKind::Continuous => TAU / 1000.0,
            };
            assert_eq!(sensor.resolution, want, "{}", j.name);
        }
    }

    #[test]
    fn invalid_keys_name_section_key_and_expectation() {
        let e = error("[sensors]\nnoise_q = [1e-3, -1e-3]\n");
        assert!(
            e.contains("sensors.noise_q") && e.contains("joint 2") && e.contains("≥ 0"),
            "{e}"
        );
        let e = error("[sensors]\ncounts_per_rev = [1, 2, 3]\n");
        assert!(
            e.contains("sensors.counts_per_rev") && e.contains("has 3 entries"),
            "{e}"
        );
        let e = error("[sensors]\nvelocity = \"differences\"\n");
        assert!(e.contains("\"sensor\", \"difference\""), "{e}");
        let e = error("[sensors]\nvelocity = \"difference\"\nnoise_qd = 0.1\n");
        assert!(
            e.contains("sensors.noise_qd") && e.contains("velocity sensor"),
            "{e}"
        );
        let e = error("[sensors]\nvelocity = \"difference\"\ncutoff = 0\n");
        assert!(e.contains("> 0"), "{e}");
        let e = error("[sensors]\nresolution = 0.1\n");
        assert!(e.contains("resolution"), "{e}");
        let e = error("[timing]\ndelay = -1\n");
        assert!(e.contains("delay"), "{e}");
        let e = error("[timing]\nlatency = 1\n");
        assert!(e.contains("latency"), "{e}");
    }

    #[test]
    fn warnings_for_settings_without_effect() {
        let s = scenario("[sensors]\nnoise_q = 1e-4\ncutoff = 10\n").unwrap();
        let w: Vec<String> = s.warnings().iter().map(|w| w.to_string()).collect();
        assert!(w.iter().any(|w| w.contains("sensors.cutoff")), "{w:?}");
        let s = scenario("[timing]\ndelay = 3000\n").unwrap();
        let w: Vec<String> = s.warnings().iter().map(|w| w.to_string()).collect();
        assert!(w.iter().any(|w| w.contains("no command reaches")), "{w:?}");
    }

    /// `run` with `[sensors]` and `[timing]`: reproducible, different from the ideal run, and
    /// the seed changes the noise; a batch of such scenarios runs each alone, with the same
    /// reports.
    #[test]
    fn a_run_with_sensors_is_reproducible() {
        let text = "[sensors]\ncounts_per_rev = 4096\nnoise_q = 1e-4\nnoise_qd = 1e-3\n\
                    [timing]\ndelay = 1\njitter = 2\n";
        let s = scenario(text).unwrap();
        let a = s.run().unwrap();
        assert!(matches!(
            a.outcome,
            sbfc::sim::Outcome::Completed { k: 3000 }
        ));
        assert_eq!(a, s.run().unwrap());
        assert_eq!(a, scenario(text).unwrap().run().unwrap());
        let ideal = scenario("").unwrap().run().unwrap();
        assert_ne!(a.summary, ideal.summary);
        let other = Scenario::from_toml(
            &format!("{}{text}", BASE.replace("seed = 5", "seed = 6")),
            "other.toml",
        )
        .unwrap();
        let b = other.run().unwrap();
        assert_ne!(a.summary, b.summary);
        let batch = Scenario::run_batch(&[&s, &other]);
        assert_eq!(batch[0].as_ref().unwrap(), &a);
        assert_eq!(batch[1].as_ref().unwrap(), &b);
    }
}
