//! URDF serial-chain dynamics (docs/model.md): Pinocchio reference values, algorithms checked
//! against each other, the two-link URDF against the closed form, rejection of unsupported
//! URDFs, and no allocation in the hot calls.

mod common;
mod long_chain;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::fixtures::{panda, ur5};
use proptest::prelude::*;
use sbfc::dynamics::urdf::{ChainOptions, SerialChain, UrdfError};
use sbfc::dynamics::{Joint, JointKind, Manipulator, TwoLink};
use serde_json::Value;

// ---------------------------------------------------------------------------------------------
// A counting allocator: counts allocations made by the current thread only, so tests running in
// parallel do not disturb each other.

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// ---------------------------------------------------------------------------------------------
// Fixtures.

const UR5: &str = include_str!("../../../fixtures/urdf/ur5_robot.urdf");
const PANDA: &str = include_str!("../../../fixtures/urdf/panda.urdf");
const TWO_LINK: &str = include_str!("../../../fixtures/urdf/two_link.urdf");
const WELDED_ANTENNA: &str = include_str!("../../../fixtures/urdf/welded_antenna.urdf");
const UR5_REF: &str = include_str!("../../../fixtures/pinocchio/ur5.json");
const PANDA_REF: &str = include_str!("../../../fixtures/pinocchio/panda.json");
const MIXED_REF: &str = include_str!("../../../fixtures/pinocchio/mixed.json");

/// The tolerance of docs/model.md: `|a − b| ≤ 1e-9 · max(1, ‖b‖∞)`.
fn assert_close(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(1.0_f64, |s, x| s.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-9 * scale,
            "{what}[{i}]: {x} vs {y} (diff {:e}, scale {scale})",
            (x - y).abs()
        );
    }
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn options_of(fixture: &Value) -> ChainOptions {
    let g = vec_of(&fixture["gravity"]);
    ChainOptions {
        gravity: [g[0], g[1], g[2]],
        locked_joints: fixture["locked_joints"]
            .as_array()
            .expect("locked_joints")
            .iter()
            .map(|p| {
                (
                    p[0].as_str().expect("name").to_string(),
                    p[1].as_f64().expect("value"),
                )
            })
            .collect(),
    }
}

fn two_link() -> SerialChain {
    let options = ChainOptions {
        gravity: [0.0, -9.81, 0.0],
        ..ChainOptions::default()
    };
    SerialChain::from_urdf_str(TWO_LINK, &options).expect("two-link loads")
}

/// Every quantity of every state of a Pinocchio fixture.
fn check_fixture(text: &str, urdf: &str) {
    let fixture: Value = serde_json::from_str(text).expect("fixture JSON");
    let chain = SerialChain::from_urdf_str(urdf, &options_of(&fixture)).expect("URDF loads");
    let names: Vec<&str> = chain.joints().iter().map(|j| j.name.as_str()).collect();
    let expect_names: Vec<String> = fixture["joint_names"]
        .as_array()
        .expect("names")
        .iter()
        .map(|s| s.as_str().expect("name").to_string())
        .collect();
    assert_eq!(names, expect_names);
    let n = chain.dof();
    let mut ws = chain.workspace();
    let (mut m, mut h, mut g, mut tau, mut qdd) = (
        vec![0.0; n * n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let states = fixture["states"].as_array().expect("states");
    assert!(states.len() >= 20);
    for (k, s) in states.iter().enumerate() {
        let (q, qd, qdd_in, tau_in) = (
            vec_of(&s["q"]),
            vec_of(&s["qd"]),
            vec_of(&s["qdd"]),
            vec_of(&s["tau"]),
        );
        // Pinocchio's M is a row-major list of rows; ours is column-major.
        let rows: Vec<Vec<f64>> = s["M"].as_array().expect("M").iter().map(vec_of).collect();
        let m_ref: Vec<f64> = (0..n * n).map(|idx| rows[idx % n][idx / n]).collect();
        chain.mass_matrix(&mut ws, &q, &mut m);
        assert_close(&format!("state {k} M"), &m, &m_ref);
        chain.nonlinear_effects(&mut ws, &q, &qd, &mut h);
        assert_close(&format!("state {k} nle"), &h, &vec_of(&s["nle"]));
        chain.gravity_torque(&mut ws, &q, &mut g);
        assert_close(&format!("state {k} g"), &g, &vec_of(&s["g"]));
        chain.inverse_dynamics(&mut ws, &q, &qd, &qdd_in, &mut tau);
        assert_close(&format!("state {k} rnea"), &tau, &vec_of(&s["rnea"]));
        chain.forward_dynamics(&mut ws, &q, &qd, &tau_in, &mut qdd);
        assert_close(&format!("state {k} aba"), &qdd, &vec_of(&s["aba"]));
        let ke = chain.kinetic_energy(&mut ws, &q, &qd);
        assert_close(
            &format!("state {k} kinetic"),
            &[ke],
            &[s["kinetic"].as_f64().expect("kinetic")],
        );
        let pe = chain.potential_energy(&mut ws, &q);
        assert_close(
            &format!("state {k} potential"),
            &[pe],
            &[s["potential"].as_f64().expect("potential")],
        );
    }
}

#[test]
fn ur5_matches_pinocchio() {
    check_fixture(UR5_REF, UR5);
}

#[test]
fn panda_matches_pinocchio() {
    check_fixture(PANDA_REF, PANDA);
}

#[test]
fn mixed_chain_matches_pinocchio() {
    check_fixture(MIXED_REF, MIXED);
}

#[test]
#[allow(clippy::approx_constant)] // ±6.28318530718 is the URDF's printed limit, not 2π
fn limits_are_read_into_joints() {
    let arm = ur5();
    assert_eq!(arm.dof(), 6);
    assert_eq!(
        arm.joints()[0],
        Joint {
            name: "shoulder_pan_joint".into(),
            kind: JointKind::Revolute,
            position: Some((-6.28318530718, 6.28318530718)),
            velocity: Some(3.15),
            effort: Some(150.0),
        }
    );
    assert_eq!(arm.joints()[5].effort, Some(28.0));
    let p = panda();
    assert_eq!(p.dof(), 7);
    assert_eq!(p.joints()[3].position, Some((-3.0718, -0.0698)));
    assert_eq!(p.joints()[6].velocity, Some(2.61));
    assert_eq!(p.joints()[6].effort, Some(12.0));
    assert_eq!(p.name(), "panda");
    // Links 1–7, the hand (0.73 kg) and both fingers (0.015 kg each); not link 0 (welded).
    let links = 4.970684 + 0.646926 + 3.228604 + 3.587895 + 1.225946 + 1.666555 + 0.735522;
    assert!((p.total_mass() - (links + 0.73 + 0.03)).abs() < 1e-12);
}

// ---------------------------------------------------------------------------------------------
// A synthetic chain (see the comment in fixtures/urdf/mixed.urdf) that covers what UR5 and
// Panda do not: prismatic and continuous joints, skewed and reversed axes, rotated fixed
// joints, a locked joint at a non-zero value.

const MIXED: &str = include_str!("../../../fixtures/urdf/mixed.urdf");

fn mixed() -> SerialChain {
    let options = ChainOptions {
        gravity: [0.3, -1.0, -9.7],
        locked_joints: vec![("wrist_lock".into(), 0.6)],
    };
    SerialChain::from_urdf_str(MIXED, &options).expect("mixed chain loads")
}

/// `M(q)` column `j` equals `RNEA(q, 0, e_j) − G(q)` (RNEA is affine in `q̈`).
fn check_crba_columns(chain: &SerialChain, q: &[f64]) {
    let n = chain.dof();
    let mut ws = chain.workspace();
    let mut m = vec![0.0; n * n];
    chain.mass_matrix(&mut ws, q, &mut m);
    let zero = vec![0.0; n];
    let mut g = vec![0.0; n];
    chain.gravity_torque(&mut ws, q, &mut g);
    let mut tau = vec![0.0; n];
    for j in 0..n {
        let mut e = zero.clone();
        e[j] = 1.0;
        chain.inverse_dynamics(&mut ws, q, &zero, &e, &mut tau);
        let col: Vec<f64> = tau.iter().zip(&g).map(|(t, g)| t - g).collect();
        assert_close(&format!("M column {j}"), &m[n * j..n * (j + 1)], &col);
    }
}

/// `ABA(q, q̇, RNEA(q, q̇, q̈)) = q̈`, `RNEA(q, q̇, 0) = nle`, `RNEA(q, 0, 0) = G`,
/// `T = ½ q̇ᵀ M q̇`.
fn check_aba_rnea(chain: &SerialChain, q: &[f64], qd: &[f64], qdd: &[f64]) {
    let n = chain.dof();
    let mut ws = chain.workspace();
    let (mut tau, mut back, mut h, mut g) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    chain.inverse_dynamics(&mut ws, q, qd, qdd, &mut tau);
    chain.forward_dynamics(&mut ws, q, qd, &tau, &mut back);
    assert_close("ABA(RNEA(qdd))", &back, qdd);
    let zero = vec![0.0; n];
    chain.nonlinear_effects(&mut ws, q, qd, &mut h);
    chain.inverse_dynamics(&mut ws, q, qd, &zero, &mut tau);
    assert_close("nle", &h, &tau);
    chain.gravity_torque(&mut ws, q, &mut g);
    chain.inverse_dynamics(&mut ws, q, &zero, &zero, &mut tau);
    assert_close("g", &g, &tau);
    let mut m = vec![0.0; n * n];
    chain.mass_matrix(&mut ws, q, &mut m);
    let ke = chain.kinetic_energy(&mut ws, q, qd);
    let quad: f64 = (0..n)
        .map(|i| (0..n).map(|j| qd[i] * m[i + n * j] * qd[j]).sum::<f64>())
        .sum();
    assert_close("kinetic energy", &[ke], &[0.5 * quad]);
}

fn state_in(chain: &SerialChain, u: &[f64]) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .zip(u)
        .map(|(j, u)| {
            let (lo, hi) = j.sample_range();
            lo + (hi - lo) * u
        })
        .collect()
}

fn robots() -> Vec<SerialChain> {
    vec![ur5(), panda(), two_link(), mixed()]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn algorithms_agree(
        u in prop::collection::vec(0.0..1.0_f64, 7),
        qd in prop::collection::vec(-3.0..3.0_f64, 7),
        qdd in prop::collection::vec(-10.0..10.0_f64, 7),
    ) {
        for chain in robots() {
            let n = chain.dof();
            let q = state_in(&chain, &u[..n]);
            check_crba_columns(&chain, &q);
            check_aba_rnea(&chain, &q, &qd[..n], &qdd[..n]);
        }
    }

    /// `M(q)` is symmetric positive definite (Cholesky succeeds).
    #[test]
    fn mass_matrix_is_spd(u in prop::collection::vec(0.0..1.0_f64, 7)) {
        for chain in robots() {
            let n = chain.dof();
            let q = state_in(&chain, &u[..n]);
            let mut m = vec![0.0; n * n];
            chain.mass_matrix(&mut chain.workspace(), &q, &mut m);
            for i in 0..n {
                for j in 0..n {
                    prop_assert_eq!(m[i + n * j], m[j + n * i]);
                }
            }
            let mat = nalgebra::DMatrix::from_column_slice(n, n, &m);
            prop_assert!(mat.clone().cholesky().is_some(), "not positive definite: {}", mat);
        }
    }

    /// The two-link URDF is the closed-form `TwoLink::cdc2024()`: M, C q̇ + G, G, q̈, energies.
    #[test]
    fn two_link_urdf_is_cdc2024(
        q in prop::collection::vec(-4.0..4.0_f64, 2),
        qd in prop::collection::vec(-5.0..5.0_f64, 2),
        tau in prop::collection::vec(-80.0..80.0_f64, 2),
    ) {
        let (urdf, closed) = (two_link(), TwoLink::cdc2024());
        let (mut wu, mut wc) = (urdf.workspace(), closed.workspace());
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        urdf.mass_matrix(&mut wu, &q, &mut a);
        closed.mass_matrix(&mut wc, &q, &mut b);
        assert_close("M", &a, &b);
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        urdf.nonlinear_effects(&mut wu, &q, &qd, &mut a);
        closed.nonlinear_effects(&mut wc, &q, &qd, &mut b);
        assert_close("nle", &a, &b);
        urdf.gravity_torque(&mut wu, &q, &mut a);
        closed.gravity_torque(&mut wc, &q, &mut b);
        assert_close("G", &a, &b);
        urdf.forward_dynamics(&mut wu, &q, &qd, &tau, &mut a);
        closed.forward_dynamics(&mut wc, &q, &qd, &tau, &mut b);
        assert_close("FD", &a, &b);
        let ka = urdf.kinetic_energy(&mut wu, &q, &qd);
        let kb = closed.kinetic_energy(&mut wc, &q, &qd);
        assert_close("KE", &[ka], &[kb]);
        let pa = urdf.potential_energy(&mut wu, &q);
        let pb = closed.potential_energy(&mut wc, &q);
        assert_close("PE", &[pa], &[pb]);
    }
}

#[test]
fn two_link_joints_and_bound() {
    let (urdf, closed) = (two_link(), TwoLink::cdc2024());
    assert_eq!(urdf.joints(), closed.joints());
    // The sampled bound (I17) lies between the true maximum and 1.1 × it.
    let exact = closed.inverse_inertia_bound();
    let sampled = urdf.inverse_inertia_bound();
    assert!(
        sampled <= 1.1 * exact * (1.0 + 1e-12) && sampled >= exact,
        "{sampled} vs {exact}"
    );
}

/// `G(q) = ∂V/∂q` (central differences), and the power balance `d/dt (T + V) = q̇ᵀ τ` along
/// `q̈ = FD(q, q̇, τ)`: checks the Coriolis terms of prismatic, continuous and skewed joints
/// independently of RNEA.
#[test]
fn energy_derivatives_on_mixed_chain() {
    let chain = mixed();
    assert_eq!(chain.dof(), 4); // slide, spin, elbow, tool; wrist_lock is locked
    let kinds: Vec<JointKind> = chain.joints().iter().map(|j| j.kind).collect();
    assert_eq!(
        kinds,
        [
            JointKind::Prismatic,
            JointKind::Continuous,
            JointKind::Revolute,
            JointKind::Revolute
        ]
    );
    assert_eq!(chain.joints()[1].position, None);
    let mut ws = chain.workspace();
    let q = [0.2, -1.3, 0.7, 2.1];
    let qd = [0.4, 1.5, -2.0, 0.8];
    let tau = [15.0, -3.0, 2.0, 0.5];
    let h = 1e-5;
    let mut g = [0.0; 4];
    chain.gravity_torque(&mut ws, &q, &mut g);
    for j in 0..4 {
        let (mut qp, mut qm) = (q, q);
        qp[j] += h;
        qm[j] -= h;
        let dv = (chain.potential_energy(&mut ws, &qp) - chain.potential_energy(&mut ws, &qm))
            / (2.0 * h);
        assert!(
            (dv - g[j]).abs() < 1e-7 * g[j].abs().max(1.0),
            "dV/dq{j} {dv} vs G {}",
            g[j]
        );
    }
    let mut qdd = [0.0; 4];
    chain.forward_dynamics(&mut ws, &q, &qd, &tau, &mut qdd);
    let mut energy = |t: f64| {
        let qt: Vec<f64> = (0..4)
            .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
            .collect();
        let vt: Vec<f64> = (0..4).map(|i| qd[i] + qdd[i] * t).collect();
        chain.kinetic_energy(&mut ws, &qt, &vt) + chain.potential_energy(&mut ws, &qt)
    };
    let de = (energy(h) - energy(-h)) / (2.0 * h);
    let power: f64 = (0..4).map(|i| qd[i] * tau[i]).sum();
    assert!(
        (de - power).abs() < 1e-6 * power.abs().max(1.0),
        "dE/dt {de} vs power {power}"
    );
}

/// Locking UR5's elbow at θ gives the full model's `M`, `G` with that row and column removed.
#[test]
fn locked_joint_equals_full_model_slice() {
    let theta = 0.9;
    let locked = SerialChain::from_urdf_str(
        UR5,
        &ChainOptions {
            locked_joints: vec![("elbow_joint".into(), theta)],
            ..ChainOptions::default()
        },
    )
    .expect("locked UR5");
    assert_eq!(locked.dof(), 5);
    let full = ur5();
    let qf = [0.3, -1.1, theta, 0.5, -0.7, 1.9];
    let qr = [0.3, -1.1, 0.5, -0.7, 1.9];
    let keep = [0, 1, 3, 4, 5];
    let (mut mf, mut mr) = ([0.0; 36], [0.0; 25]);
    full.mass_matrix(&mut full.workspace(), &qf, &mut mf);
    locked.mass_matrix(&mut locked.workspace(), &qr, &mut mr);
    let slice: Vec<f64> = (0..25).map(|k| mf[keep[k % 5] + 6 * keep[k / 5]]).collect();
    assert_close("locked M", &mr, &slice);
    let (mut gf, mut gr) = ([0.0; 6], [0.0; 5]);
    full.gravity_torque(&mut full.workspace(), &qf, &mut gf);
    locked.gravity_torque(&mut locked.workspace(), &qr, &mut gr);
    let slice: Vec<f64> = keep.iter().map(|&i| gf[i]).collect();
    assert_close("locked G", &gr, &slice);
}

// ---------------------------------------------------------------------------------------------
// Rejections.

/// A URDF with joint `j1` (base → l1) and the given second link(s) and joint(s).
fn urdf_with(joint2: &str, link2: &str) -> String {
    format!(
        r#"<robot name="t">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  {link2}
  {joint2}
</robot>"#
    )
}

const L2: &str = r#"<link name="l2"><inertial><origin xyz="0.3 0 0"/><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>"#;
const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="10" velocity="1"/>"#;

/// Joint `j2` (l1 → l2) of the given type; its `<origin>` is on line 10 of `urdf_with`.
fn joint2(kind: &str, extra: &str) -> String {
    format!(
        r#"<joint name="j2" type="{kind}"><parent link="l1"/><child link="l2"/>
    <origin xyz="1 0 0"/><axis xyz="0 1 0"/>{extra}</joint>"#
    )
}

fn load(text: &str, locked: &[(&str, f64)]) -> Result<SerialChain, UrdfError> {
    SerialChain::from_urdf_str(
        text,
        &ChainOptions {
            locked_joints: locked.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
            ..ChainOptions::default()
        },
    )
}

#[test]
fn the_base_case_loads() {
    let chain = load(&urdf_with(&joint2("revolute", LIMIT), L2), &[]).expect("valid");
    assert_eq!(chain.dof(), 2);
}

type Check = fn(&UrdfError) -> bool;
/// What is tested, the URDF text, the locked joints, the expected error.
type Case = (&'static str, String, Vec<(&'static str, f64)>, Check);

#[test]
fn rejections_name_the_culprit() {
    let l2_mass = |mass: &str, inertia: &str| {
        format!(
            r#"<link name="l2"><inertial><mass value="{mass}"/><inertia {inertia}/></inertial></link>"#
        )
    };
    let diag = r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#;
    let not_psd = r#"ixx="0.1" ixy="0.5" ixz="0" iyy="0.1" iyz="0" izz="0.1""#;
    let branch = format!(
        r#"{L2}<link name="l3"><inertial><mass value="1"/><inertia {diag}/></inertial></link>
        <joint name="j3" type="revolute"><parent link="l1"/><child link="l3"/><origin xyz="0 1 0"/>
        <axis xyz="1 0 0"/>{LIMIT}</joint>"#
    );
    let mimic = format!(r#"{LIMIT}<mimic joint="j1"/>"#);
    let point_on_axis = r#"<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
        <origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;
    let point_mass = r#"<link name="l2"><inertial><mass value="2"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>"#;
    let good = urdf_with(&joint2("revolute", LIMIT), L2);
    let cases: Vec<Case> = vec![
        (
            "floating joint",
            urdf_with(&joint2("floating", ""), L2),
            vec![],
            |e| matches!(e, UrdfError::UnsupportedJoint { joint, kind } if joint == "j2" && kind == "floating"),
        ),
        (
            "planar joint",
            urdf_with(&joint2("planar", LIMIT), L2),
            vec![],
            |e| matches!(e, UrdfError::UnsupportedJoint { joint, kind } if joint == "j2" && kind == "planar"),
        ),
        (
            "moving branch",
            urdf_with(&joint2("revolute", LIMIT), &branch),
            vec![],
            |e| matches!(e, UrdfError::Branching { link, .. } if link == "l1"),
        ),
        (
            "unlocked mimic",
            urdf_with(&joint2("revolute", &mimic), L2),
            vec![],
            |e| matches!(e, UrdfError::Mimic { joint, mimicked } if joint == "j2" && mimicked == "j1"),
        ),
        (
            "revolute without limit",
            urdf_with(&joint2("revolute", ""), L2),
            vec![],
            |e| matches!(e, UrdfError::MissingLimit { joint, kind: "revolute" } if joint == "j2"),
        ),
        (
            "prismatic without limit",
            urdf_with(&joint2("prismatic", ""), L2),
            vec![],
            |e| matches!(e, UrdfError::MissingLimit { joint, kind: "prismatic" } if joint == "j2"),
        ),
        (
            "negative mass",
            urdf_with(&joint2("revolute", LIMIT), &l2_mass("-1", diag)),
            vec![],
            |e| matches!(e, UrdfError::NegativeMass { link, mass } if link == "l2" && *mass == -1.0),
        ),
        (
            "inertia not PSD",
            urdf_with(&joint2("revolute", LIMIT), &l2_mass("1", not_psd)),
            vec![],
            |e| {
                matches!(e, UrdfError::InertiaNotPsd { link, min_eigenvalue }
                    if link == "l2" && *min_eigenvalue < -0.3)
            },
        ),
        (
            "unknown locked joint",
            good.clone(),
            vec![("elbow", 0.0)],
            |e| matches!(e, UrdfError::UnknownLockedJoint { joint } if joint == "elbow"),
        ),
        (
            "massless last link",
            urdf_with(&joint2("revolute", LIMIT), r#"<link name="l2"/>"#),
            vec![],
            |e| matches!(e, UrdfError::SingularMassMatrix { joint, .. } if joint == "j2"),
        ),
        (
            "point mass on the last axis",
            urdf_with(point_on_axis, point_mass),
            vec![],
            |e| matches!(e, UrdfError::SingularMassMatrix { joint, .. } if joint == "j2"),
        ),
        (
            "malformed number",
            urdf_with(
                &joint2("revolute", LIMIT).replace(r#"xyz="1 0 0""#, r#"xyz="1 0x 0""#),
                L2,
            ),
            vec![],
            |e| {
                matches!(e, UrdfError::Number { context, value, line: 10, .. }
                    if context.contains("joint `j2`") && context.contains("xyz") && value == "1 0x 0")
            },
        ),
        (
            "too few numbers",
            urdf_with(
                &joint2("revolute", LIMIT).replace(r#"xyz="0 1 0""#, r#"xyz="0 1""#),
                L2,
            ),
            vec![],
            |e| matches!(e, UrdfError::Number { context, .. } if context.contains("joint `j2` <axis>")),
        ),
        (
            "non-finite number",
            urdf_with(&joint2("revolute", LIMIT), &l2_mass("NaN", diag)),
            vec![],
            |e| {
                matches!(e, UrdfError::Number { context, .. }
                    if context.contains("link `l2` <inertial> <mass>"))
            },
        ),
        (
            "missing effort",
            urdf_with(
                &joint2("revolute", r#"<limit lower="-1" upper="1" velocity="1"/>"#),
                L2,
            ),
            vec![],
            |e| {
                matches!(e, UrdfError::Missing { context, what: "effort", .. }
                    if context.contains("joint `j2`"))
            },
        ),
        (
            "unknown link",
            urdf_with(&joint2("revolute", LIMIT), ""),
            vec![],
            |e| matches!(e, UrdfError::UnknownLink { joint, link } if joint == "j2" && link == "l2"),
        ),
        (
            "zero axis",
            urdf_with(
                &joint2("revolute", LIMIT).replace(r#"xyz="0 1 0""#, r#"xyz="0 0 0""#),
                L2,
            ),
            vec![],
            |e| matches!(e, UrdfError::ZeroAxis { joint } if joint == "j2"),
        ),
        (
            "everything locked",
            good.clone(),
            vec![("j1", 0.0), ("j2", 0.0)],
            |e| matches!(e, UrdfError::AllLocked { locked } if locked == &["j1", "j2"]),
        ),
        (
            "locked twice",
            good.clone(),
            vec![("j2", 0.0), ("j2", 0.1)],
            |e| matches!(e, UrdfError::LockedTwice { joint } if joint == "j2"),
        ),
        (
            "not XML",
            r#"<robot><link name="a"></robot>"#.to_string(),
            vec![],
            |e| matches!(e, UrdfError::Xml(_)),
        ),
        (
            "not a robot",
            "<sdf/>".to_string(),
            vec![],
            |e| matches!(e, UrdfError::NotARobot { found } if found == "sdf"),
        ),
        (
            "two roots",
            urdf_with(
                &joint2("revolute", LIMIT),
                &format!(r#"{L2}<link name="stray"/>"#),
            ),
            vec![],
            |e| matches!(e, UrdfError::NotATree { reason } if reason.contains("stray")),
        ),
        (
            "duplicate link",
            urdf_with(&joint2("revolute", LIMIT), &format!("{L2}{L2}")),
            vec![],
            |e| matches!(e, UrdfError::Duplicate { what: "link", name } if name == "l2"),
        ),
    ];
    for (what, text, locked, check) in cases {
        match load(&text, &locked) {
            Ok(_) => panic!("{what}: accepted"),
            Err(e) => {
                assert!(check(&e), "{what}: wrong error {e:?}");
                assert!(!e.to_string().is_empty());
            }
        }
    }
}

/// What is *not* an error: a fixed side branch with only mass, a locked mimic joint, a locked
/// moving branch, a continuous joint without `<limit>`.
#[test]
fn acceptable_structures_load() {
    let side_mass = format!(
        r#"{L2}<link name="weight"><inertial><mass value="3"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
        <joint name="weld" type="fixed"><parent link="l1"/><child link="weight"/>
        <origin xyz="0 0.2 0"/></joint>"#
    );
    let chain =
        load(&urdf_with(&joint2("revolute", LIMIT), &side_mass), &[]).expect("fixed branch");
    assert_eq!(chain.dof(), 2);
    assert!((chain.total_mass() - 5.0).abs() < 1e-15);

    let mimic = urdf_with(
        &joint2("revolute", &format!(r#"{LIMIT}<mimic joint="j1"/>"#)),
        L2,
    );
    let chain = load(&mimic, &[("j2", 0.1)]).expect("locked mimic");
    assert_eq!(chain.dof(), 1);

    let branch = format!(
        r#"{L2}<link name="l3"><inertial><mass value="1"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
        <joint name="j3" type="prismatic"><parent link="l1"/><child link="l3"/>
        <axis xyz="1 0 0"/>{LIMIT}</joint>"#
    );
    let chain = load(
        &urdf_with(&joint2("revolute", LIMIT), &branch),
        &[("j3", 0.2)],
    )
    .expect("locked branch");
    assert_eq!(chain.dof(), 2);

    let chain = load(&urdf_with(&joint2("continuous", ""), L2), &[]).expect("continuous");
    assert_eq!(chain.joints()[1].kind, JointKind::Continuous);
    assert_eq!(chain.joints()[1].effort, None);
}

// ---------------------------------------------------------------------------------------------

#[test]
fn hot_calls_do_not_allocate() {
    for chain in [panda(), mixed()] {
        let n = chain.dof();
        let mut ws = chain.workspace();
        let q = state_in(&chain, &vec![0.3; n]);
        let (qd, qdd, tau) = (vec![0.5; n], vec![-1.0; n], vec![2.0; n]);
        let (mut m, mut out) = (vec![0.0; n * n], vec![0.0; n]);
        let before = allocations();
        for _ in 0..3 {
            chain.mass_matrix(&mut ws, &q, &mut m);
            chain.forward_dynamics(&mut ws, &q, &qd, &tau, &mut out);
            chain.inverse_dynamics(&mut ws, &q, &qd, &qdd, &mut out);
            chain.nonlinear_effects(&mut ws, &q, &qd, &mut out);
            chain.gravity_torque(&mut ws, &q, &mut out);
            std::hint::black_box(chain.kinetic_energy(&mut ws, &q, &qd));
            std::hint::black_box(chain.potential_energy(&mut ws, &q));
        }
        assert_eq!(
            allocations() - before,
            0,
            "{}: allocated in a hot call",
            chain.name()
        );
        // The counter does count: creating a workspace allocates.
        let before = allocations();
        std::hint::black_box(chain.workspace());
        assert!(allocations() > before);
    }
}

/// Issue 10, item 5: a 1000-joint chain took forever (the `I_min = auto` bound did 10 000 dense
/// eigendecompositions, and building had quadratic look-ups). It now builds and bounds in about
/// `O(n²)`; its dynamics stay right: CRBA columns are RNEA's, ABA inverts RNEA.
#[test]
fn long_urdf_chains_do_not_hang() {
    let n = 1000;
    let chain =
        SerialChain::from_urdf_str(&long_chain::long_chain_urdf(n), &ChainOptions::default())
            .expect("a long chain loads");
    assert_eq!(chain.dof(), n);
    assert_eq!(chain.joints()[n - 1].name, "j999");
    assert_eq!(chain.body_links(n - 1), ["l999"]);
    assert!((chain.total_mass() - n as f64).abs() < 1e-9);
    let u: Vec<f64> = (0..n).map(|i| (i as f64 * 0.618).fract()).collect();
    let q = state_in(&chain, &u);
    check_crba_columns(&chain, &q);
    let qd: Vec<f64> = (0..n).map(|i| 0.01 * (i % 7) as f64 - 0.03).collect();
    let qdd: Vec<f64> = (0..n).map(|i| 0.02 * (i % 5) as f64 - 0.04).collect();
    check_aba_rnea(&chain, &q, &qd, &qdd);
    // The bound (a Lanczos estimate here; `long_chain_bound_matches_dense_eigenvalues` checks
    // its accuracy) is of the size of `M` at a state drawn from the same box: λmax(M(q)) lies
    // between the largest diagonal entry and the trace.
    let (samples, steps) = chain.inertia_bound_sampling();
    assert_eq!((samples, steps), (5, Some(32)));
    let bound = chain.inverse_inertia_bound() / sbfc::dynamics::INERTIA_SAFETY;
    let mut m = vec![0.0; n * n];
    chain.mass_matrix(&mut chain.workspace(), &q, &mut m);
    let diag = (0..n).map(|i| m[i * (n + 1)]);
    let (largest, trace) = (diag.clone().fold(0.0, f64::max), diag.sum::<f64>());
    assert!(
        bound.is_finite() && bound >= 0.1 * largest && bound <= 10.0 * trace,
        "{bound} vs [{largest}, {trace}]"
    );
}

/// Past 24 joints each sample's `λmax` is a Lanczos estimate: on a 40-joint chain it equals the
/// dense eigenvalues' over the same seeded samples.
#[test]
fn long_chain_bound_matches_dense_eigenvalues() {
    let chain =
        SerialChain::from_urdf_str(&long_chain::long_chain_urdf(40), &ChainOptions::default())
            .expect("loads");
    let (samples, steps) = chain.inertia_bound_sampling();
    assert_eq!((samples, steps), (3600, Some(32)));
    let dense =
        sbfc::dynamics::sampled_max_eigenvalue(&chain, samples, 0) * sbfc::dynamics::INERTIA_SAFETY;
    let lanczos = chain.inverse_inertia_bound();
    assert!(
        (lanczos - dense).abs() <= 1e-10 * dense,
        "{lanczos} vs {dense}"
    );
}

/// Issue 10, item 7: a `<limit>` with lower > upper was only caught later, as a reference
/// outside the limits; it is a URDF error naming the joint and its limit.
#[test]
fn inverted_urdf_limits_name_the_joint() {
    let inverted = r#"<limit lower="1" upper="-1" effort="10" velocity="1"/>"#;
    let e = load(&urdf_with(&joint2("revolute", inverted), L2), &[]).unwrap_err();
    assert_eq!(
        e,
        UrdfError::InvertedLimit {
            joint: "j2".into(),
            lower: 1.0,
            upper: -1.0
        }
    );
    assert!(
        e.to_string()
            .contains("joint `j2`: <limit> lower 1 is above upper -1"),
        "{e}"
    );
}

/// Issue 10, item 7: a link of mass 1e300 made `M(q)` overflow, reported as "singular, joint
/// moves no inertia"; the mass (or inertia) out of range is named with its link and value.
#[test]
fn urdf_mass_1e300_is_out_of_range_not_singular() {
    let heavy = L2.replace(r#"<mass value="1"/>"#, r#"<mass value="1e300"/>"#);
    let e = load(&urdf_with(&joint2("revolute", LIMIT), &heavy), &[]).unwrap_err();
    assert!(
        matches!(&e, UrdfError::InertialOutOfRange { link, what: "mass", value, .. }
            if link == "l2" && *value == 1e300),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .contains("link `l2`: mass 1e300 kg is out of the range"),
        "{e}"
    );
    let big_i = L2.replace(r#"iyy="0.1""#, r#"iyy="1e200""#);
    let e = load(&urdf_with(&joint2("revolute", LIMIT), &big_i), &[]).unwrap_err();
    assert!(
        matches!(&e, UrdfError::InertialOutOfRange { link, what: "iyy", .. } if link == "l2"),
        "{e:?}"
    );
    // Origins far out overflow `M` too: named as an overflow, not as a joint moving no inertia.
    let far = joint2("revolute", LIMIT).replace(r#"xyz="1 0 0""#, r#"xyz="1e300 0 0""#);
    let e = load(&urdf_with(&far, L2), &[]).unwrap_err();
    assert!(matches!(e, UrdfError::NonFiniteMassMatrix { .. }), "{e:?}");
}

/// Issue 10, item 8: a link welded to the root (dropped: no dynamic effect) with a non-physical
/// inertia, like Tiago's antenna, blocked the whole robot; it is now a warning and the arm loads.
#[test]
fn a_welded_link_with_a_non_physical_inertia_is_a_warning() {
    let chain = load(WELDED_ANTENNA, &[]).expect("the arm loads");
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.total_mass(), 1.5); // the antenna does not count
    let [warning] = chain.warnings() else {
        panic!("{:?}", chain.warnings())
    };
    assert!(
        warning.starts_with("link `antenna`: inertia is not positive semi-definite")
            && warning.contains("welded to the root link `base`"),
        "{warning}"
    );
    // What moves is still validated: the same inertia on the forearm is an error.
    let moving = WELDED_ANTENNA.replace(r#"ixx="0.005" ixy="0""#, r#"ixx="0.005" ixy="0.05""#);
    let e = load(&moving, &[]).unwrap_err();
    assert!(
        matches!(&e, UrdfError::InertiaNotPsd { link, .. } if link == "forearm"),
        "{e:?}"
    );
    assert!(
        load(&urdf_with(&joint2("revolute", LIMIT), L2), &[])
            .unwrap()
            .warnings()
            .is_empty()
    );
}

/// Issue 10, item 8: `--lock` (and `robot.locked_joints`) accepted values outside the joint's
/// limits; a revolute or prismatic joint is locked inside them, a continuous one anywhere.
#[test]
fn locked_values_outside_the_limits_are_rejected() {
    let good = urdf_with(&joint2("revolute", LIMIT), L2);
    let e = load(&good, &[("j2", 1.5)]).unwrap_err();
    assert_eq!(
        e,
        UrdfError::LockedOutOfLimits {
            joint: "j2".into(),
            value: 1.5,
            lower: -1.0,
            upper: 1.0
        }
    );
    assert!(
        e.to_string()
            .contains("locked joint `j2` = 1.5 is outside its limits [-1, 1]"),
        "{e}"
    );
    let prismatic = urdf_with(&joint2("prismatic", LIMIT), L2);
    assert!(matches!(
        load(&prismatic, &[("j2", -1.01)]),
        Err(UrdfError::LockedOutOfLimits { .. })
    ));
    assert_eq!(load(&good, &[("j2", 1.0)]).expect("at the limit").dof(), 1);
    let continuous = urdf_with(&joint2("continuous", ""), L2);
    assert_eq!(
        load(&continuous, &[("j2", 7.0)]).expect("no limits").dof(),
        1
    );
}

/// Issue 10, item 8: a URDF whose joints are all fixed was said to have "no moving joint left
/// after locking" when nothing was locked.
#[test]
fn no_moving_joint_is_not_blamed_on_locking() {
    let fixed =
        urdf_with(&joint2("fixed", ""), L2).replace(r#"type="revolute""#, r#"type="fixed""#);
    let e = load(&fixed, &[]).unwrap_err();
    assert_eq!(e, UrdfError::NoMovingJoint);
    assert!(!e.to_string().contains("lock"), "{e}");
}

/// The regularity check reads ABA's pivots from the tip: a joint in the middle that moves no
/// inertia (a point mass on its axis, behind a prismatic joint along it) is still the one named.
#[test]
fn a_middle_joint_moving_no_inertia_is_named() {
    let text = r#"<robot name="t">
  <link name="base"/><link name="l1"/>
  <link name="l2"><inertial><mass value="2"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="spin" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let e = load(text, &[]).unwrap_err();
    assert!(
        matches!(&e, UrdfError::SingularMassMatrix { joint, .. } if joint == "spin"),
        "{e:?}"
    );
}

/// The stick figure of a URDF chain is rigid: the distance between successive points does not
/// depend on q (every link is one rigid body), and the root stays at the origin.
#[test]
fn skeleton_links_keep_their_lengths() {
    let ur5 = SerialChain::from_urdf_str(UR5, &ChainOptions::default()).unwrap();
    let zero = ur5.skeleton(&[0.0; 6]);
    assert_eq!(zero.len(), 6 + 2);
    let q = [0.3, -1.2, 1.4, -1.6, -1.57, 0.7];
    let moved = ur5.skeleton(&q);
    assert_eq!(moved[0], [0.0; 3]);
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    for k in 1..zero.len() {
        let (l0, l1) = (dist(zero[k - 1], zero[k]), dist(moved[k - 1], moved[k]));
        assert!((l0 - l1).abs() < 1e-12, "segment {k}: {l0} vs {l1}");
    }
    assert!(dist(zero[3], moved[3]) > 0.1, "the elbow moved");
}
