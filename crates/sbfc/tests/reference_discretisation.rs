//! The simulator (fast trigonometry, generic RK4, actuator and controller modules) agrees with a
//! plain, … of the reference discretisation (docs/simulation.md) — written here from
//! the equations with libm's `sin`/`cos` — to 1e-9 at every sample of a cdc2024 run with both
//! faults active, saturation and the disturbance.

mod common;

use std::ops::ControlFlow;

use common::fixtures::{cdc2024_plant, fault, task};
use sbfc::case_study;
use sbfc::disturbance::Entry;
use sbfc::sim::{Observer, Plant, Sample, Simulator};

const DT: f64 = 1e-4;
const STEPS: usize = 30_000; // 3 s

/// The whole closed loop in one function, from docs/model.md, actuators.md, controller.md, task.md and simulation.md.
fn reference_run(entry: Entry) -> Vec<[f64; 4]> {
    let (m1, m2, l1, lc1, lc2, g): (f64, f64, f64, f64, f64, f64) = (1.0, 1.0, 1.0, 1.0, 0.8, 9.81);
    let w = std::f64::consts::PI / 4.0;
    let gains = [62.0, 75.0, 0.2, 3.5, 5.6, 1.9, 1.4, 0.96];
    let [d1, d2, z1, z2, s1g, s2g, k1, k2] = gains;
    // I_min⁻¹ = λmax(M) at q2 = 0.
    let (a, b, d) = (
        m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2),
        m2 * (lc2 * lc2 + l1 * lc2),
        m2 * lc2 * lc2,
    );
    let i_min_inv = 0.5 * (a + d) + (0.25 * (a - d) * (a - d) + b * b).sqrt();
    // Faults: joint 1 from 0.5 s (γ 2, T_sat 15), joint 2 from 1.5 s (γ 50, T_sat −10).
    let eps = |t: f64, start: f64, gamma: f64| {
        if t >= start {
            0.85 * (1.0 - (-gamma * (t - start)).exp())
        } else {
            0.0
        }
    };
    let accel = |t: f64, q: [f64; 2], v: [f64; 2], tau: [f64; 2]| -> [f64; 2] {
        let dist = [
            0.6 * (0.8 * v[0] * q[1]).sin() + 3.0 * (2.0 * t).sin(),
            -1.6 * (1.8 * q[1]).sin() + 1.3 * (0.7 * v[1]).sin() - 0.2 * q[1],
        ];
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2);
        let m22 = m2 * lc2 * lc2;
        let h = -m2 * l1 * lc2 * s2;
        let cq = [h * v[1] * v[0] + h * (v[0] + v[1]) * v[1], -h * v[0] * v[0]];
        let g2 = m2 * lc2 * g * (q[0] + q[1]).cos();
        let gq = [(m1 * lc1 + m2 * l1) * g * q[0].cos() + g2, g2];
        let torque = match entry {
            Entry::Torque => [tau[0] + dist[0], tau[1] + dist[1]],
            Entry::Acceleration => tau,
        };
        let r = [torque[0] - cq[0] - gq[0], torque[1] - cq[1] - gq[1]];
        let det = m11 * m22 - m12 * m12;
        let mut qdd = [
            (m22 * r[0] - m12 * r[1]) / det,
            (m11 * r[1] - m12 * r[0]) / det,
        ];
        if entry == Entry::Acceleration {
            qdd = [qdd[0] + dist[0], qdd[1] + dist[1]];
        }
        qdd
    };
    let (mut q, mut v) = ([0.0_f64; 2], [0.0_f64; 2]);
    let mut phi = [0.1_f64, 0.1];
    let mut out = Vec::with_capacity(STEPS);
    for k in 0..STEPS {
        let t = k as f64 * DT;
        out.push([q[0], q[1], v[0], v[1]]);
        let xd = [
            (w * t).sin() - 1.0,
            (w * t + std::f64::consts::PI / 3.0).sin(),
        ];
        let vd = [
            w * (w * t).cos(),
            w * (w * t + std::f64::consts::PI / 3.0).cos(),
        ];
        let e1 = [q[0] - xd[0], q[1] - xd[1]];
        let e2 = [v[0] - vd[0], v[1] - vd[1]];
        let kappa = [
            -0.5 * (d1 + z1 * phi[0]) * e1[0],
            -0.5 * (d1 + z1 * phi[0]) * e1[1],
        ];
        let q2 = [e2[0] - kappa[0], e2[1] - kappa[1]];
        let tc = [
            -0.5 * (d2 + z2 * phi[1]) * i_min_inv * q2[0],
            -0.5 * (d2 + z2 * phi[1]) * i_min_inv * q2[1],
        ];
        let n1 = e1[0] * e1[0] + e1[1] * e1[1];
        let n2 = q2[0] * q2[0] + q2[1] * q2[1];
        phi = [
            phi[0] + DT * (-k1 * s1g * phi[0] + 0.5 * z1 * k1 * n1),
            phi[1] + DT * (-k2 * s2g * phi[1] + 0.5 * z2 * k2 * n2),
        ];
        let (e_1, e_2) = (eps(t, 0.5, 2.0), eps(t, 1.5, 50.0));
        let torque = [tc[0] + e_1 * (15.0 - tc[0]), tc[1] + e_2 * (-10.0 - tc[1])];
        let s = torque.map(|x: f64| x.clamp(-80.0, 80.0));
        // RK4.
        let f = |t: f64, q: [f64; 2], v: [f64; 2]| (v, accel(t, q, v, s));
        let add = |x: [f64; 2], c: f64, y: [f64; 2]| [x[0] + c * y[0], x[1] + c * y[1]];
        let (v1, a1) = f(t, q, v);
        let (v2, a2) = f(t + DT / 2.0, add(q, DT / 2.0, v1), add(v, DT / 2.0, a1));
        let (v3, a3) = f(t + DT / 2.0, add(q, DT / 2.0, v2), add(v, DT / 2.0, a2));
        let (v4, a4) = f(t + DT, add(q, DT, v3), add(v, DT, a3));
        for i in 0..2 {
            q[i] += DT / 6.0 * (v1[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            v[i] += DT / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
        }
    }
    out
}

struct States(Vec<[f64; 4]>, usize);

impl Observer for States {
    fn observe(&mut self, s: &Sample<'_>) -> ControlFlow<()> {
        self.0.push([s.q[0], s.q[1], s.qd[0], s.qd[1]]);
        if s.actuators.saturated.contains(&true) {
            self.1 += 1;
        }
        ControlFlow::Continue(())
    }
}

fn library_run(entry: Entry) -> (Vec<[f64; 4]>, usize) {
    let plant = Plant {
        entry,
        ..cdc2024_plant(vec![fault(0.5, 2.0, 15.0), fault(1.5, 50.0, -10.0)])
    };
    let task = task(STEPS as f64 * DT);
    assert_eq!(task.dt, DT);
    let sbfc = case_study::sbfc(&plant.robot);
    let mut states = States(Vec::with_capacity(STEPS), 0);
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut states)
        .unwrap();
    (states.0, states.1)
}

#[test]
fn simulator_matches_the_reference_discretisation_to_1e_9() {
    for entry in [Entry::Torque, Entry::Acceleration] {
        let expected = reference_run(entry);
        let (got, saturated) = library_run(entry);
        assert_eq!(got.len(), expected.len());
        // The run exercises the limit, so the comparison covers every branch.
        assert!(saturated > 1000, "only {saturated} saturated samples");
        let mut worst = 0.0_f64;
        for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
            for i in 0..4 {
                let err = (a[i] - b[i]).abs();
                worst = worst.max(err);
                assert!(
                    err <= 1e-9,
                    "{entry:?}: sample {k}, state {i}: {} vs {} (|Δ| = {err:e})",
                    a[i],
                    b[i]
                );
            }
        }
        eprintln!("{entry:?}: largest state difference {worst:e}");
    }
}
