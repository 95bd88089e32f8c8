//! `sbfc inspect` and `sbfc dynamics`: the robot model on its own, to check it against other
//! tools (Pinocchio, a CAD model, a datasheet) before simulating it.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Result, anyhow, bail};

use sbfc::dynamics::{ChainOptions, INERTIA_SAFETY, JointKind, TwoLink};

use sbfc_scenario::{Robot, Scenario, read_urdf};

/// A `--lock NAME=VALUE` argument.
pub fn parse_lock(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, e.g. panda_finger_joint1=0, got `{s}`"))?;
    let v: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a number (rad or m)", value.trim()))?;
    if !v.is_finite() {
        return Err(format!("`{}` is not a finite number", value.trim()));
    }
    Ok((name.trim().to_string(), v))
}

/// A `--gravity x,y,z` argument (m/s²).
pub fn parse_gravity(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let values: Vec<f64> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("expected three finite numbers x,y,z (m/s²), got `{s}`"))?;
    <[f64; 3]>::try_from(values.as_slice())
        .map_err(|_| format!("expected three numbers x,y,z (m/s²), got {}", values.len()))
}

/// Where a robot came from, for the report.
pub struct Loaded {
    pub robot: Robot,
    pub source: String,
    pub locked: Vec<(String, f64)>,
}

/// `ROBOT`: a preset name, a URDF file (with locked joints and gravity) or a scenario file
/// (`.toml`, its `[robot]`).
pub fn load_robot(
    robot: &str,
    lock: &[(String, f64)],
    gravity: Option<[f64; 3]>,
) -> Result<Loaded> {
    if let Some(mut two_link) = TwoLink::preset(robot) {
        if !lock.is_empty() {
            bail!("--lock is for URDF robots; the preset `{robot}` has no joint to lock");
        }
        if let Some(g) = gravity {
            if g[0] != 0.0 || g[2] != 0.0 || g[1] > 0.0 {
                bail!(
                    "the preset `{robot}` moves in a vertical x–y plane with gravity along −y: \
                     --gravity must be 0,-g,0 (g ≥ 0), got {},{},{}",
                    g[0],
                    g[1],
                    g[2]
                );
            }
            two_link = TwoLink::new(
                two_link.masses(),
                two_link.lengths(),
                two_link.com(),
                two_link.inertias(),
                -g[1],
            )?;
        }
        return Ok(Loaded {
            robot: Robot::TwoLink(two_link),
            source: format!("built-in preset `{robot}` (planar two-link arm, docs/model.md D2)"),
            locked: Vec::new(),
        });
    }
    let path = Path::new(robot);
    if path.is_file() && path.extension().is_some_and(|e| e == "toml") {
        if !lock.is_empty() || gravity.is_some() {
            bail!(
                "{robot} is a scenario: set `locked_joints` and `gravity` in its [robot] section \
                 instead of --lock and --gravity"
            );
        }
        let scenario = Scenario::from_file(path)?;
        warn(&scenario);
        let r = &scenario.file().robot;
        let what = match (&r.urdf, &r.preset) {
            (Some(u), _) => format!("URDF {u}"),
            (_, Some(p)) => format!("preset `{p}`"),
            _ => unreachable!("validated"),
        };
        return Ok(Loaded {
            source: format!("the robot of scenario {} ({what})", path.display()),
            locked: r
                .locked_joints
                .iter()
                .map(|(n, v)| (n.clone(), v.0))
                .collect(),
            robot: scenario.setup().robot.clone(),
        });
    }
    if !path.exists() {
        bail!(
            "{robot}: not found (it is not a preset either: {})",
            TwoLink::PRESETS.join(", ")
        );
    }
    if !path.is_file() {
        bail!("{robot}: is not a file (expected a URDF file, a scenario file or a preset)");
    }
    let options = ChainOptions {
        gravity: gravity.unwrap_or(ChainOptions::default().gravity),
        locked_joints: lock.to_vec(),
    };
    let chain = read_urdf(path, &options).map_err(|e| anyhow!(e))?;
    let source = format!("URDF {} (robot `{}`)", path.display(), chain.name());
    let robot = Robot::Chain(chain);
    print_warnings(&robot);
    Ok(Loaded {
        source,
        robot,
        locked: lock.to_vec(),
    })
}

fn vec3(v: [f64; 3]) -> String {
    format!("({}, {}, {})", v[0], v[1], v[2])
}

/// Columns padded to their widest cell.
fn table(rows: &[Vec<String>]) -> String {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..cols)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for r in rows {
        let mut line = String::new();
        for (c, cell) in r.iter().enumerate() {
            let pad = widths[c] - cell.chars().count();
            line += cell;
            if c + 1 < r.len() {
                line += &" ".repeat(pad + 2);
            }
        }
        out += line.trim_end();
        out.push('\n');
    }
    out
}

/// Prints the scenario's warnings (its robot's among them) as `warning: …` lines.
pub fn warn(scenario: &Scenario) {
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
}

/// The robot's warnings (things accepted but suspicious, e.g. a non-physical inertia on a link
/// welded to the root), one `warning: …` line each on stderr.
pub fn print_warnings(robot: &Robot) {
    if let Robot::Chain(chain) = robot {
        for w in chain.warnings() {
            eprintln!("warning: {w}");
        }
    }
}

/// The report of `sbfc inspect`.
pub fn inspect(loaded: &Loaded) -> String {
    let robot = &loaded.robot;
    let n = robot.dof();
    let mut s = String::new();
    let _ = writeln!(s, "robot:    {}", loaded.source);
    if !loaded.locked.is_empty() {
        let locked: Vec<String> = loaded
            .locked
            .iter()
            .map(|(name, v)| format!("{name} = {v}"))
            .collect();
        let _ = writeln!(s, "locked:   {} (rad or m)", locked.join(", "));
    }
    let (gravity, total_mass, bounds) = match robot {
        Robot::TwoLink(r) => (
            [0.0, -r.gravity(), 0.0],
            r.masses().iter().sum::<f64>(),
            "±80 N·m (docs/actuators.md)".to_string(),
        ),
        Robot::Chain(c) => (
            c.gravity(),
            c.total_mass(),
            "± the effort limits".to_string(),
        ),
    };
    let _ = writeln!(s, "gravity:  {} m/s² in the root frame", vec3(gravity));
    let _ = writeln!(s, "joints:   {n} moving, in chain order");
    let _ = writeln!(s);

    s += &table(&joint_rows(robot));
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "total mass:         {} kg (moving bodies; links welded to the root do not count)",
        (total_mass * 1e9).round() / 1e9
    );
    let _ = writeln!(s, "default torque bounds: {bounds}");
    let bound = robot.inverse_inertia_bound();
    let how = match robot {
        Robot::TwoLink(_) => "max_q λmax(M(q)), closed form (docs/controller.md D8)".to_string(),
        Robot::Chain(c) => match c.inertia_bound_sampling() {
            (samples, None) => format!(
                "{INERTIA_SAFETY} × max λmax(M(q)) over {samples} seeded samples uniform in \
                 the joint limits ([−π, π] without limits) (docs/controller.md I17)"
            ),
            (samples, Some(steps)) => format!(
                "{INERTIA_SAFETY} × max λmax(M(q)) over {samples} seeded samples uniform in \
                 the joint limits ([−π, π] without limits), each λmax a {steps}-step Lanczos \
                 estimate: a long chain (docs/controller.md I17, docs/model.md \"Long chains\")"
            ),
        },
    };
    let _ = writeln!(
        s,
        "I_min = auto:       I_min⁻¹ = {bound} kg·m², i.e. I_min = {} 1/(kg·m²): {how}",
        1.0 / bound
    );
    s
}

/// The joint table of `sbfc inspect`: a header, then one row per moving joint.
fn joint_rows(robot: &Robot) -> Vec<Vec<String>> {
    let mut rows = vec![vec![
        "#".to_string(),
        "joint".into(),
        "type".into(),
        "axis".into(),
        "position limits".into(),
        "velocity limit".into(),
        "effort limit".into(),
        "body mass [kg]".into(),
        "body links (merged)".into(),
    ]];
    for (i, j) in robot.joints().iter().enumerate() {
        let (unit, vunit, eunit) = match j.kind {
            JointKind::Prismatic => ("m", "m/s", "N"),
            _ => ("rad", "rad/s", "N·m"),
        };
        let (axis, mass, links) = match robot {
            Robot::TwoLink(r) => ([0.0, 0.0, 1.0], r.masses()[i], format!("link{}", i + 1)),
            Robot::Chain(c) => (
                c.joint_axes()[i],
                c.body_mass(i),
                c.body_links(i).join(", "),
            ),
        };
        rows.push(vec![
            (i + 1).to_string(),
            j.name.clone(),
            format!("{:?}", j.kind).to_lowercase(),
            vec3(axis),
            j.position
                .map_or("none".into(), |(lo, hi)| format!("[{lo}, {hi}] {unit}")),
            j.velocity.map_or("none".into(), |v| format!("{v} {vunit}")),
            j.effort.map_or("none".into(), |e| format!("{e} {eunit}")),
            format!("{}", (mass * 1e9).round() / 1e9),
            links,
        ]);
    }
    rows
}

/// `sbfc dynamics`: the JSON text of every state's `M, nle, g, rnea, aba`.
pub fn dynamics(loaded: &Loaded, states: &Path) -> Result<String> {
    let parsed = sbfc_scenario::states::read_states(states, &loaded.robot)?;
    let out = sbfc_scenario::states::evaluate(states, &loaded.robot, &parsed)?;
    Ok(serde_json::to_string_pretty(&out)? + "\n")
}
