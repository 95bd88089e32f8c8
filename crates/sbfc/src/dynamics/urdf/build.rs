//! Loose [`RawRobot`] → validated [`SerialChain`]: lock joints, merge fixed joints into their
//! parent bodies, check that what is left is a serial chain, fold each joint axis into its body
//! frame (so every joint moves about or along its local z axis).
//!
//! [`build`] calls one function per step, each checking what it needs; the first error found,
//! in that order, is the one reported.

use std::collections::HashMap;

use nalgebra::SymmetricEigen;

use super::parse::{Inertial, RawJoint, RawKind, RawRobot};
use super::spatial::{M3, Pose, RigidInertia, V3};
use super::{Body, ChainOptions, JointAxis, SerialChain, UrdfError};
use crate::dynamics::{Joint, JointKind};

/// Relative tolerance of the inertia positive-semi-definiteness check: an eigenvalue may be
/// as low as `−PSD_TOL · max(1, trace)` (rounding in a URDF's printed digits).
const PSD_TOL: f64 = 1e-10;

/// Effective type of a joint once locked joints are taken as fixed.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Effective {
    Moving(JointAxis),
    Fixed,
}

/// A joint once validated, per joint of the URDF.
struct JointInfo {
    effective: Effective,
    /// The unit axis in the joint frame; `z` for a fixed joint (which has none).
    axis: V3,
    /// The value a locked joint is held at.
    locked: Option<f64>,
}

/// A rotation whose z column is the unit vector `a`: the columns are the body axes in joint
/// coordinates. Exact (a signed permutation) for an axis along a coordinate axis.
pub(crate) fn axis_frame(a: &V3) -> M3 {
    let k = a.iamax();
    let e = V3::ith((k + 1) % 3, 1.0);
    let x = (e - a * e.dot(a)).normalize();
    let y = a.cross(&x);
    M3::from_columns(&[x, y, *a])
}

/// The joint's motion at coordinate `value`, as a placement in the joint frame (unit axis `a`).
fn joint_motion(kind: RawKind, a: &V3, value: f64) -> Pose {
    match kind {
        RawKind::Prismatic => Pose {
            rot: M3::identity(),
            pos: a * value,
        },
        RawKind::Revolute | RawKind::Continuous => Pose {
            rot: super::spatial::axis_angle(a, value),
            pos: V3::zeros(),
        },
        RawKind::Fixed => Pose::IDENTITY,
    }
}

/// Validate `raw` and build the chain: see the module docs of [`super`] for the steps.
pub(crate) fn build(raw: RawRobot, options: &ChainOptions) -> Result<SerialChain, UrdfError> {
    if options.gravity.iter().any(|g| !g.is_finite()) {
        return Err(UrdfError::Gravity {
            gravity: options.gravity,
        });
    }
    let link_index = index_by_name("link", &raw.links, |l| &l.name)?;
    let joint_index = index_by_name("joint", &raw.joints, |j| &j.name)?;
    let locked = locked_values(&joint_index, raw.joints.len(), &options.locked_joints)?;
    let joints = raw
        .joints
        .iter()
        .zip(locked)
        .map(|(joint, locked)| joint_info(joint, locked))
        .collect::<Result<Vec<_>, _>>()?;
    let tree = link_tree(&raw, &link_index)?;
    let merged = Merged::walk(&raw, &link_index, &tree, &joints)?;
    let (inertia, warnings) = body_inertias(&raw, &merged, tree.root)?;
    assemble(raw, options, &joints, &merged, &inertia, warnings)
}

/// Names → indices into `items`, rejecting a second `what` ("link", "joint") of the same
/// name: the URDF refers to links and joints by name.
fn index_by_name<'a, T>(
    what: &'static str,
    items: &'a [T],
    name: impl Fn(&'a T) -> &'a String,
) -> Result<HashMap<&'a str, usize>, UrdfError> {
    let mut index = HashMap::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        if index.insert(name(item).as_str(), i).is_some() {
            return Err(UrdfError::Duplicate {
                what,
                name: name(item).clone(),
            });
        }
    }
    Ok(index)
}

/// Per joint (`n` of them), the value it is locked at ([`ChainOptions::locked_joints`]): a
/// locked joint becomes fixed at its value. Each must exist, be locked once, at a finite value.
fn locked_values(
    joint_index: &HashMap<&str, usize>,
    n: usize,
    locked_joints: &[(String, f64)],
) -> Result<Vec<Option<f64>>, UrdfError> {
    let mut locked: Vec<Option<f64>> = vec![None; n];
    for (name, value) in locked_joints {
        let &j = joint_index
            .get(name.as_str())
            .ok_or_else(|| UrdfError::UnknownLockedJoint {
                joint: name.clone(),
            })?;
        if locked[j].is_some() {
            return Err(UrdfError::LockedTwice {
                joint: name.clone(),
            });
        }
        if !value.is_finite() {
            return Err(UrdfError::LockedValue {
                joint: name.clone(),
                value: *value,
            });
        }
        locked[j] = Some(*value);
    }
    Ok(locked)
}

/// A joint's effective type and unit axis. A joint that is not fixed needs a nonzero axis
/// (locked ones too: their lock turns about it); one that still moves must not be a mimic
/// joint (its coordinate would not be independent), and a revolute or prismatic one needs
/// the `<limit>` the URDF spec requires.
fn joint_info(joint: &RawJoint, locked: Option<f64>) -> Result<JointInfo, UrdfError> {
    let norm = joint.axis.norm();
    let moving = joint.kind != RawKind::Fixed;
    if moving && (norm == 0.0 || !norm.is_finite()) {
        return Err(UrdfError::ZeroAxis {
            joint: joint.name.clone(),
        });
    }
    let axis = if moving { joint.axis / norm } else { V3::z() };
    check_limit(joint, locked)?;
    let effective = match (joint.kind, locked) {
        (RawKind::Fixed, _) | (_, Some(_)) => Effective::Fixed,
        (kind, None) => {
            if let Some(m) = &joint.mimic {
                return Err(UrdfError::Mimic {
                    joint: joint.name.clone(),
                    mimicked: m.clone(),
                });
            }
            let name = match kind {
                RawKind::Revolute => Some("revolute"),
                RawKind::Prismatic => Some("prismatic"),
                _ => None,
            };
            if let (Some(kind), None) = (name, joint.limit) {
                return Err(UrdfError::MissingLimit {
                    joint: joint.name.clone(),
                    kind,
                });
            }
            Effective::Moving(if kind == RawKind::Prismatic {
                JointAxis::Prismatic
            } else {
                JointAxis::Revolute
            })
        }
    };
    Ok(JointInfo {
        effective,
        axis,
        locked,
    })
}

/// A revolute or prismatic joint's `<limit>` must have `lower ≤ upper`, and a locked one its
/// value inside them (continuous and fixed joints have no position range).
fn check_limit(joint: &RawJoint, locked: Option<f64>) -> Result<(), UrdfError> {
    let (RawKind::Revolute | RawKind::Prismatic, Some(limit)) = (joint.kind, joint.limit) else {
        return Ok(());
    };
    let (lower, upper) = (limit.lower, limit.upper);
    if lower > upper {
        return Err(UrdfError::InvertedLimit {
            joint: joint.name.clone(),
            lower,
            upper,
        });
    }
    match locked {
        Some(value) if !(lower..=upper).contains(&value) => Err(UrdfError::LockedOutOfLimits {
            joint: joint.name.clone(),
            value,
            lower,
            upper,
        }),
        _ => Ok(()),
    }
}

/// The links as a tree.
struct Tree {
    /// The root link: its frame is the world frame.
    root: usize,
    /// Per link, its child joints (indices into `raw.joints`).
    children: Vec<Vec<usize>>,
}

/// The links' [`Tree`]. Every joint must name known links, every link have at most one
/// parent joint, and exactly one link have none (that all links are reached from it is
/// checked by the walk).
fn link_tree(raw: &RawRobot, link_index: &HashMap<&str, usize>) -> Result<Tree, UrdfError> {
    let mut parent_joint: Vec<Option<usize>> = vec![None; raw.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); raw.links.len()];
    for (j, joint) in raw.joints.iter().enumerate() {
        let find = |link: &str| {
            link_index
                .get(link)
                .copied()
                .ok_or_else(|| UrdfError::UnknownLink {
                    joint: joint.name.clone(),
                    link: link.to_string(),
                })
        };
        let (p, c) = (find(&joint.parent)?, find(&joint.child)?);
        if let Some(first) = parent_joint[c] {
            return Err(UrdfError::TwoParents {
                link: joint.child.clone(),
                first: raw.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_joint[c] = Some(j);
        children[p].push(j);
    }
    let root = root_link(raw, &parent_joint)?;
    Ok(Tree { root, children })
}

/// The one link without a parent joint: none (no link, or a cycle) or several is an error.
fn root_link(raw: &RawRobot, parent_joint: &[Option<usize>]) -> Result<usize, UrdfError> {
    let roots: Vec<usize> = (0..raw.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    match roots.as_slice() {
        [r] => Ok(*r),
        [] => Err(UrdfError::NotATree {
            reason: if raw.links.is_empty() {
                "there is no link".to_string()
            } else {
                "there is no root link (a cycle)".to_string()
            },
        }),
        [a, b, ..] => Err(UrdfError::NotATree {
            reason: format!(
                "several root links, e.g. `{}` and `{}`",
                raw.links[*a].name, raw.links[*b].name
            ),
        }),
    }
}

/// A moving body found by the walk.
struct Pending {
    /// The moving joint into the body (index into `raw.joints`).
    joint: usize,
    /// The body it leaves; `None`: the root body.
    parent_body: Option<usize>,
    /// The body frame (the joint frame turned so that z is the axis) in the parent body frame.
    placement: Pose,
}

/// What the tree walk found: the body each link is welded to, where, and the moving bodies.
struct Merged {
    /// Per link: its body (`Some(None)`: the root body, welded to the world); `None` while the
    /// walk has not reached the link.
    body_of: Vec<Option<Option<usize>>>,
    /// Per link: its placement in its body's frame.
    in_body: Vec<Pose>,
    /// The moving bodies, in the order the walk found them.
    bodies: Vec<Pending>,
    /// The moving joint leaving the root body (index into `raw.joints`).
    root_child: Option<usize>,
    /// Per body: the moving joint leaving it.
    body_child: Vec<Option<usize>>,
}

impl Merged {
    /// Walk the tree depth-first from the root. A fixed (or locked) joint welds its child link
    /// to the parent's body, placed at the joint origin (and the locked motion); a moving
    /// joint starts a new body. Fails if the tree branches into moving joints, if a link is
    /// not reached from the root, or if no joint moves.
    fn walk(
        raw: &RawRobot,
        link_index: &HashMap<&str, usize>,
        tree: &Tree,
        joints: &[JointInfo],
    ) -> Result<Merged, UrdfError> {
        let mut merged = Merged {
            body_of: vec![None; raw.links.len()],
            in_body: vec![Pose::IDENTITY; raw.links.len()],
            bodies: Vec::new(),
            root_child: None,
            body_child: Vec::new(),
        };
        let root = tree.root;
        let mut stack = vec![root];
        merged.body_of[root] = Some(None);
        while let Some(l) = stack.pop() {
            let body = merged.body_of[l].expect("visited links have a body");
            for &j in &tree.children[l] {
                let joint = &raw.joints[j];
                let info = &joints[j];
                let c = link_index[joint.child.as_str()];
                let at_origin = merged.in_body[l].compose(&joint.origin);
                match info.effective {
                    Effective::Fixed => {
                        let lock = info
                            .locked
                            .map_or(Pose::IDENTITY, |v| joint_motion(joint.kind, &info.axis, v));
                        merged.body_of[c] = Some(body);
                        merged.in_body[c] = at_origin.compose(&lock);
                    }
                    Effective::Moving(_) => {
                        let frame = axis_frame(&info.axis);
                        let placement = at_origin.compose(&Pose {
                            rot: frame,
                            pos: V3::zeros(),
                        });
                        let b = merged.start_body(raw, root, j, body, placement)?;
                        merged.body_of[c] = Some(Some(b));
                        // The child link frame in the new body frame (the body frame is the
                        // joint frame turned so that z is the axis).
                        merged.in_body[c] = Pose {
                            rot: frame.transpose(),
                            pos: V3::zeros(),
                        };
                    }
                }
                stack.push(c);
            }
        }
        if let Some(l) = merged.body_of.iter().position(Option::is_none) {
            return Err(UrdfError::NotATree {
                reason: format!("link `{}` is not connected to the root", raw.links[l].name),
            });
        }
        if merged.bodies.is_empty() {
            let locked: Vec<String> = raw
                .joints
                .iter()
                .zip(joints)
                .filter(|(_, info)| info.locked.is_some())
                .map(|(joint, _)| joint.name.clone())
                .collect();
            return Err(if locked.is_empty() {
                UrdfError::NoMovingJoint
            } else {
                UrdfError::AllLocked { locked }
            });
        }
        Ok(merged)
    }

    /// A new body behind moving joint `j`, leaving body `parent` (`None`: the root body) with
    /// its frame at `placement`; returns its index. Fails if `parent` already has a moving
    /// child: the chain would branch there.
    fn start_body(
        &mut self,
        raw: &RawRobot,
        root: usize,
        j: usize,
        parent: Option<usize>,
        placement: Pose,
    ) -> Result<usize, UrdfError> {
        let slot = match parent {
            None => &mut self.root_child,
            Some(b) => &mut self.body_child[b],
        };
        if let Some(first) = *slot {
            let link = match parent {
                None => &raw.links[root].name,
                Some(b) => &raw.joints[self.bodies[b].joint].child,
            };
            return Err(UrdfError::Branching {
                link: link.clone(),
                first: raw.joints[first].name.clone(),
                second: raw.joints[j].name.clone(),
            });
        }
        *slot = Some(j);
        self.bodies.push(Pending {
            joint: j,
            parent_body: parent,
            placement,
        });
        self.body_child.push(None);
        Ok(self.bodies.len() - 1)
    }

    /// The bodies along the chain, root outwards (indices into `bodies`).
    fn chain_order(&self) -> Vec<usize> {
        let mut body_of_joint = HashMap::with_capacity(self.bodies.len());
        for (b, p) in self.bodies.iter().enumerate() {
            body_of_joint.insert(p.joint, b);
        }
        let mut order = Vec::with_capacity(self.bodies.len());
        let mut next = self.root_child;
        while let Some(j) = next {
            let b = body_of_joint[&j];
            order.push(b);
            next = self.body_child[b];
        }
        debug_assert_eq!(order.len(), self.bodies.len());
        order
    }

    /// Per body, the links it is made of: its joint's child link first, then the links welded
    /// to it, in URDF order (one pass over the links).
    fn body_links(&self, raw: &RawRobot) -> Vec<Vec<String>> {
        let mut links: Vec<Vec<String>> = self
            .bodies
            .iter()
            .map(|p| vec![raw.joints[p.joint].child.clone()])
            .collect();
        for (l, link) in raw.links.iter().enumerate() {
            if let Some(Some(b)) = self.body_of[l]
                && link.name != links[b][0]
            {
                links[b].push(link.name.clone());
            }
        }
        links
    }
}

/// Validate every moving link's inertial and sum it into its body, in the body frame
/// (eq. 2.65). Links welded to the root body have no dynamic effect: they are dropped, and a
/// problem with their inertial is a warning (as Pinocchio accepts it), not an error.
fn body_inertias(
    raw: &RawRobot,
    merged: &Merged,
    root: usize,
) -> Result<(Vec<RigidInertia>, Vec<String>), UrdfError> {
    let mut inertia = vec![RigidInertia::ZERO; merged.bodies.len()];
    let mut warnings = Vec::new();
    for (l, link) in raw.links.iter().enumerate() {
        let Some(inertial) = &link.inertial else {
            continue;
        };
        let Some(Some(b)) = merged.body_of[l] else {
            if let Err(e) = check_inertial(&link.name, inertial) {
                warnings.push(format!(
                    "{e}: ignored, the link is welded to the root link `{}` and has no dynamic \
                     effect",
                    raw.links[root].name
                ));
            }
            continue;
        };
        check_inertial(&link.name, inertial)?;
        let frame = merged.in_body[l].compose(&inertial.origin);
        let i_com = frame.rot * inertial.inertia * frame.rot.transpose();
        let y = RigidInertia::from_com(inertial.mass, &frame.pos, &i_com);
        inertia[b] = inertia[b].add(&y);
    }
    Ok((inertia, warnings))
}

/// The largest mass (kg) and inertia entry (kg·m²) accepted: far beyond any robot, and far
/// enough below `f64::MAX` that `M(q)`, the forces and the regularity check's squares of `M`'s
/// entries stay finite.
const MAX_INERTIAL: f64 = 1e12;

/// Link `link`'s inertial must have a mass in `[0, MAX_INERTIAL]`, inertia entries of at most
/// [`MAX_INERTIAL`] in magnitude, and a positive semi-definite inertia (up to [`PSD_TOL`]).
fn check_inertial(link: &str, inertial: &Inertial) -> Result<(), UrdfError> {
    if inertial.mass < 0.0 {
        return Err(UrdfError::NegativeMass {
            link: link.to_string(),
            mass: inertial.mass,
        });
    }
    let out_of_range = |what, value: f64, unit| UrdfError::InertialOutOfRange {
        link: link.to_string(),
        what,
        value,
        unit,
        max: MAX_INERTIAL,
    };
    if inertial.mass > MAX_INERTIAL {
        return Err(out_of_range("mass", inertial.mass, "kg"));
    }
    let i = &inertial.inertia;
    for (what, value) in [
        ("ixx", i[(0, 0)]),
        ("ixy", i[(0, 1)]),
        ("ixz", i[(0, 2)]),
        ("iyy", i[(1, 1)]),
        ("iyz", i[(1, 2)]),
        ("izz", i[(2, 2)]),
    ] {
        if value.abs() > MAX_INERTIAL {
            return Err(out_of_range(what, value, "kg·m²"));
        }
    }
    let eig = SymmetricEigen::new(inertial.inertia).eigenvalues.min();
    let scale = inertial.inertia.trace().abs().max(1.0);
    if eig < -PSD_TOL * scale {
        return Err(UrdfError::InertiaNotPsd {
            link: link.to_string(),
            min_eigenvalue: eig,
        });
    }
    Ok(())
}

/// The chain, bodies root outwards: per body its frame, joint axis and inertia, the joint's
/// URDF axis, name, kind and limits, and the links it is made of. Last check: `M(q)` must be
/// positive definite at a sample state.
fn assemble(
    raw: RawRobot,
    options: &ChainOptions,
    joints: &[JointInfo],
    merged: &Merged,
    inertia: &[RigidInertia],
    warnings: Vec<String>,
) -> Result<SerialChain, UrdfError> {
    let order = merged.chain_order();
    let mut body_links = merged.body_links(&raw);
    let mut chain_bodies = Vec::with_capacity(order.len());
    let mut chain_joints = Vec::with_capacity(order.len());
    let mut chain_axes = Vec::with_capacity(order.len());
    let mut chain_links = Vec::with_capacity(order.len());
    for (k, &b) in order.iter().enumerate() {
        let p = &merged.bodies[b];
        debug_assert!(k == 0 || p.parent_body == Some(order[k - 1]));
        let info = &joints[p.joint];
        let Effective::Moving(axis) = info.effective else {
            unreachable!("bodies come from moving joints")
        };
        chain_bodies.push(Body {
            tree: p.placement,
            axis,
            inertia: inertia[b],
        });
        chain_axes.push(info.axis.into());
        chain_links.push(std::mem::take(&mut body_links[b]));
        chain_joints.push(chain_joint(&raw.joints[p.joint]));
    }
    let total_mass = chain_bodies.iter().map(|b| b.inertia.m).sum();
    let chain = SerialChain {
        name: raw.name,
        gravity: V3::from(options.gravity),
        bodies: chain_bodies,
        joints: chain_joints,
        total_mass,
        axes: chain_axes,
        links: chain_links,
        warnings,
    };
    chain.check_regular()?;
    Ok(chain)
}

/// A moving joint's name, kind and limits as the library sees them: a continuous joint has
/// no position range.
fn chain_joint(raw_joint: &RawJoint) -> Joint {
    let limit = raw_joint.limit;
    Joint {
        name: raw_joint.name.clone(),
        kind: match raw_joint.kind {
            RawKind::Revolute => JointKind::Revolute,
            RawKind::Continuous => JointKind::Continuous,
            _ => JointKind::Prismatic,
        },
        position: match raw_joint.kind {
            RawKind::Continuous => None,
            _ => limit.map(|l| (l.lower, l.upper)),
        },
        velocity: limit.map(|l| l.velocity),
        effort: limit.map(|l| l.effort),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Manipulator;

    #[test]
    fn axis_frame_is_a_rotation_with_z_along_the_axis() {
        for a in [
            V3::new(0.3, -0.4, 0.866),
            V3::new(1.0, 1.0, 0.5),
            V3::new(-1e-3, 0.0, -1.0),
        ] {
            let a = a.normalize();
            let r = axis_frame(&a);
            assert!((r.transpose() * r - M3::identity()).amax() < 1e-15);
            assert!((r.determinant() - 1.0).abs() < 1e-15);
            assert!((r.column(2) - a).amax() < 1e-16);
        }
        // Along a coordinate axis the frame is an exact signed permutation.
        for k in 0..3 {
            for s in [1.0, -1.0] {
                let a = V3::ith(k, s);
                let r = axis_frame(&a);
                assert_eq!(r.column(2), a);
                assert!(r.iter().all(|x| *x == 0.0 || x.abs() == 1.0), "{r}");
                assert_eq!(r.determinant(), 1.0);
            }
        }
    }

    /// Two point masses joined by a fixed joint: `M = Σ m r²` about the joint axis, whichever
    /// way the fixed joint and the moving axis are rotated.
    #[test]
    fn fixed_joints_merge_into_the_parent_body() {
        let text = r#"<robot name="r">
          <link name="base"/>
          <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
            <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
          <link name="tip"><inertial><origin xyz="0 0 0.4" rpy="0.3 0.2 0.1"/><mass value="2"/>
            <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
          <link name="frame_only"/>
          <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
            <origin rpy="1.5707963267948966 0 0"/><axis xyz="0 -1 0"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
          <joint name="weld" type="fixed"><parent link="arm"/><child link="tip"/>
            <origin xyz="0.6 0 -0.4" rpy="0 -0.7 0.2"/></joint>
          <joint name="tcp" type="fixed"><parent link="tip"/><child link="frame_only"/>
            <origin xyz="0 0 1"/></joint>
        </robot>"#;
        let robot = super::super::parse::parse(text).expect("parses");
        let chain = build(robot, &ChainOptions::default()).expect("builds");
        assert_eq!(chain.dof(), 1);
        assert_eq!(chain.total_mass(), 3.0);
        assert_eq!(chain.body_mass(0), 3.0);
        assert_eq!(chain.joint_axes(), &[[0.0, -1.0, 0.0]]);
        assert_eq!(chain.body_links(0), ["arm", "tip", "frame_only"]);
        // Tip in the arm frame: 0.6 x + Rot(0, −0.7, 0.2) (0, 0, 0.4) − 0.4 z; the axis is −y.
        let tip = Pose {
            rot: *nalgebra::Rotation3::from_euler_angles(0.0, -0.7, 0.2).matrix(),
            pos: V3::new(0.6, 0.0, -0.4),
        }
        .compose(&Pose {
            rot: M3::identity(),
            pos: V3::new(0.0, 0.0, 0.4),
        })
        .pos;
        let r2 = tip.x * tip.x + tip.z * tip.z;
        let mut m = [0.0];
        chain.mass_matrix(&mut chain.workspace(), &[0.4], &mut m);
        assert!(
            (m[0] - (0.25 + 2.0 * r2)).abs() < 1e-14,
            "{} vs {}",
            m[0],
            0.25 + 2.0 * r2
        );
    }
}
