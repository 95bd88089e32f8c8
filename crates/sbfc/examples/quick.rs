use sbfc::actuator::{Actuators, FaultEvent, JointFaults, TorqueLimit};
use sbfc::control::{Adaptation, Controller, Sbfc, SbfcGains};
use sbfc::disturbance::{Disturbance, Entry};
use sbfc::dynamics::{Manipulator, TwoLink};
use sbfc::reference::{Omega, Reference};
use sbfc::sim::{
    Plant, Simulator, StateBound, Task,
    metrics::{Band, CostKind, Phase, Recorder},
};

fn main() {
    let omega = if std::env::args().nth(1).as_deref() == Some("slow") {
        Omega::OneOver4Pi
    } else {
        Omega::PiOver4
    };
    let robot = TwoLink::cdc2024();
    let i_min_inv = robot.inverse_inertia_bound();
    let faults = vec![
        JointFaults::new(vec![FaultEvent {
            start: 10.0,
            end: None,
            epsilon_max: 0.85,
            gamma: 0.5,
            t_sat: 15.0,
        }])
        .unwrap(),
        JointFaults::new(vec![FaultEvent {
            start: 15.0,
            end: None,
            epsilon_max: 0.85,
            gamma: 50.0,
            t_sat: -10.0,
        }])
        .unwrap(),
    ];
    let plant = Plant {
        actuators: Actuators::new(faults, vec![TorqueLimit::CDC2024; 2]).unwrap(),
        robot,
        disturbance: Disturbance::Cdc2024,
        entry: Entry::Torque,
    };
    let task = Task {
        reference: Reference::cdc2024(omega),
        q0: vec![0.0; 2],
        qd0: vec![0.0; 2],
        dt: 1e-4,
        duration: 30.0,
        control_every: 1,
        bound: StateBound::default(),
    };
    let sbfc = Sbfc::new(
        2,
        SbfcGains::CDC2024,
        i_min_inv,
        [0.1, 0.1],
        Adaptation::Euler,
    )
    .unwrap();
    let mut rec = Recorder::new(2, task.dt, task.steps() as usize, sbfc.signal_names());
    let t0 = std::time::Instant::now();
    let out = Simulator::new(&plant, &task)
        .unwrap()
        .run(&sbfc, &mut rec)
        .unwrap();
    println!("{:?} in {:?}", out, t0.elapsed());
    for k in [
        0usize, 100, 1000, 2000, 3000, 5000, 10000, 20000, 50000, 99999, 120000, 150000, 160000,
        200000, 299999,
    ] {
        println!(
            "t={:.2} e1inf={:.6} ebar={:.6}",
            k as f64 * 1e-4,
            rec.e1_inf()[k],
            rec.e_bar()[k]
        );
    }
    for p in [
        ("healthy", 0.0, 10.0),
        ("one_faulty", 10.0, 15.0),
        ("two_faulty", 15.0, 30.0),
    ] {
        let m = rec
            .phase(
                &Phase {
                    name: p.0.into(),
                    start: p.1,
                    end: p.2,
                },
                Band::default(),
                CostKind::Rms,
            )
            .unwrap();
        println!("{:?}", m);
    }
    println!(
        "{:?}",
        rec.stability(Some(&Phase {
            name: "h".into(),
            start: 0.0,
            end: 10.0
        }))
    );
    println!(
        "{:?}",
        rec.recoveries(
            &[(0, 10.0), (1, 15.0)],
            2.0 * rec
                .phase(
                    &Phase {
                        name: "h".into(),
                        start: 0.0,
                        end: 10.0
                    },
                    Band::default(),
                    CostKind::Rms
                )
                .unwrap()
                .tracking_error
        )
    );
}
