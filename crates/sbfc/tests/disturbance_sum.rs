//! The sum of disturbances (docs/task.md, "Disturbance"): `d = Σ d_j`, terms added in order.

mod common;

use common::Trace;
use common::fixtures::{case_study, friction};
use sbfc::disturbance::Disturbance;
use sbfc::sim::Simulator;
use sbfc::sim::batch::BatchSimulator;

fn terms() -> Vec<Disturbance> {
    vec![
        Disturbance::Cdc2024,
        friction(2, 0.4, 0.2, 1.5, 3.0),
        Disturbance::Constant(vec![0.3, -0.7]),
        Disturbance::None,
    ]
}

const STATES: [(f64, [f64; 2], [f64; 2]); 3] = [
    (0.0, [0.0, 0.0], [0.0, 0.0]),
    (0.37, [0.4, -1.2], [2.0, -0.5]),
    (4.9, [-2.5, 3.0], [-0.01, 0.004]),
];

#[test]
fn a_sum_is_its_terms_evaluated_separately_and_added_in_order() {
    let sum = Disturbance::Sum(terms());
    let mut ws = sum.workspace();
    for (t, q, qd) in STATES {
        let (mut exact, mut cached) = ([0.0; 2], [0.0; 2]);
        for term in terms() {
            let mut d = [0.0; 2];
            term.eval(t, &q, &qd, &mut d);
            exact = [exact[0] + d[0], exact[1] + d[1]];
            term.eval_cached(&mut term.workspace(), t, &q, &qd, &mut d);
            cached = [cached[0] + d[0], cached[1] + d[1]];
        }
        let mut d = [0.0; 2];
        sum.eval(t, &q, &qd, &mut d);
        assert_eq!(d, exact);
        sum.eval_cached(&mut ws, t, &q, &qd, &mut d);
        assert_eq!(d, cached);
        assert_eq!(sum.eval_cached2(&mut ws, t, q, qd), cached);
        // Nested sums add the same terms in the same order.
        let nested = Disturbance::Sum(vec![
            Disturbance::Sum(terms()[..2].to_vec()),
            Disturbance::Sum(terms()[2..].to_vec()),
        ]);
        nested.eval(t, &q, &qd, &mut d);
        assert_eq!(d, exact);
    }
    assert_eq!(sum.dof(), Some(2));
    assert_eq!(Disturbance::Sum(vec![]).dof(), None);
    assert_eq!(Disturbance::Sum(vec![Disturbance::None]).dof(), None);
}

#[test]
fn a_sum_of_one_term_runs_with_the_terms_bits() {
    let (mut plant, task, sbfc) = case_study(1.0);
    let mut alone = Trace::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut alone)
        .unwrap();
    plant.disturbance = Disturbance::Sum(vec![Disturbance::Cdc2024]);
    let mut summed = Trace::default();
    Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut summed)
        .unwrap();
    assert_eq!(alone.0, summed.0);
    // The batched simulator leaves sums to the scalar one.
    assert!(BatchSimulator::new(&plant, &task).is_err());
}

#[test]
fn a_term_of_the_wrong_size_is_refused() {
    let (mut plant, task, _) = case_study(0.1);
    plant.disturbance = Disturbance::Sum(vec![
        Disturbance::Constant(vec![1.0, 2.0]),
        friction(3, 0.1, 0.1, 0.0, 0.0),
    ]);
    let e = Simulator::new(&plant, &task).unwrap_err();
    assert!(e.to_string().contains("disturbance.viscous"), "{e}");
}
