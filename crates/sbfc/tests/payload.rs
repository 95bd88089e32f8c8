//! A payload picked up during a run (docs/simulation.md, "Payload"): the loaded models against
//! closed forms and a hand-merged URDF, and the switch in the simulator.

mod common;

use common::Trace;
use common::fixtures::case_study;
use sbfc::dynamics::{ChainOptions, Manipulator, SerialChain, TwoLink};
use sbfc::sim::batch::BatchSimulator;
use sbfc::sim::{Payload, Simulator};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

const STATES: [[f64; 2]; 4] = [[0.0, 0.0], [0.3, -1.1], [-2.0, 2.5], [1.4, 0.7]];

#[test]
fn a_point_mass_at_the_tip_of_the_case_study_arm_has_the_closed_form_m_and_g() {
    // The case study's arm is point masses m1, m2 at the link ends: the payload adds to m2.
    let (m1, m2, l1, l2, g, mp) = (1.0, 1.0, 1.0, 0.8, 9.81, 0.7);
    let arm = TwoLink::cdc2024().with_payload(mp, [l2, 0.0, 0.0]).unwrap();
    let m2p = m2 + mp;
    let mut ws = arm.workspace();
    for q in STATES {
        let c2 = q[1].cos();
        let mut m = [0.0; 4];
        arm.mass_matrix(&mut ws, &q, &mut m);
        let m11 = m1 * l1 * l1 + m2p * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2);
        let m12 = m2p * (l2 * l2 + l1 * l2 * c2);
        let m22 = m2p * l2 * l2;
        for (a, b) in m.iter().zip([m11, m12, m12, m22]) {
            assert!(close(*a, b), "{m:?} vs {b} at {q:?}");
        }
        let mut gt = [0.0; 2];
        arm.gravity_torque(&mut ws, &q, &mut gt);
        let c12 = (q[0] + q[1]).cos();
        let g2 = m2p * l2 * g * c12;
        let g1 = (m1 + m2p) * l1 * g * q[0].cos() + g2;
        assert!(close(gt[0], g1) && close(gt[1], g2), "{gt:?} at {q:?}");
    }
}

#[test]
fn a_point_mass_on_a_link_with_inertia_adds_its_own_energy() {
    // Link 2 with its mass off the tip and a rotational inertia; the payload anywhere on the
    // link axis, and off the plane (z: no planar effect).
    let arm = TwoLink::new([1.2, 0.9], [0.7, 0.6], [0.3, 0.25], [0.05, 0.02], 9.81).unwrap();
    let (mp, x) = (0.4, 0.45);
    let loaded = arm.with_payload(mp, [x, 0.0, 0.3]).unwrap();
    let (mut ws, mut wl) = (arm.workspace(), loaded.workspace());
    for (q, qd) in STATES
        .iter()
        .zip([[0.5, -0.3], [1.0, 2.0], [-0.7, 0.1], [0.0, -1.5]])
    {
        // The payload's position and velocity in the plane.
        let (a1, a12) = (q[0], q[0] + q[1]);
        let p = [
            0.7 * a1.cos() + x * a12.cos(),
            0.7 * a1.sin() + x * a12.sin(),
        ];
        let v = [
            -0.7 * a1.sin() * qd[0] - x * a12.sin() * (qd[0] + qd[1]),
            0.7 * a1.cos() * qd[0] + x * a12.cos() * (qd[0] + qd[1]),
        ];
        let ke = arm.kinetic_energy(&mut ws, q, &qd) + 0.5 * mp * (v[0] * v[0] + v[1] * v[1]);
        let pe = arm.potential_energy(&mut ws, q) + mp * 9.81 * p[1];
        assert!(close(loaded.kinetic_energy(&mut wl, q, &qd), ke));
        assert!(close(loaded.potential_energy(&mut wl, q), pe));
    }
    // No mass: the same arm.
    assert_eq!(arm.with_payload(0.0, [x, 0.0, 0.0]).unwrap(), arm);
}

#[test]
fn a_two_link_payload_off_the_link_axis_is_refused() {
    let e = TwoLink::cdc2024()
        .with_payload(1.0, [0.5, 0.1, 0.0])
        .unwrap_err();
    assert!(e.to_string().contains("payload.com"), "{e}");
    let e = TwoLink::cdc2024()
        .with_payload(5.0, [-1.0, 0.0, 0.0])
        .unwrap_err();
    assert!(e.to_string().contains("payload.com"), "{e}");
    let e = TwoLink::cdc2024()
        .with_payload(-1.0, [0.5, 0.0, 0.0])
        .unwrap_err();
    assert!(e.to_string().contains("payload.mass"), "{e}");
}

/// A two-joint arm whose last link has `inertial` (the text of its `<inertial>`), a tool welded
/// to it, and a last joint about y (so the body frame is not the link frame).
fn arm_urdf(inertial: &str) -> String {
    format!(
        r#"<robot name="arm">
      <link name="base"/>
      <link name="upper">
        <inertial><origin xyz="0 0 0.2"/><mass value="1.5"/>
          <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
      </link>
      <link name="fore">{inertial}</link>
      <link name="tool">
        <inertial><origin xyz="0.05 0 0"/><mass value="0.2"/>
          <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
      </link>
      <joint name="shoulder" type="revolute">
        <parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="50" velocity="2"/>
      </joint>
      <joint name="elbow" type="revolute">
        <origin xyz="0 0 0.4" rpy="0.3 0 0"/>
        <parent link="upper"/><child link="fore"/><axis xyz="0 1 0"/>
        <limit lower="-2" upper="2" effort="30" velocity="2"/>
      </joint>
      <joint name="flange" type="fixed">
        <origin xyz="0.5 0 0"/><parent link="fore"/><child link="tool"/>
      </joint>
    </robot>"#
    )
}

#[test]
fn a_chain_payload_equals_its_mass_merged_into_the_last_links_inertial_by_hand() {
    // The last link: 1 kg at c0 with diagonal inertia I0; the payload: 0.6 kg at p.
    let (m0, c0, i0) = (1.0, [0.25, 0.0, 0.01], [0.003, 0.02, 0.021]);
    let (mp, p) = (0.6, [0.5, 0.05, -0.02]);
    let inertial = |m: f64, c: [f64; 3], i: [[f64; 3]; 3]| {
        format!(
            r#"<inertial><origin xyz="{} {} {}"/><mass value="{m}"/><inertia ixx="{}"
               ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial>"#,
            c[0], c[1], c[2], i[0][0], i[0][1], i[0][2], i[1][1], i[1][2], i[2][2]
        )
    };
    let diag = [[i0[0], 0.0, 0.0], [0.0, i0[1], 0.0], [0.0, 0.0, i0[2]]];
    // Merged by hand: total mass, centre of mass, and each part's inertia moved to it
    // (parallel axis: I + m (|d|² 1 − d dᵀ)).
    let m = m0 + mp;
    let c: [f64; 3] = std::array::from_fn(|k| (m0 * c0[k] + mp * p[k]) / m);
    let mut i = diag;
    for (mass, at) in [(m0, c0), (mp, p)] {
        let d: [f64; 3] = std::array::from_fn(|k| at[k] - c[k]);
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for r in 0..3 {
            for s in 0..3 {
                i[r][s] += mass * (if r == s { dd } else { 0.0 } - d[r] * d[s]);
            }
        }
    }
    let options = ChainOptions::default();
    let plain = SerialChain::from_urdf_str(&arm_urdf(&inertial(m0, c0, diag)), &options).unwrap();
    let merged = SerialChain::from_urdf_str(&arm_urdf(&inertial(m, c, i)), &options).unwrap();
    let loaded = plain.with_payload(mp, p).unwrap();
    assert!(close(loaded.total_mass(), merged.total_mass()));
    let (mut wl, mut wm) = (loaded.workspace(), merged.workspace());
    for q in STATES {
        let (mut ml, mut mm) = ([0.0; 4], [0.0; 4]);
        loaded.mass_matrix(&mut wl, &q, &mut ml);
        merged.mass_matrix(&mut wm, &q, &mut mm);
        for (a, b) in ml.iter().zip(&mm) {
            assert!((a - b).abs() < 1e-12, "{ml:?} vs {mm:?} at {q:?}");
        }
        let (mut gl, mut gm) = ([0.0; 2], [0.0; 2]);
        loaded.gravity_torque(&mut wl, &q, &mut gl);
        merged.gravity_torque(&mut wm, &q, &mut gm);
        for (a, b) in gl.iter().zip(&gm) {
            assert!((a - b).abs() < 1e-12, "{gl:?} vs {gm:?} at {q:?}");
        }
    }
    // And it did change the robot.
    let (mut wp, mut gp, mut gl) = (plain.workspace(), [0.0; 2], [0.0; 2]);
    plain.gravity_torque(&mut wp, &STATES[1], &mut gp);
    loaded.gravity_torque(&mut wl, &STATES[1], &mut gl);
    assert!((gp[1] - gl[1]).abs() > 0.1);
}

#[test]
fn a_run_with_a_payload_is_the_unloaded_run_until_the_switch_and_differs_after() {
    let (mut plant, task, sbfc) = case_study(1.0);
    let mut off = Trace::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut off)
        .unwrap();
    // Picked up between samples 4999 and 5000: the first step with it is k = 5000.
    let at = 0.49995;
    plant.payload = Some(Payload {
        at,
        mass: 2.0,
        com: [0.8, 0.0, 0.0],
    });
    let mut on = Trace::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut on)
        .unwrap();
    let k = 5000;
    assert!(task.time(k as u64 - 1) < at && task.time(k as u64) >= at);
    assert_eq!(off.0[..=k], on.0[..=k]);
    assert_ne!(off.0[k + 1], on.0[k + 1]);
    // A heavier arm under the same control sags: the error grows.
    let last = task.steps() as usize - 1;
    assert!((on.0[last][1] - off.0[last][1]).abs() > 1e-4);
    // The nominal model does not know the payload; the batch refuses it.
    assert_eq!(plant.nominal().payload, None);
    assert!(BatchSimulator::new(&plant, &task).is_err());
}

#[test]
fn a_payload_at_time_zero_is_carried_from_the_first_step_and_bad_ones_are_refused() {
    let (mut plant, task, sbfc) = case_study(0.01);
    let mut loaded = plant.clone();
    loaded.robot = plant.robot.with_payload(1.0, [0.8, 0.0, 0.0]).unwrap();
    let mut expected = Trace::default();
    Simulator::new(&loaded, &task)
        .unwrap()
        .run(&sbfc, &mut expected)
        .unwrap();
    plant.payload = Some(Payload {
        at: 0.0,
        mass: 1.0,
        com: [0.8, 0.0, 0.0],
    });
    let mut got = Trace::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut got)
        .unwrap();
    assert_eq!(got.0, expected.0);
    // Picked up long after any run: never, and no overflow.
    plant.payload = Some(Payload {
        at: 1e300,
        mass: 1.0,
        com: [0.8, 0.0, 0.0],
    });
    let mut never = Trace::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut never)
        .unwrap();
    let (unloaded, _, _) = case_study(0.01);
    let mut plain = Trace::default();
    Simulator::new(&unloaded, &task)
        .unwrap()
        .run(&sbfc, &mut plain)
        .unwrap();
    assert_eq!(never.0, plain.0);
    for (payload, key) in [
        ((f64::NAN, 1.0, [0.0; 3]), "payload.at"),
        ((0.0, -1.0, [0.0; 3]), "payload.mass"),
        ((0.0, 1.0, [0.0, 0.2, 0.0]), "payload.com"),
    ] {
        plant.payload = Some(Payload {
            at: payload.0,
            mass: payload.1,
            com: payload.2,
        });
        let e = Simulator::new(&plant, &task).unwrap_err();
        assert!(e.to_string().contains(key), "{e}");
    }
}
