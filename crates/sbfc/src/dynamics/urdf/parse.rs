//! URDF text → loose, unvalidated description ([`RawRobot`]): links, joints and their numbers.
//!
//! Only what dynamics needs is read: `<link>` (`<inertial>`: `<origin>`, `<mass>`, `<inertia>`)
//! and `<joint>` (`type`, `<parent>`, `<child>`, `<origin>`, `<axis>`, `<limit>`, `<mimic>`).
//! Visual, collision, transmission and simulator elements are ignored. Structural checks
//! (tree, branching, limits, masses) are done by the model builder.

use roxmltree::{Document, Node};

use super::UrdfError;
use super::spatial::{M3, Pose, V3};

/// URDF joint types, as written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RawKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

/// `<limit>`: `lower`, `upper` default to 0; `effort`, `velocity` are required by the URDF spec.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Limit {
    pub lower: f64,
    pub upper: f64,
    pub effort: f64,
    pub velocity: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawJoint {
    pub name: String,
    pub kind: RawKind,
    pub parent: String,
    pub child: String,
    /// `<origin>`: the joint frame in the parent link frame.
    pub origin: Pose,
    /// `<axis>` in the joint frame, not normalised; default `(1, 0, 0)`.
    pub axis: V3,
    pub limit: Option<Limit>,
    /// The joint named by `<mimic joint="…">`, if any.
    pub mimic: Option<String>,
}

/// `<inertial>`: mass `m` (kg) with centre of mass and principal frame `origin` in the link
/// frame, rotational inertia `inertia` (kg·m²) about the centre of mass in that frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Inertial {
    pub origin: Pose,
    pub mass: f64,
    pub inertia: M3,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawLink {
    pub name: String,
    pub inertial: Option<Inertial>,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawRobot {
    pub name: String,
    pub links: Vec<RawLink>,
    pub joints: Vec<RawJoint>,
}

/// Parse URDF text. Fails on malformed XML, a missing required element or attribute, a
/// malformed number, or a joint type other than revolute, continuous, prismatic, fixed.
pub(crate) fn parse(text: &str) -> Result<RawRobot, UrdfError> {
    let doc = Document::parse(text).map_err(|e| UrdfError::Xml(e.to_string()))?;
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(UrdfError::NotARobot {
            found: root.tag_name().name().to_string(),
        });
    }
    let mut robot = RawRobot {
        name: root.attribute("name").unwrap_or("").to_string(),
        links: Vec::new(),
        joints: Vec::new(),
    };
    for node in root.children().filter(Node::is_element) {
        match node.tag_name().name() {
            "link" => robot.links.push(link(&doc, node)?),
            "joint" => robot.joints.push(joint(&doc, node)?),
            _ => {}
        }
    }
    Ok(robot)
}

fn pos(doc: &Document, node: Node) -> (u32, u32) {
    let p = doc.text_pos_at(node.range().start);
    (p.row, p.col)
}

fn missing(doc: &Document, node: Node, context: &str, what: &'static str) -> UrdfError {
    let (line, column) = pos(doc, node);
    UrdfError::Missing {
        context: context.to_string(),
        what,
        line,
        column,
    }
}

fn attr<'a>(
    doc: &Document,
    node: Node<'a, '_>,
    name: &'static str,
    context: &str,
) -> Result<&'a str, UrdfError> {
    node.attribute(name)
        .ok_or_else(|| missing(doc, node, context, name))
}

fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(name))
}

/// `N` finite numbers separated by whitespace.
fn numbers<const N: usize>(
    doc: &Document,
    node: Node,
    value: &str,
    context: &str,
) -> Result<[f64; N], UrdfError> {
    let bad = || {
        let (line, column) = pos(doc, node);
        UrdfError::Number {
            context: context.to_string(),
            value: value.to_string(),
            line,
            column,
        }
    };
    let mut out = [0.0; N];
    let mut it = value.split_whitespace();
    for x in out.iter_mut() {
        *x = it
            .next()
            .and_then(|s| s.parse::<f64>().ok())
            .filter(|x| x.is_finite())
            .ok_or_else(bad)?;
    }
    if it.next().is_some() {
        return Err(bad());
    }
    Ok(out)
}

/// An optional attribute holding `N` numbers, with a default.
fn numbers_attr<const N: usize>(
    doc: &Document,
    node: Node,
    name: &'static str,
    context: &str,
    default: [f64; N],
) -> Result<[f64; N], UrdfError> {
    match node.attribute(name) {
        None => Ok(default),
        Some(v) => numbers(doc, node, v, &format!("{context}, attribute `{name}`")),
    }
}

fn number(doc: &Document, node: Node, name: &'static str, context: &str) -> Result<f64, UrdfError> {
    let v = attr(doc, node, name, context)?;
    Ok(numbers::<1>(doc, node, v, &format!("{context}, attribute `{name}`"))?[0])
}

/// `<origin xyz rpy>` (both default to zero): `R = Rz(yaw) Ry(pitch) Rx(roll)`, as URDF defines.
fn origin(doc: &Document, parent: Node, context: &str) -> Result<Pose, UrdfError> {
    let Some(node) = child(parent, "origin") else {
        return Ok(Pose::IDENTITY);
    };
    let context = format!("{context} <origin>");
    let xyz = numbers_attr(doc, node, "xyz", &context, [0.0; 3])?;
    let [r, p, y] = numbers_attr(doc, node, "rpy", &context, [0.0; 3])?;
    Ok(Pose {
        rot: super::spatial::rpy(r, p, y),
        pos: V3::from(xyz),
    })
}

fn link(doc: &Document, node: Node) -> Result<RawLink, UrdfError> {
    let name = attr(doc, node, "name", "<link>")?.to_string();
    let context = format!("link `{name}`");
    let inertial = match child(node, "inertial") {
        None => None,
        Some(inertial) => {
            let context = format!("{context} <inertial>");
            let origin = origin(doc, inertial, &context)?;
            let mass_node = child(inertial, "mass")
                .ok_or_else(|| missing(doc, inertial, &context, "<mass>"))?;
            let mass = number(doc, mass_node, "value", &format!("{context} <mass>"))?;
            let i_node = child(inertial, "inertia")
                .ok_or_else(|| missing(doc, inertial, &context, "<inertia>"))?;
            let ctx = format!("{context} <inertia>");
            let get = |a| number(doc, i_node, a, &ctx);
            let (ixx, ixy, ixz) = (get("ixx")?, get("ixy")?, get("ixz")?);
            let (iyy, iyz, izz) = (get("iyy")?, get("iyz")?, get("izz")?);
            Some(Inertial {
                origin,
                mass,
                inertia: M3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
            })
        }
    };
    Ok(RawLink { name, inertial })
}

fn joint(doc: &Document, node: Node) -> Result<RawJoint, UrdfError> {
    let name = attr(doc, node, "name", "<joint>")?.to_string();
    let context = format!("joint `{name}`");
    let kind = match attr(doc, node, "type", &context)? {
        "revolute" => RawKind::Revolute,
        "continuous" => RawKind::Continuous,
        "prismatic" => RawKind::Prismatic,
        "fixed" => RawKind::Fixed,
        other => {
            return Err(UrdfError::UnsupportedJoint {
                joint: name,
                kind: other.to_string(),
            });
        }
    };
    let link_of = |tag: &'static str| -> Result<String, UrdfError> {
        let c = child(node, tag).ok_or_else(|| missing(doc, node, &context, tag))?;
        Ok(attr(doc, c, "link", &format!("{context} <{tag}>"))?.to_string())
    };
    let parent = link_of("parent")?;
    let child_link = link_of("child")?;
    let origin = origin(doc, node, &context)?;
    let axis = match child(node, "axis") {
        None => V3::x(),
        Some(a) => V3::from(numbers_attr(
            doc,
            a,
            "xyz",
            &format!("{context} <axis>"),
            [1.0, 0.0, 0.0],
        )?),
    };
    let limit = match child(node, "limit") {
        None => None,
        Some(l) => {
            let ctx = format!("{context} <limit>");
            let [lower] = numbers_attr(doc, l, "lower", &ctx, [0.0])?;
            let [upper] = numbers_attr(doc, l, "upper", &ctx, [0.0])?;
            Some(Limit {
                lower,
                upper,
                effort: number(doc, l, "effort", &ctx)?,
                velocity: number(doc, l, "velocity", &ctx)?,
            })
        }
    };
    let mimic = match child(node, "mimic") {
        None => None,
        Some(m) => Some(attr(doc, m, "joint", &format!("{context} <mimic>"))?.to_string()),
    };
    Ok(RawJoint {
        name,
        kind,
        parent,
        child: child_link,
        origin,
        axis,
        limit,
        mimic,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(axis: usize, a: f64) -> M3 {
        let (s, c) = a.sin_cos();
        match axis {
            0 => M3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            1 => M3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            _ => M3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        }
    }

    const ONE_JOINT: &str = r#"<robot name="r">
      <link name="a"/>
      <link name="b"><inertial><origin xyz="1 2 3" rpy="0.1 0.2 0.3"/><mass value="2.5"/>
        <inertia ixx="1" ixy="0.1" ixz="0.2" iyy="2" iyz="0.3" izz="3"/></inertial></link>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
        <origin xyz="0.5 -0.5 1e-1" rpy="0.7 -0.4 1.9"/></joint>
      <gazebo><joint name="ignored" type="floating"/></gazebo>
    </robot>"#;

    /// URDF's `rpy` is `Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes x, y, z).
    #[test]
    fn origin_rpy_convention_and_defaults() {
        let robot = parse(ONE_JOINT).expect("parses");
        assert_eq!(robot.name, "r");
        let j = &robot.joints[0];
        let expect = rot(2, 1.9) * rot(1, -0.4) * rot(0, 0.7);
        assert!((j.origin.rot - expect).amax() < 1e-15);
        assert_eq!(j.origin.pos, V3::new(0.5, -0.5, 0.1));
        assert_eq!(j.axis, V3::x()); // the URDF default
        assert_eq!(j.kind, RawKind::Continuous);
        assert_eq!(j.limit, None);
        let inertial = robot.links[1].inertial.as_ref().expect("inertial");
        assert_eq!(inertial.mass, 2.5);
        assert_eq!(inertial.inertia[(0, 1)], 0.1);
        assert_eq!(inertial.inertia[(2, 1)], 0.3);
        assert_eq!(robot.links[0].inertial, None);
        assert_eq!(robot.joints.len(), 1); // elements outside <robot>'s children are ignored
    }

    #[test]
    fn number_errors_give_the_line() {
        let text = ONE_JOINT.replace("xyz=\"1 2 3\"", "xyz=\"1 2 3 4\"");
        match parse(&text) {
            Err(UrdfError::Number {
                context,
                line: 3,
                value,
                ..
            }) => {
                assert!(
                    context.starts_with("link `b` <inertial> <origin>"),
                    "{context}"
                );
                assert_eq!(value, "1 2 3 4");
            }
            other => panic!("{other:?}"),
        }
    }
}
