//! The hot paths allocate nothing: a counting global allocator watches the
//! mechanics solve, the resultant evaluation and the kinematics (for 1 to 8
//! paths chosen at run time), the estimator, the controller and a chain
//! of segments with its controller.

#![allow(clippy::needless_range_loop)]

mod common;

use nalgebra::Point3;
use softskin_core::kinematics::{
    centerline_points, rim_marker, top_cap_pose, top_points, tracking_error,
};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::path::Path;
use softskin_core::resultant::evaluate;
use softskin_core::segment::{Segment, PAPER_MAX_PRESSURE, STANDARD_GRAVITY};
use softskin_core::sensor::Sensor;
use softskin_core::Features;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    // per thread, so that tests running in parallel do not count each other
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn segment_with(n: usize) -> Segment {
    let paths: Vec<Path> = (0..n)
        .map(|k| Path {
            beta0: if k % 2 == 0 { 0.0 } else { 10.0 },
            beta1: 2.0 * std::f64::consts::PI * k as f64 / n as f64,
            radius: 0.015,
            interface_stiffness: Some(900.0),
            actuator: if k % 3 == 2 { None } else { Some(common::ACT) },
            sensor: if k % 3 == 1 {
                None
            } else {
                Some(Sensor::PAPER)
            },
        })
        .collect();
    Segment::new(
        common::body(216e3),
        &paths,
        Features::ALL,
        STANDARD_GRAVITY,
        PAPER_MAX_PRESSURE,
    )
    .unwrap()
}

#[test]
fn estimate_allocates_nothing() {
    use softskin_core::estimate::{Estimator, EstimatorSettings, Measurement};
    let seg = segment_with(4);
    let mem = seg.initial_memory();
    let p = [120e3, 60e3, 0.0];
    let p = &p[..seg.n_actuators()];
    let eq = solve(
        &seg,
        p,
        &mem,
        Start::STRAIGHT,
        &EquilibriumSettings::default(),
    )
    .expect("converges");
    let mut l = [0.0; 8];
    let n = eq.sensor_lengths(&seg, &mut l);
    let valid = [true, false, true, true, true, true, true, true];
    let mut est = Estimator::new(seg, EstimatorSettings::default()).expect("settings");
    let before = allocations();
    let a = est.estimate(&Measurement {
        lengths: &l[..n],
        valid: None,
        pressures: Some(p),
    });
    let b = est.estimate(&Measurement {
        lengths: &l[..n],
        valid: Some(&valid[..n]),
        pressures: None,
    });
    let after = allocations();
    assert_eq!(after - before, 0, "{} allocations", after - before);
    assert!(a.is_ok() && b.is_ok());
}

#[test]
fn control_allocates_nothing() {
    use softskin_core::control::{ControlSettings, Controller, Target};
    let seg = common::ds10();
    let mut ctl = Controller::new(seg, ControlSettings::default()).expect("settings");
    let before = allocations();
    let a = ctl.solve(&Target::curvature(2.0, 0.5));
    let b = ctl.solve(&Target::curvature(2.1, 0.6));
    let c = ctl.solve(&Target::curvature(40.0, 0.0)); // unreachable: every start
    let after = allocations();
    assert_eq!(after - before, 0, "{} allocations", after - before);
    assert!(a.is_ok_and(|a| a.reachable) && b.is_ok_and(|b| b.reachable));
    assert!(c.is_ok_and(|c| !c.reachable));
}

#[test]
fn feedback_allocates_nothing() {
    use softskin_core::control::Target;
    use softskin_core::estimate::{Estimator, EstimatorSettings, Measurement};
    use softskin_core::feedback::{Feedback, FeedbackSettings};
    let seg = common::ds10();
    let mem = seg.initial_memory();
    let p = [80e3, 40e3, 0.0, 20e3];
    let eq = solve(
        &seg,
        &p,
        &mem,
        Start::STRAIGHT,
        &EquilibriumSettings::default(),
    )
    .expect("converges");
    let mut l = [0.0; 8];
    let n = eq.sensor_lengths(&seg, &mut l);
    let mut est = Estimator::new(seg, EstimatorSettings::default()).expect("settings");
    let mut fb = Feedback::new(seg, FeedbackSettings::default()).expect("settings");
    let before = allocations();
    let mut ok = true;
    for k in 0..5 {
        let e = est.estimate(&Measurement {
            lengths: &l[..n],
            valid: None,
            pressures: Some(&p),
        });
        let t = Target::curvature(1.0 + 0.01 * k as f64, 0.2);
        ok &= e.is_ok() && fb.tick(&t, e.as_ref().ok(), 1e-3, Some(&p)).is_ok();
    }
    let far = fb.tick(&Target::curvature(40.0, 0.0), None, 1e-3, None);
    let after = allocations();
    assert_eq!(after - before, 0, "{} allocations", after - before);
    assert!(ok && far.is_ok_and(|a| !a.command.reachable));
}

#[test]
fn chain_mechanics_allocates_nothing() {
    use softskin_core::chain::{Chain, Link, Payload};
    let seg = common::ds10().with_gravity([0.0, 0.0, 9.81]).unwrap();
    let links = [
        Link {
            segment: seg,
            top_cap_mass: 0.02,
        },
        Link::new(seg),
        Link::new(seg),
    ];
    let chain = Chain::new(
        &links,
        Payload {
            mass: 0.05,
            force: [0.1, 0.0, 0.0],
        },
    )
    .unwrap();
    let mem = [seg.initial_memory(); 3];
    let (p, z) = ([60e3, 0.0, 0.0, 0.0], [0.0; 4]);
    let s = EquilibriumSettings::default();
    let before = allocations();
    let cold = chain.solve(&[&p, &z, &p], &mem, None, &s);
    let warm = cold.as_ref().ok().map(|c| {
        chain
            .solve(&[&p, &z, &p], &mem, Some(c.states()), &s)
            .is_ok()
    });
    let pose = cold.as_ref().ok().map(|c| chain.tip_pose(c.states()));
    let jac = cold
        .as_ref()
        .ok()
        .map(|c| chain.tip_position_jacobian(c.states()));
    let after = allocations();
    assert_eq!(after - before, 0, "{} allocations", after - before);
    assert!(cold.is_ok() && warm == Some(true) && pose.is_some() && jac.is_some());
    // the chain's controller, cold (with its restarts) and warm
    use softskin_core::chain_control::{ChainController, ChainGoal};
    let target = cold
        .as_ref()
        .map(|c| chain.tip_pose(c.states()).translation.vector)
        .unwrap();
    let mut ctl = ChainController::new(chain, Default::default()).unwrap();
    let goal = ChainGoal::Tip {
        position: [target[0], target[1], target[2]],
    };
    // (a second reachable target: the tip under 5 % more pressure)
    let p2 = p.map(|x| 1.05 * x);
    let near = chain
        .solve(&[&p2, &z, &p2], &mem, None, &s)
        .map(|c| chain.tip_pose(c.states()).translation.vector)
        .map(|t| ChainGoal::Tip {
            position: [t[0], t[1], t[2]],
        })
        .unwrap();
    let before = allocations();
    let a = ctl.solve(&goal).map(|c| c.reachable);
    let b = ctl.solve(&near).map(|c| c.reachable);
    let after = allocations();
    assert_eq!(after - before, 0, "{} allocations", after - before);
    assert_eq!((a, b), (Ok(true), Ok(true)));
}

#[test]
fn the_counter_counts() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > before && v.len() == 16);
}

#[test]
fn mechanics_and_kinematics_allocate_nothing() {
    // 1 to 8 paths, decided at run time
    let max = std::hint::black_box(8);
    let counts: Vec<usize> = (1..=max).collect();
    for (n, stiff) in counts.iter().flat_map(|&n| [(n, false), (n, true)]) {
        // and with the host's strain stiffening (host.rs) and the
        // distributed weight (gravity.rs, hyper-duals) on
        let seg = segment_with(n);
        let seg = if stiff {
            seg.with_features(Features {
                strain_stiffening: true,
                gravity_model: softskin_core::features::GravityModel::Distributed,
                ..Features::ALL
            })
        } else {
            seg
        };
        let mem = seg.initial_memory();
        let settings = EquilibriumSettings::default();
        let pressures = [120e3, 60e3, 0.0, 150e3, 10e3, 80e3, 0.0, 30e3];
        let p = &pressures[..seg.n_actuators()];
        let refs: [[f64; 2]; 8] = core::array::from_fn(|i| rim_marker(&seg, i, 8));
        let mut pts = [Point3::origin(); 8];
        let mut line = [Point3::origin(); 16];
        let mut sensors = [0.0; 8];

        let before = allocations();
        let e = solve(&seg, p, &mem, Start::STRAIGHT, &settings).expect("converges");
        let warm = solve(&seg, p, &mem, Start::at(&e.state), &settings).expect("converges");
        let ev = evaluate(&seg, &warm.state, p, &mem, true, None);
        let n_s = warm.sensor_lengths(&seg, &mut sensors);
        let _mem2 = warm.commit(&seg, &mem);
        let pose = top_cap_pose(&seg, &warm.state);
        top_points(&seg, &warm.state, &refs, &mut pts);
        centerline_points(&seg, &warm.state, &mut line);
        let err = tracking_error(&pts, &pts, 0.067);
        let after = allocations();

        assert_eq!(
            after - before,
            0,
            "{n} paths (stiffening {stiff}): {} allocations",
            after - before
        );
        assert_eq!(n_s, seg.n_sensors());
        assert!(ev.g.iter().all(|x| x.is_finite()) && pose.translation.vector.z > 0.0);
        assert_eq!(err, Some(0.0));
    }
}

#[test]
fn chain_estimate_allocates_nothing() {
    use softskin_core::chain::{Chain, Link, Payload};
    use softskin_core::chain_estimate::{ChainEstimator, ChainMeasurement};
    let seg = common::ds10().with_gravity([0.0, 0.0, 9.81]).unwrap();
    let chain = Chain::new(
        &[
            Link {
                segment: seg,
                top_cap_mass: 0.02,
            },
            Link::new(seg),
        ],
        Payload {
            mass: 0.05,
            force: [0.0; 3],
        },
    )
    .unwrap();
    let mem = [seg.initial_memory(); 2];
    let s = EquilibriumSettings::default();
    let lengths = |p: &[&[f64]]| {
        let e = chain.solve(p, &mem, None, &s).expect("converges");
        let mut l = [[0.0; 4]; 2];
        for i in 0..2 {
            for j in 0..4 {
                l[i][j] = e.paths[i][seg.sensor_path(j).unwrap()].component_length;
            }
        }
        l
    };
    let (p0, p1, z) = ([90e3, 40e3, 0.0, 0.0], [95e3, 40e3, 0.0, 0.0], [0.0; 4]);
    let (pr0, pr1): ([&[f64]; 2], [&[f64]; 2]) = ([&p0, &z], [&p1, &z]);
    let (l0, l1) = (lengths(&pr0), lengths(&pr1));
    let (r0, r1): ([&[f64]; 2], [&[f64]; 2]) = ([&l0[0], &l0[1]], [&l1[0], &l1[1]]);
    let valid = [true, false, true, true];
    let v: [&[bool]; 2] = [&valid, &valid];
    let mut est = ChainEstimator::new(chain, Default::default()).unwrap();
    let before = allocations();
    // cold with the pressures, warm with them, warm sensors-only with a
    // sensor missing, cold sensors-only
    let a = est.estimate(&ChainMeasurement {
        lengths: &r0,
        valid: None,
        pressures: Some(&pr0),
    });
    let b = est.estimate(&ChainMeasurement {
        lengths: &r1,
        valid: None,
        pressures: Some(&pr1),
    });
    let c = est.estimate(&ChainMeasurement {
        lengths: &r0,
        valid: Some(&v),
        pressures: None,
    });
    est.reset();
    let d = est.estimate(&ChainMeasurement {
        lengths: &r1,
        valid: None,
        pressures: None,
    });
    let after = allocations();
    assert_eq!(after - before, 0, "{} allocations", after - before);
    assert!(
        a.is_ok() && b.is_ok() && c.is_ok() && d.is_ok(),
        "{a:?} {b:?} {c:?} {d:?}"
    );
    assert!(a.unwrap().report.cold && !b.unwrap().report.cold);
    // (the warm ticks ran the exact-model test)
    assert!(b.unwrap().exact_model_misfit.is_finite() && c.unwrap().exact_model_misfit.is_finite());
}
