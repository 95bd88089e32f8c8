//! `[controller]` → the controller of its kind, with its gains checked for the concrete robot
//! and the control period (e.g. SBFC's forward-Euler condition), and `I_min⁻¹`.

use sbfc::control::{
    ComputedTorque, Controller, Humaloja2021, Humaloja2021Options, PdGravity, Sbfc, SbfcGains,
    Su2020,
};
use sbfc::dynamics::LaneDynamics;

use super::Context;
use crate::ScenarioError;
use crate::file::{ControllerKind, ControllerSection};
use crate::setup::{Controllers, Robot, RobotVisitor};
use crate::values::AutoOr;

/// The controller, `I_min⁻¹` and whether it was computed (`auto`).
pub(crate) fn controller(
    cx: &Context<'_>,
    c: &ControllerSection,
    robot: &Robot,
    ts: f64,
) -> Result<(Controllers, f64, bool), ScenarioError> {
    let (i_min_inv, i_min_auto) = match c.i_min {
        AutoOr::Auto => (robot.inverse_inertia_bound(), true),
        AutoOr::Value(v) => (1.0 / v, false),
    };
    let controller = match (c.kind, robot) {
        (ControllerKind::Sbfc, _) => {
            let sbfc = Sbfc::new(
                robot.dof(),
                c.gains,
                i_min_inv,
                c.phi_hat0.map(|v| v.0),
                c.adaptation,
            )
            .map_err(|e| {
                let (section, key) = gain_key(&e);
                cx.fail(section, key, e.to_string())
            })?;
            sbfc.check_period(ts)
                .map_err(|e| cx.fail("controller", "adaptation", e.to_string()))?;
            Controllers::Sbfc(sbfc)
        }
        (ControllerKind::Humaloja2021, Robot::TwoLink(arm)) => {
            let h = Humaloja2021::new(arm, c.humaloja2021, Humaloja2021Options::default())
                .map_err(|e| cx.fail("controller", "humaloja2021", e.to_string()))?;
            h.check_period(ts)
                .map_err(|e| cx.fail("controller", "", e.to_string()))?;
            Controllers::Humaloja2021(h)
        }
        (ControllerKind::Humaloja2021, _) => {
            return Err(cx.fail(
                "controller",
                "kind",
                "humaloja2021 (VDC) exists only for the planar two-link arm (a robot preset)",
            ));
        }
        (kind, robot) => {
            robot
                .visit(CheckBaseline {
                    kind,
                    section: c,
                    ts,
                })
                .map_err(|e| cx.fail("controller", kind.name(), e.to_string()))?;
            match kind {
                ControllerKind::Su2020 => Controllers::Su2020(c.su2020),
                ControllerKind::ComputedTorque => Controllers::ComputedTorque(c.computed_torque),
                _ => Controllers::PdGravity(c.pd_gravity),
            }
        }
    };
    Ok((controller, i_min_inv, i_min_auto))
}

/// The section and key an SBFC construction error is about.
fn gain_key(e: &sbfc::Error) -> (&'static str, &'static str) {
    match e {
        sbfc::Error::Invalid { field, .. } if field.starts_with("phi_hat") => {
            ("controller", "phi_hat0")
        }
        sbfc::Error::Invalid { field, .. } if *field == "i_min" => ("controller", "i_min"),
        sbfc::Error::Invalid { field, .. } if SbfcGains::NAMES.contains(field) => {
            ("controller.gains", field)
        }
        _ => ("controller", ""),
    }
}

/// Builds a model-based baseline for the concrete robot once, to check its gains and period.
struct CheckBaseline<'a> {
    kind: ControllerKind,
    section: &'a ControllerSection,
    ts: f64,
}

impl RobotVisitor for CheckBaseline<'_> {
    type Output = Result<(), sbfc::Error>;

    fn visit<M: LaneDynamics + Clone + 'static>(self, robot: &M) -> Self::Output {
        let c = self.section;
        match self.kind {
            ControllerKind::Su2020 => Su2020::new(robot.clone(), c.su2020)?.check_period(self.ts),
            ControllerKind::ComputedTorque => {
                ComputedTorque::new(robot.clone(), c.computed_torque)?.check_period(self.ts)
            }
            _ => PdGravity::new(robot.clone(), c.pd_gravity)?.check_period(self.ts),
        }
    }
}
