//! The baselines of Table I with their default gains, built once for the tests that run each.

use sbfc::control::{
    ComputedTorque, ComputedTorqueGains, Humaloja2021, Humaloja2021Gains, Humaloja2021Options,
    PdGravity, PdGravityGains, Su2020, Su2020Gains, Tunable,
};
use sbfc::dynamics::Manipulator;

/// A check to run on each baseline. They have different types (each its own `State`), so they
/// are handed over one by one rather than in an array.
pub trait ControllerCheck {
    fn check<C: Tunable>(&mut self, name: &str, c: &C);
}

/// Computed torque, PD + gravity and the su2020 stand-in on any robot; humaloja2021 (VDC)
/// only on the planar two-link arm.
pub struct Baselines<M> {
    pub computed_torque: ComputedTorque<M>,
    pub pd_gravity: PdGravity<M>,
    pub su2020: Su2020<M>,
    pub humaloja2021: Option<Humaloja2021>,
}

impl<M: Manipulator + Clone + 'static> Baselines<M> {
    /// Every baseline on `robot` with its default gains (and VDC's default options).
    pub fn defaults(robot: &M) -> Self {
        Self {
            computed_torque: ComputedTorque::new(robot.clone(), ComputedTorqueGains::DEFAULT)
                .unwrap(),
            pd_gravity: PdGravity::new(robot.clone(), PdGravityGains::DEFAULT).unwrap(),
            su2020: Su2020::new(robot.clone(), Su2020Gains::DEFAULT).unwrap(),
            humaloja2021: Humaloja2021::arm_of(robot).map(|arm| {
                Humaloja2021::new(
                    arm,
                    Humaloja2021Gains::DEFAULT,
                    Humaloja2021Options::default(),
                )
                .unwrap()
            }),
        }
    }

    /// `check` on each, named by its `controller.kind`, in this order: computed_torque,
    /// pd_gravity, su2020, then humaloja2021 if there is one.
    pub fn each(&self, check: &mut impl ControllerCheck) {
        check.check("computed_torque", &self.computed_torque);
        check.check("pd_gravity", &self.pd_gravity);
        check.check("su2020", &self.su2020);
        if let Some(vdc) = &self.humaloja2021 {
            check.check("humaloja2021", vdc);
        }
    }
}
