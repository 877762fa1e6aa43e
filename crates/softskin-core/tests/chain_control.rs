//! The chain's controller (issue 21): the tip's Jacobian (position and
//! axis) against central differences; random reachable tip, tip-pose and
//! segment targets on two- and three-segment arms all reached cold, and a
//! trace followed warm; a target
//! out of reach returns the closest state found, `reachable = false`, no
//! worse than random commands; bad goals and settings are typed errors.

#![allow(clippy::needless_range_loop)]

mod common;

use softskin_core::chain::{Chain, Link, Payload, CHAIN_DIM};
use softskin_core::chain_control::{
    ChainCommand, ChainControlError, ChainControlSettings, ChainController, ChainGoal,
};
use softskin_core::control::Target;
use softskin_core::mechanics::EquilibriumSettings;
use softskin_core::random::SplitMix64;
use softskin_core::{Features, Segment, State};

/// Two Dragon Skin 10 segments hanging (20 g caps, a 50 g payload), and
/// the `arm3-mixed` preset's three hanging (parallel Dragon Skin 10,
/// twisting Dragon Skin 10, parallel EcoFlex 00-50 from the base; caps
/// without mass).
fn arms() -> Vec<(&'static str, Chain)> {
    let hang = common::ds10().with_gravity([0.0, 0.0, 9.81]).unwrap();
    let arm2 = Chain::new(
        &[
            Link {
                segment: hang,
                top_cap_mass: 0.02,
            },
            Link {
                segment: hang,
                top_cap_mass: 0.02,
            },
        ],
        Payload {
            mass: 0.05,
            force: [0.0; 3],
        },
    )
    .unwrap();
    let presets = common::all_presets(Features::ALL);
    let by = |name: &str| -> Segment {
        presets
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, s)| *s)
            .unwrap()
            .with_gravity([0.0, 0.0, 9.81])
            .unwrap()
    };
    let links: Vec<Link> = [
        "parallel-dragonskin10",
        "twisting-dragonskin10",
        "parallel-ecoflex0050",
    ]
    .iter()
    .map(|n| Link::new(by(n)))
    .collect();
    let arm3 = Chain::new(&links, Payload::default()).unwrap();
    vec![("arm2 hanging", arm2), ("arm3 mixed hanging", arm3)]
}

fn random_pressures(chain: &Chain, rng: &mut SplitMix64) -> Vec<Vec<f64>> {
    chain
        .links()
        .iter()
        .map(|l| {
            (0..l.segment.n_actuators())
                .map(|_| rng.uniform() * l.segment.max_pressure())
                .collect()
        })
        .collect()
}

/// The chain's equilibrium under `p`, cold.
fn equilibrium(chain: &Chain, p: &[Vec<f64>]) -> Vec<State> {
    let rows: Vec<&[f64]> = p.iter().map(|v| &v[..]).collect();
    let mem = chain.initial_memory();
    chain
        .solve(
            &rows,
            &mem[..chain.len()],
            None,
            &EquilibriumSettings::default(),
        )
        .unwrap()
        .states()
        .to_vec()
}

fn tip(chain: &Chain, q: &[State]) -> [f64; 3] {
    let t = chain.tip_pose(q).translation.vector;
    [t[0], t[1], t[2]]
}

/// The tip's axis (the pose's third column), from the composed pose.
fn axis(chain: &Chain, q: &[State]) -> [f64; 3] {
    let z = chain.tip_pose(q).rotation * nalgebra::Vector3::z();
    [z[0], z[1], z[2]]
}

/// The angle (rad) between two unit vectors.
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let s = ((a[1] * b[2] - a[2] * b[1]).powi(2)
        + (a[2] * b[0] - a[0] * b[2]).powi(2)
        + (a[0] * b[1] - a[1] * b[0]).powi(2))
    .sqrt();
    s.atan2(c)
}

#[test]
fn the_tip_jacobian_agrees_with_central_differences() {
    let mut rng = SplitMix64::new(7);
    for (name, chain) in arms() {
        for _ in 0..10 {
            let q = equilibrium(&chain, &random_pressures(&chain, &mut rng));
            let (x, j) = chain.tip_position_jacobian(&q);
            let pose = tip(&chain, &q);
            for a in 0..3 {
                assert!((x[a] - pose[a]).abs() < 1e-14, "{name}: {x:?} vs {pose:?}");
            }
            agrees_with_central_differences(name, "tip", &chain, &q, &j, j.amax(), tip);
        }
    }
}

/// `jac` (3 rows over the stacked state) against central differences of
/// `f` at `q` (steps 1e-6), within `1e-7 scale`; its columns past the
/// chain's segments zero.
fn agrees_with_central_differences(
    name: &str,
    what: &str,
    chain: &Chain,
    q: &[State],
    jac: &nalgebra::SMatrix<f64, 3, CHAIN_DIM>,
    scale: f64,
    f: impl Fn(&Chain, &[State]) -> [f64; 3],
) {
    for col in 0..4 * chain.len() {
        let (i, c) = (col / 4, col % 4);
        let h = 1e-6;
        let at = |d: f64| {
            let mut qq = q.to_vec();
            let mut v = qq[i].to_array();
            v[c] += d;
            qq[i] = State::new(v[0], v[1], v[2], v[3]);
            f(chain, &qq)
        };
        let (p, m) = (at(h), at(-h));
        for a in 0..3 {
            let fd = (p[a] - m[a]) / (2.0 * h);
            assert!(
                (fd - jac[(a, col)]).abs() <= 1e-7 * scale,
                "{name}: d {what}_{a} / dQ_{col}: {} vs {fd}",
                jac[(a, col)]
            );
        }
    }
    for col in 4 * chain.len()..CHAIN_DIM {
        assert!(jac.column(col).amax() == 0.0);
    }
}

/// The tip pose's Jacobian: its position part is the position Jacobian's,
/// its axis is the composed pose's third column, and `d axis / dQ` agrees
/// with central differences of that column.
#[test]
fn the_tip_axis_jacobian_agrees_with_central_differences() {
    let mut rng = SplitMix64::new(11);
    for (name, chain) in arms() {
        for _ in 0..10 {
            let q = equilibrium(&chain, &random_pressures(&chain, &mut rng));
            let t = chain.tip_pose_jacobian(&q);
            let (x, jp) = chain.tip_position_jacobian(&q);
            assert_eq!((t.position, t.d_position), (x, jp));
            let z = axis(&chain, &q);
            for a in 0..3 {
                assert!(
                    (t.axis[a] - z[a]).abs() < 1e-14,
                    "{name}: {:?} vs {z:?}",
                    t.axis
                );
            }
            let scale = t.d_axis.amax().max(1e-3);
            agrees_with_central_differences(name, "axis", &chain, &q, &t.d_axis, scale, axis);
        }
    }
}

/// Every tip pose that random pressures reach (position and pointing
/// direction, the axis given unnormalised) is reached cold: within 1 nm
/// and 1e-9 rad (the weighted error <= 1e-9), 30 per arm; the command's
/// pressures are in bounds and their equilibrium is the command's.
#[test]
fn every_reachable_tip_pose_is_reached_cold() {
    let mut rng = SplitMix64::new(33);
    for (name, chain) in arms() {
        let mut ctl = ChainController::new(chain, ChainControlSettings::default()).unwrap();
        for k in 0..30 {
            let q = equilibrium(&chain, &random_pressures(&chain, &mut rng));
            let (x, z) = (tip(&chain, &q), axis(&chain, &q));
            ctl.reset();
            let c = ctl
                .solve(&ChainGoal::TipPose {
                    position: x,
                    axis: z.map(|v| 3.0 * v),
                })
                .unwrap();
            assert!(
                c.reachable && c.error <= 1e-9,
                "{name} pose {k}: error {} after {} starts ({:?})",
                c.error,
                c.starts,
                c.report.status
            );
            let got = c.equilibrium.states();
            let t = tip(&chain, got);
            let d = ((t[0] - x[0]).powi(2) + (t[1] - x[1]).powi(2) + (t[2] - x[2]).powi(2)).sqrt();
            let reach: f64 = chain
                .links()
                .iter()
                .map(|l| l.segment.body().length + 2.0 * l.segment.body().cap_length)
                .sum();
            assert!(d <= 1e-9 * reach, "{name} pose {k}: tip {d} m off");
            let off = angle(axis(&chain, got), z);
            assert!(off <= 2e-9, "{name} pose {k}: axis {off} rad off");
            is_in_bounds_and_its_equilibrium(&chain, &c, &format!("{name} pose {k}"));
        }
    }
}

/// A reachable tip position with an axis the arm cannot point in there
/// (straight down, against a hanging arm's bend): not reachable, the
/// command in bounds, and closer in the weighted error than the command
/// for the position alone.
#[test]
fn an_unreachable_tip_pose_gives_the_closest_found() {
    let mut rng = SplitMix64::new(13);
    for (name, chain) in arms() {
        let q = equilibrium(&chain, &random_pressures(&chain, &mut rng));
        let x = tip(&chain, &q);
        let down = [0.0, 0.0, -1.0];
        let mut ctl = ChainController::new(chain, ChainControlSettings::default()).unwrap();
        let pose = ctl
            .solve(&ChainGoal::TipPose {
                position: x,
                axis: down,
            })
            .unwrap();
        assert!(
            !pose.reachable && pose.error.is_finite(),
            "{name}: {}",
            pose.error
        );
        ctl.reset();
        let only = ctl.solve(&ChainGoal::Tip { position: x }).unwrap();
        assert!(only.reachable, "{name}: the position alone is reachable");
        let reach: f64 = chain
            .links()
            .iter()
            .map(|l| l.segment.body().length + 2.0 * l.segment.body().cap_length)
            .sum();
        let weighted = |qs: &[State]| {
            let t = tip(&chain, qs);
            let z = axis(&chain, qs);
            let d: f64 = (0..3).map(|a| (t[a] - x[a]).powi(2)).sum::<f64>() / (reach * reach);
            let w: f64 = (0..3).map(|a| (z[a] - down[a]).powi(2)).sum();
            (d + w).sqrt()
        };
        let ours = weighted(pose.equilibrium.states());
        assert!(
            (ours - pose.error).abs() < 1e-12,
            "{name}: {ours} vs {}",
            pose.error
        );
        assert!(
            ours <= weighted(only.equilibrium.states()) + 1e-12,
            "{name}: the pose's command is not closer than the position's"
        );
    }
}

/// Every tip target that random pressures reach is reached cold (to 1e-9
/// of the arm's height), and so is every state of the top segment (full
/// state, the tip-weighted stretch): 50 of each per arm, in about 1.1
/// starts a target (the table's nearest entries; the default 8 restarts
/// were needed once in 400 targets).
#[test]
fn every_reachable_target_is_reached_cold() {
    let mut rng = SplitMix64::new(21);
    for (name, chain) in arms() {
        let mut ctl = ChainController::new(chain, ChainControlSettings::default()).unwrap();
        let top = chain.len() - 1;
        let mut starts = 0;
        for k in 0..100 {
            let truth_p = random_pressures(&chain, &mut rng);
            let q = equilibrium(&chain, &truth_p);
            let goal = if k % 2 == 0 {
                ChainGoal::Tip {
                    position: tip(&chain, &q),
                }
            } else {
                let l = chain.links()[top].segment.body().length;
                ChainGoal::Segment {
                    segment: top,
                    target: Target {
                        state: q[top],
                        weights: [1.0, 1.0, 2.0 / l, 1.0],
                    },
                }
            };
            ctl.reset();
            let c = ctl.solve(&goal).unwrap();
            starts += c.starts;
            assert!(
                c.reachable && c.error <= 1e-9,
                "{name} target {k}: error {} after {} starts ({:?})",
                c.error,
                c.starts,
                c.report.status
            );
            is_in_bounds_and_its_equilibrium(&chain, &c, &format!("{name} target {k}"));
        }
        assert!(starts <= 130, "{name}: {starts} starts for 100 targets");
    }
}

/// A command's pressures are in `[0, P_max]` and its equilibrium is the
/// chain's under them (solved again, cold, to 1e-8).
fn is_in_bounds_and_its_equilibrium(chain: &Chain, c: &ChainCommand, what: &str) {
    let p: Vec<Vec<f64>> = (0..chain.len())
        .map(|i| c.pressures_of(chain, i).to_vec())
        .collect();
    for (i, row) in p.iter().enumerate() {
        let pm = chain.links()[i].segment.max_pressure();
        assert!(
            row.iter().all(|x| (0.0..=pm).contains(x)),
            "{what}: {row:?}"
        );
    }
    let again = equilibrium(chain, &p);
    for i in 0..chain.len() {
        let d = (again[i].to_vector() - c.equilibrium.states[i].to_vector()).amax();
        assert!(d < 1e-8, "{what}: segment {i} off by {d}");
    }
}

/// A tip trace (a circle of 5 mm about a reachable point, 40 steps)
/// followed warm: each call reaches its target from the last command, all
/// but at most two in 5 iterations or fewer (3 is usual; one step of the
/// Dragon Skin arm's circle takes 64).
#[test]
fn a_tip_trace_is_followed_warm() {
    let mut rng = SplitMix64::new(5);
    for (name, chain) in arms() {
        let p: Vec<Vec<f64>> = random_pressures(&chain, &mut rng)
            .into_iter()
            .map(|v| {
                v.iter()
                    .map(|_| 0.4 * chain.links()[0].segment.max_pressure())
                    .collect()
            })
            .collect();
        let centre = tip(&chain, &equilibrium(&chain, &p));
        let mut ctl = ChainController::new(chain, ChainControlSettings::default()).unwrap();
        let mut slow = 0;
        for k in 0..=40 {
            let a = core::f64::consts::TAU * k as f64 / 40.0;
            let goal = ChainGoal::Tip {
                position: [
                    centre[0] + 5e-3 * a.cos(),
                    centre[1] + 5e-3 * a.sin(),
                    centre[2],
                ],
            };
            let c = ctl.solve(&goal).unwrap();
            assert!(c.reachable, "{name} step {k}: error {}", c.error);
            if k > 0 {
                assert_eq!(
                    c.starts, 1,
                    "{name} step {k}: warm calls start from the last"
                );
                slow += usize::from(c.report.iterations > 5);
            }
        }
        assert!(
            slow <= 2,
            "{name}: {slow} of 40 warm calls took over 5 iterations"
        );
    }
}

/// A tip target 1 m to the side: not reachable; the command is in bounds
/// and at least as close as any of 100 random commands.
#[test]
fn an_unreachable_target_gives_the_closest_state_found() {
    let mut rng = SplitMix64::new(9);
    for (name, chain) in arms() {
        let far = [1.0, 0.2, 0.1];
        let mut ctl = ChainController::new(chain, ChainControlSettings::default()).unwrap();
        let c = ctl.solve(&ChainGoal::Tip { position: far }).unwrap();
        assert!(!c.reachable && c.error.is_finite(), "{name}: {}", c.error);
        let dist = |q: &[State]| {
            let t = tip(&chain, q);
            ((t[0] - far[0]).powi(2) + (t[1] - far[1]).powi(2) + (t[2] - far[2]).powi(2)).sqrt()
        };
        let ours = dist(c.equilibrium.states());
        for _ in 0..100 {
            let other = dist(&equilibrium(&chain, &random_pressures(&chain, &mut rng)));
            assert!(
                ours <= other + 1e-9,
                "{name}: {ours} m, a random command {other} m"
            );
        }
    }
}

#[test]
fn bad_goals_and_settings_are_typed_errors() {
    let (_, chain) = arms().remove(0);
    let mut ctl = ChainController::new(chain, ChainControlSettings::default()).unwrap();
    for goal in [
        ChainGoal::Tip {
            position: [f64::NAN, 0.0, 0.1],
        },
        ChainGoal::TipPose {
            position: [0.0, 0.0, 0.1],
            axis: [0.0, 0.0, 0.0],
        },
        ChainGoal::TipPose {
            position: [0.0, 0.0, 0.1],
            axis: [0.0, f64::INFINITY, 1.0],
        },
        ChainGoal::TipPose {
            position: [0.0, f64::NAN, 0.1],
            axis: [0.0, 0.0, 1.0],
        },
        ChainGoal::Segment {
            segment: 2,
            target: Target::curvature(1.0, 0.0),
        },
        ChainGoal::Segment {
            segment: 0,
            target: Target {
                state: State::STRAIGHT,
                weights: [1.0, -1.0, 0.0, 0.0],
            },
        },
    ] {
        assert!(
            matches!(ctl.solve(&goal), Err(ChainControlError::Goal(_))),
            "{goal:?}"
        );
    }
    let bad = ChainControlSettings {
        restarts: 1000,
        ..ChainControlSettings::default()
    };
    match ChainController::new(chain, bad) {
        Err(ChainControlError::Settings(s)) => assert_eq!(s.field, "restarts"),
        other => panic!("{other:?}"),
    }
    let mut solver = ChainControlSettings::default();
    solver.solver.gradient_tolerance = -1.0;
    assert!(matches!(
        ChainController::new(chain, solver),
        Err(ChainControlError::Solver(_))
    ));
    // three segments of eight actuators: more than the controller takes
    let eight: Vec<softskin_core::path::Path> = (0..8)
        .map(|k| softskin_core::path::Path {
            beta0: 0.0,
            beta1: core::f64::consts::TAU * k as f64 / 8.0,
            radius: 0.015,
            interface_stiffness: Some(900.0),
            actuator: Some(common::ACT),
            sensor: None,
        })
        .collect();
    let wide = Segment::new(
        common::body(216e3),
        &eight,
        Features::ALL,
        softskin_core::segment::STANDARD_GRAVITY,
        softskin_core::segment::PAPER_MAX_PRESSURE,
    )
    .unwrap();
    let big = Chain::new(&[Link::new(wide); 3], Payload::default()).unwrap();
    assert!(matches!(
        ChainController::new(big, ChainControlSettings::default()),
        Err(ChainControlError::TooManyActuators { got: 24 })
    ));
}
