//! Loose [`RawRobot`] → validated [`SerialChain`]: lock joints, merge fixed joints into their
//! parent bodies, check that what is left is a serial chain, fold each joint axis into its body
//! frame (so every joint moves about or along its local z axis).

use std::collections::HashMap;

use nalgebra::SymmetricEigen;

use super::parse::{RawJoint, RawKind, RawRobot};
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

/// A rotation whose z column is the unit vector `a`: the columns are the body axes in joint
/// coordinates. Exact (a signed permutation) for an axis along a coordinate axis.
fn axis_frame(a: &V3) -> M3 {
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
            rot: *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(*a), value)
                .matrix(),
            pos: V3::zeros(),
        },
        RawKind::Fixed => Pose::IDENTITY,
    }
}

pub(crate) fn build(raw: RawRobot, options: &ChainOptions) -> Result<SerialChain, UrdfError> {
    if options.gravity.iter().any(|g| !g.is_finite()) {
        return Err(UrdfError::Gravity {
            gravity: options.gravity,
        });
    }
    // Names → indices, with duplicates rejected.
    let mut link_index = HashMap::with_capacity(raw.links.len());
    for (i, l) in raw.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(UrdfError::Duplicate {
                what: "link",
                name: l.name.clone(),
            });
        }
    }
    let mut joint_index = HashMap::with_capacity(raw.joints.len());
    for (i, j) in raw.joints.iter().enumerate() {
        if joint_index.insert(j.name.as_str(), i).is_some() {
            return Err(UrdfError::Duplicate {
                what: "joint",
                name: j.name.clone(),
            });
        }
    }

    // Locked joints become fixed at their value.
    let mut locked: Vec<Option<f64>> = vec![None; raw.joints.len()];
    for (name, value) in &options.locked_joints {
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

    // Per joint: validated effective type and unit axis.
    let mut effective = Vec::with_capacity(raw.joints.len());
    let mut axes = Vec::with_capacity(raw.joints.len());
    for (j, joint) in raw.joints.iter().enumerate() {
        let norm = joint.axis.norm();
        let moving = joint.kind != RawKind::Fixed;
        if moving && (norm == 0.0 || !norm.is_finite()) {
            return Err(UrdfError::ZeroAxis {
                joint: joint.name.clone(),
            });
        }
        axes.push(if moving { joint.axis / norm } else { V3::z() });
        let eff = match (joint.kind, locked[j]) {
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
        effective.push(eff);
    }

    // Tree: every link has at most one parent joint, exactly one root, all reachable.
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
    let roots: Vec<usize> = (0..raw.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(UrdfError::NotATree {
                reason: if raw.links.is_empty() {
                    "there is no link".to_string()
                } else {
                    "there is no root link (a cycle)".to_string()
                },
            });
        }
        [a, b, ..] => {
            return Err(UrdfError::NotATree {
                reason: format!(
                    "several root links, e.g. `{}` and `{}`",
                    raw.links[*a].name, raw.links[*b].name
                ),
            });
        }
    };

    // Walk the tree depth-first from the root. Each link gets its body (None = the root body,
    // welded to the world) and its placement in that body's frame.
    let mut body_of: Vec<Option<Option<usize>>> = vec![None; raw.links.len()];
    let mut in_body: Vec<Pose> = vec![Pose::IDENTITY; raw.links.len()];
    // The moving joint leaving each body (index into `raw.joints`), per body; root first.
    let mut root_child: Option<usize> = None;
    struct Pending {
        joint: usize,
        parent_body: Option<usize>,
        placement: Pose,
    }
    let mut bodies: Vec<Pending> = Vec::new();
    let mut body_child: Vec<Option<usize>> = Vec::new();
    let mut stack = vec![root];
    body_of[root] = Some(None);
    while let Some(l) = stack.pop() {
        let body = body_of[l].expect("visited links have a body");
        for &j in &children[l] {
            let joint: &RawJoint = &raw.joints[j];
            let c = link_index[joint.child.as_str()];
            let at_origin = in_body[l].compose(&joint.origin);
            match effective[j] {
                Effective::Fixed => {
                    let lock =
                        locked[j].map_or(Pose::IDENTITY, |v| joint_motion(joint.kind, &axes[j], v));
                    body_of[c] = Some(body);
                    in_body[c] = at_origin.compose(&lock);
                }
                Effective::Moving(_) => {
                    let slot = match body {
                        None => &mut root_child,
                        Some(b) => &mut body_child[b],
                    };
                    if let Some(first) = *slot {
                        let link = match body {
                            None => &raw.links[root].name,
                            Some(b) => &raw.joints[bodies[b].joint].child,
                        };
                        return Err(UrdfError::Branching {
                            link: link.clone(),
                            first: raw.joints[first].name.clone(),
                            second: joint.name.clone(),
                        });
                    }
                    *slot = Some(j);
                    let frame = axis_frame(&axes[j]);
                    bodies.push(Pending {
                        joint: j,
                        parent_body: body,
                        placement: at_origin.compose(&Pose {
                            rot: frame,
                            pos: V3::zeros(),
                        }),
                    });
                    body_child.push(None);
                    body_of[c] = Some(Some(bodies.len() - 1));
                    // The child link frame in the new body frame (the body frame is the joint
                    // frame turned so that z is the axis).
                    in_body[c] = Pose {
                        rot: frame.transpose(),
                        pos: V3::zeros(),
                    };
                }
            }
            stack.push(c);
        }
    }
    if let Some(l) = body_of.iter().position(Option::is_none) {
        return Err(UrdfError::NotATree {
            reason: format!("link `{}` is not connected to the root", raw.links[l].name),
        });
    }
    if bodies.is_empty() {
        return Err(UrdfError::NoMovingJoint);
    }

    // Validate inertials and sum them into their bodies.
    let mut inertia = vec![RigidInertia::ZERO; bodies.len()];
    for (l, link) in raw.links.iter().enumerate() {
        let Some(inertial) = &link.inertial else {
            continue;
        };
        if inertial.mass < 0.0 {
            return Err(UrdfError::NegativeMass {
                link: link.name.clone(),
                mass: inertial.mass,
            });
        }
        let eig = SymmetricEigen::new(inertial.inertia).eigenvalues.min();
        let scale = inertial.inertia.trace().abs().max(1.0);
        if eig < -PSD_TOL * scale {
            return Err(UrdfError::InertiaNotPsd {
                link: link.name.clone(),
                min_eigenvalue: eig,
            });
        }
        let Some(Some(b)) = body_of[l] else {
            continue; // welded to the world: no dynamic effect
        };
        let frame = in_body[l].compose(&inertial.origin);
        let i_com = frame.rot * inertial.inertia * frame.rot.transpose();
        let y = RigidInertia::from_com(inertial.mass, &frame.pos, &i_com);
        inertia[b] = inertia[b].add(&y);
    }

    // Order the bodies along the chain, root outwards.
    let mut order = Vec::with_capacity(bodies.len());
    let mut next = root_child;
    while let Some(j) = next {
        let b = bodies
            .iter()
            .position(|p| p.joint == j)
            .expect("body of joint");
        order.push(b);
        next = body_child[b];
    }
    debug_assert_eq!(order.len(), bodies.len());
    let mut chain_bodies = Vec::with_capacity(order.len());
    let mut joints = Vec::with_capacity(order.len());
    let mut chain_axes = Vec::with_capacity(order.len());
    let mut chain_links = Vec::with_capacity(order.len());
    for (k, &b) in order.iter().enumerate() {
        let p = &bodies[b];
        debug_assert!(k == 0 || p.parent_body == Some(order[k - 1]));
        let raw_joint = &raw.joints[p.joint];
        let Effective::Moving(axis) = effective[p.joint] else {
            unreachable!("bodies come from moving joints")
        };
        chain_bodies.push(Body {
            tree: p.placement,
            axis,
            inertia: inertia[b],
        });
        chain_axes.push(axes[p.joint].into());
        let child = &raw_joint.child;
        let mut links = vec![child.clone()];
        links.extend(
            raw.links
                .iter()
                .enumerate()
                .filter(|&(l, link)| body_of[l] == Some(Some(b)) && &link.name != child)
                .map(|(_, link)| link.name.clone()),
        );
        chain_links.push(links);
        let limit = raw_joint.limit;
        joints.push(Joint {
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
        });
    }
    let total_mass = chain_bodies.iter().map(|b| b.inertia.m).sum();
    let chain = SerialChain {
        name: raw.name,
        gravity: V3::from(options.gravity),
        bodies: chain_bodies,
        joints,
        total_mass,
        axes: chain_axes,
        links: chain_links,
    };
    chain.check_regular()?;
    Ok(chain)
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
