//! Chains of segments (issue 21): a chain of one is the segment; the
//! stacked Jacobian against central differences; the tip pose as the
//! composition of the segments' transforms; a distal weight's moment on
//! the bottom segment as weight times lever arm; the upper segment of a
//! bent arm sagging; bad inputs.

#![allow(clippy::needless_range_loop)]

mod common;

use nalgebra::{Matrix4, Point3, Vector3};
use softskin_core::chain::{Chain, ChainError, Link, Payload, CHAIN_DIM, MAX_SEGMENTS};
use softskin_core::features::GravityModel;
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::{Features, Segment, State};

fn distributed(seg: Segment) -> Segment {
    seg.with_features(Features {
        gravity_model: GravityModel::Distributed,
        ..seg.features()
    })
}

fn memories(links: &[Link]) -> Vec<softskin_core::sensor::SensorMemory> {
    links.iter().map(|l| l.segment.initial_memory()).collect()
}

/// A chain of one segment without loads is the segment, bit for bit, on
/// every preset and both gravity models over a pressure grid; the stacked
/// Newton on it reaches the same equilibrium to 1e-9.
#[test]
fn a_chain_of_one_is_the_segment_bit_for_bit() {
    let s = EquilibriumSettings::default();
    for (name, seg) in common::all_presets(Features::ALL) {
        for seg in [seg, distributed(seg)] {
            let pm = seg.max_pressure();
            let chain = Chain::new(&[Link::new(seg)], Payload::default()).unwrap();
            assert_eq!(chain, Chain::single(seg));
            let mem = [seg.initial_memory()];
            for p in [
                [0.0, 0.0, 0.0, 0.0],
                [pm, 0.0, 0.0, 0.0],
                [0.3 * pm, 0.7 * pm, 0.0, 0.1 * pm],
                [pm, pm, pm, pm],
            ] {
                let one = solve(&seg, &p, &mem[0], Start::STRAIGHT, &s).unwrap();
                let c = chain.solve(&[&p], &mem, None, &s).unwrap();
                assert_eq!(c.n, 1);
                for (a, b) in c.states[0]
                    .to_array()
                    .iter()
                    .zip(one.state.to_array().iter())
                {
                    assert_eq!(a.to_bits(), b.to_bits(), "{name} {p:?}");
                }
                assert_eq!(c.report, one.report);
                let st = chain.solve_stacked(&[&p], &mem, None, &s).unwrap();
                let d = (st.states[0].to_vector() - one.state.to_vector()).amax();
                assert!(d < 1e-9, "{name} {p:?}: stacked Newton {d}");
            }
        }
    }
}

/// Chains of two and three segments (parallel and twisting Dragon Skin
/// 10), with top-cap masses and a tip payload (mass and force), both
/// gravity models, upright, hanging and slanted mounts, at bent and
/// twisted states: `dG/dQ` against central differences of `G` over the
/// stacked state.
#[test]
fn the_stacked_jacobian_matches_central_differences() {
    let par = common::parallel(216e3, [389.0, 398.0, 819.0, 764.0], Features::ALL);
    let tw = common::twisting(216e3, [193.0, 111.0, 215.0, 82.0], Features::ALL);
    let states = [
        State::new(8.0, -3.0, 0.95, 0.05),
        State::new(-4.0, 6.0, 0.97, -0.2),
        State::new(2.0, 1.0, 0.99, 0.1),
    ];
    let p = [30e3, 0.0, 60e3, 10e3];
    for gravity in [[0.0, 0.0, -9.81], [0.0, 0.0, 9.81], [-6.0, 3.0, -7.0]] {
        for model in [GravityModel::Lumped, GravityModel::Distributed] {
            for segs in [vec![par, tw], vec![tw, par, par]] {
                let links: Vec<Link> = segs
                    .iter()
                    .enumerate()
                    .map(|(i, s)| Link {
                        segment: s
                            .with_features(Features {
                                gravity_model: model,
                                ..s.features()
                            })
                            .with_gravity(gravity)
                            .unwrap(),
                        top_cap_mass: 0.02 * (i + 1) as f64,
                    })
                    .collect();
                let chain = Chain::new(
                    &links,
                    Payload {
                        mass: 0.05,
                        force: [0.3, -0.2, -0.4],
                    },
                )
                .unwrap();
                let n = links.len();
                let mem = memories(&links);
                let pr: Vec<&[f64]> = (0..n).map(|_| &p[..]).collect();
                let q = &states[..n];
                let ev = chain.evaluate(q, &pr, &mem, true, None);
                let jac = ev.jacobian.unwrap();
                let mut worst: f64 = 0.0;
                let scale = jac.amax().max(1.0);
                for col in 0..4 * n {
                    let h = if col % 4 < 2 { 1e-5 } else { 1e-6 };
                    let at = |sign: f64| {
                        let mut qs: Vec<State> = q.to_vec();
                        let mut v = qs[col / 4].to_vector();
                        v[col % 4] += sign * h;
                        qs[col / 4] = State::from_vector(&v);
                        chain.evaluate(&qs, &pr, &mem, false, None).g
                    };
                    let fd = (at(1.0) - at(-1.0)) / (2.0 * h);
                    for row in 0..4 * n {
                        worst = worst.max((fd[row] - jac[(row, col)]).abs());
                    }
                }
                assert!(
                    worst < 1e-6 * scale,
                    "{gravity:?} {model:?} n={n}: worst {worst} (scale {scale})"
                );
            }
        }
    }
}

/// The homogeneous transform of a segment's frame 0 to its frame 3 from
/// the centerline's eq. 4 matrix and the caps (an independent path).
fn mount_to_top(seg: &Segment, q: &State) -> Matrix4<f64> {
    let cap = Matrix4::new_translation(&Vector3::new(0.0, 0.0, seg.body().cap_length));
    cap * softskin_core::frame::transform(q, seg.body().length, seg.body().length) * cap
}

/// The tip pose is the product of the segments' transforms (frame 0 of
/// each on frame 3 of the one below), and two straight segments stack
/// their heights.
#[test]
fn the_tip_pose_is_the_composition_of_the_segments() {
    let par = common::ds10();
    let tw = common::twisting(216e3, [193.0, 111.0, 215.0, 82.0], Features::ALL);
    let links = [Link::new(par), Link::new(tw), Link::new(par)];
    let chain = Chain::new(&links, Payload::default()).unwrap();
    let q = [
        State::new(8.0, -3.0, 0.95, 0.05),
        State::new(-4.0, 6.0, 0.97, -0.2),
        State::new(2.0, 1.0, 0.99, 0.1),
    ];
    let want = mount_to_top(&par, &q[0]) * mount_to_top(&tw, &q[1]) * mount_to_top(&par, &q[2]);
    let got = chain.tip_pose(&q).to_homogeneous();
    assert!((got - want).amax() < 1e-12, "{got} vs {want}");
    let mid = chain.mount_pose(&q, 2).to_homogeneous();
    assert!((mid - mount_to_top(&par, &q[0]) * mount_to_top(&tw, &q[1])).amax() < 1e-12);
    let straight = [
        State::new(0.0, 0.0, 0.9, 0.0),
        State::new(0.0, 0.0, 0.8, 0.0),
    ];
    let two = Chain::new(&links[..2], Payload::default()).unwrap();
    let t = two.tip_pose(&straight).translation.vector;
    let b = par.body();
    let h = 4.0 * b.cap_length + 0.9 * b.length + 0.8 * tw.body().length;
    assert!(t.xy().norm() < 1e-15 && (t.z - h).abs() < 1e-15, "{t}");
}

/// What the loads above add to the bottom segment's `G`, lumped: the
/// state map of their weight `W` and its moment `r x W` about the bottom's
/// frame 1, `r` their centre of mass found from the composed poses (the
/// cap centroids, the upper segment's midpoint, the tip), and of the tip
/// force and its moment.
#[test]
fn the_loads_above_moment_the_bottom_segment_by_their_lever_arms() {
    let g = [-2.0, 1.0, -9.5];
    let bottom = common::ds10().with_gravity(g).unwrap();
    let top = common::twisting(216e3, [193.0, 111.0, 215.0, 82.0], Features::ALL);
    let (m_cap0, m_cap1, m_pay) = (0.03, 0.02, 0.07);
    let force = [0.4, -0.3, 0.2];
    let links = [
        Link {
            segment: bottom,
            top_cap_mass: m_cap0,
        },
        Link {
            segment: top,
            top_cap_mass: m_cap1,
        },
    ];
    let chain = Chain::new(&links, Payload { mass: m_pay, force }).unwrap();
    let q = [
        State::new(10.0, -4.0, 0.93, 0.1),
        State::new(-6.0, 8.0, 0.96, -0.3),
    ];
    let p = [20e3, 0.0, 0.0, 0.0];
    let mem = memories(&links);
    let ev = chain.evaluate(&q, &[&p, &p], &mem, false, None);
    let alone = softskin_core::resultant::evaluate(&bottom, &q[0], &p, &mem[0], false, None);
    // positions in the bottom's frame 1 (frame 0 lowered by the cap)
    let lift = nalgebra::Isometry3::translation(0.0, 0.0, -bottom.body().cap_length);
    let at =
        |pose: nalgebra::Isometry3<f64>, z: f64| (lift * pose * Point3::new(0.0, 0.0, z)).coords;
    let cap = bottom.body().cap_length;
    let top_frame0 = chain.mount_pose(&q, 1);
    let cap0 = at(top_frame0, -0.5 * cap);
    let mid1 = (lift
        * top_frame0
        * softskin_core::kinematics::body_frame(&top, &q[1], 0.5 * top.body().length)
        * Point3::origin())
    .coords;
    let tip = at(chain.tip_pose(&q), 0.0);
    let cap1 = at(chain.tip_pose(&q), -0.5 * top.body().cap_length);
    let m1 = top.body().mass;
    let w = Vector3::from(g);
    let first_moment = cap0 * m_cap0 + mid1 * m1 + cap1 * m_cap1 + tip * m_pay;
    let mass = m_cap0 + m1 + m_cap1 + m_pay;
    let f = Vector3::from(force);
    let moment = first_moment.cross(&w) + tip.cross(&f);
    let resultant = w * mass + f;
    let want = bottom.state_map(moment.into(), resultant.into());
    for a in 0..4 {
        let got = ev.g[a] - alone.g[a];
        assert!(
            (got - want[a]).abs() < 1e-12 * (1.0 + want[a].abs()),
            "component {a}: {got} vs {want:?}"
        );
    }
}

/// Two segments whose upper one is weightless (1e-12 kg) and unactuated,
/// hanging and straight: the lower one carries the upper's cap as if it
/// were its own payload (its stretch equals that of the lower segment
/// alone with the same mass below it), and the upper one's stretch equals
/// that of the upper alone carrying its cap; both gravity models. (Hanging:
/// upright, a Dragon Skin 10 pair with these caps is past its buckling
/// load, see the next test.)
#[test]
fn a_weightless_upper_segment_passes_its_cap_down() {
    let s = EquilibriumSettings::default();
    for model in [GravityModel::Lumped, GravityModel::Distributed] {
        let f = Features {
            gravity_model: model,
            ..Features::ALL
        };
        // (equal interface springs: unpressurised, the skin is symmetric
        // and the segment straight)
        let lower = common::parallel(216e3, [500.0; 4], f)
            .with_gravity([0.0, 0.0, 9.81])
            .unwrap();
        let mut b = *lower.body();
        b.mass = 1e-12;
        let upper = lower.with_body(b).unwrap();
        let (m_cap0, m_cap1) = (0.04, 0.09);
        let links = [
            Link {
                segment: lower,
                top_cap_mass: m_cap0,
            },
            Link {
                segment: upper,
                top_cap_mass: m_cap1,
            },
        ];
        let chain = Chain::new(&links, Payload::default()).unwrap();
        let z = [0.0; 4];
        let e = chain.solve(&[&z, &z], &memories(&links), None, &s).unwrap();
        let lower_alone = Chain::new(
            &[Link {
                segment: lower,
                top_cap_mass: m_cap0,
            }],
            Payload {
                mass: m_cap1,
                force: [0.0; 3],
            },
        )
        .unwrap()
        .solve(&[&z], &[lower.initial_memory()], None, &s)
        .unwrap();
        let upper_alone = Chain::new(
            &[Link {
                segment: upper,
                top_cap_mass: m_cap1,
            }],
            Payload::default(),
        )
        .unwrap()
        .solve(&[&z], &[upper.initial_memory()], None, &s)
        .unwrap();
        assert!(
            (e.states[0].lambda - lower_alone.states[0].lambda).abs() < 1e-10,
            "{model:?}: {:?} vs {:?}",
            e.states[0],
            lower_alone.states[0]
        );
        assert!(
            (e.states[1].lambda - upper_alone.states[0].lambda).abs() < 1e-10,
            "{model:?}: {:?} vs {:?}",
            e.states[1],
            upper_alone.states[0]
        );
        let bare = Chain::single(upper)
            .solve(&[&z], &[upper.initial_memory()], None, &s)
            .unwrap();
        assert!(
            e.states[1].lambda > bare.states[0].lambda,
            "the hanging cap's weight stretches"
        );
        assert!(e.states[0].curvature() < 1e-9 && e.states[1].curvature() < 1e-9);
    }
}

/// A two-segment arm whose lower segment is bent by one actuator: the
/// upper segment, unactuated, sags toward gravity in its own frame, where
/// alone and straight it does not bend at all. Upright (a Smooth-Sil 936
/// host, stiff enough to stand under the upper segment) its weight now
/// leans out over its base, and it bends the way the lower one does, which
/// in turn bends further than it would alone; hanging (Dragon Skin 10) it
/// swings back toward the vertical, against the lower one's bend. Both
/// gravity models; the result is an equilibrium of the stacked residual.
#[test]
fn the_upper_segment_of_a_bent_arm_sags_toward_gravity() {
    let s = EquilibriumSettings::default();
    for model in [GravityModel::Lumped, GravityModel::Distributed] {
        let f = Features {
            gravity_model: model,
            ..Features::ALL
        };
        for (host, k_int, gravity, sign) in [
            // (equal interface springs: unpressurised and alone, the
            // upper segment is straight by symmetry)
            (1.2e6, [1000.0; 4], -9.81, 1.0),
            (216e3, [500.0; 4], 9.81, -1.0),
        ] {
            let seg = common::parallel(host, k_int, f)
                .with_gravity([0.0, 0.0, gravity])
                .unwrap();
            let links = [Link::new(seg), Link::new(seg)];
            let chain = Chain::new(&links, Payload::default()).unwrap();
            let p = [seg.max_pressure(), 0.0, 0.0, 0.0];
            let z = [0.0; 4];
            let mem = memories(&links);
            let e = chain.solve(&[&p, &z], &mem, None, &s).unwrap();
            let (lo, up) = (e.states[0], e.states[1]);
            let lower_alone = solve(&seg, &p, &mem[0], Start::STRAIGHT, &s).unwrap();
            assert!(lo.kx > 1.0, "{model:?} {gravity}: {lo:?}");
            let along = (up.kx * lo.kx + up.ky * lo.ky) / lo.curvature();
            assert!(
                sign * along > 1e-3,
                "{model:?} {gravity}: upper {up:?}, lower {lo:?}"
            );
            let alone = Chain::new(&links[1..], Payload::default())
                .unwrap()
                .solve(&[&z], &mem[1..], None, &s)
                .unwrap();
            assert!(alone.states[0].curvature() < 1e-9);
            if sign > 0.0 {
                assert!(
                    lo.curvature() > lower_alone.state.curvature(),
                    "{model:?}: {} vs {}",
                    lo.curvature(),
                    lower_alone.state.curvature()
                );
            }
            let ev = chain.evaluate(&e.states[..2], &[&p, &z], &mem, false, None);
            let mut r = 0.0f64;
            for i in 0..8 {
                r = r.max((e.states[i / 4].to_array()[i % 4] - ev.g[i]).abs());
            }
            assert!(r <= s.tolerance, "residual {r}");
        }
    }
}

/// Stacked solves over a pressure grid on two- and three-segment chains
/// converge, and from a nearby equilibrium in fewer iterations.
#[test]
fn stacked_solves_converge_over_the_pressure_box() {
    let s = EquilibriumSettings::default();
    let par = common::ds10();
    let tw = common::twisting(216e3, [193.0, 111.0, 215.0, 82.0], Features::ALL);
    for segs in [vec![par, par], vec![tw, par], vec![par, tw, par]] {
        let links: Vec<Link> = segs
            .iter()
            .map(|s| Link {
                segment: *s,
                top_cap_mass: 0.02,
            })
            .collect();
        let chain = Chain::new(
            &links,
            Payload {
                mass: 0.05,
                force: [0.0; 3],
            },
        )
        .unwrap();
        let mem = memories(&links);
        let pm = par.max_pressure();
        for k in 0..12u32 {
            let f = |a: u32| ((k * 7 + a * 3) % 5) as f64 / 4.0 * pm;
            let ps: Vec<[f64; 4]> = (0..links.len() as u32)
                .map(|i| [f(i), f(i + 1) * 0.5, 0.0, f(i + 2) * 0.3])
                .collect();
            let pr: Vec<&[f64]> = ps.iter().map(|p| &p[..]).collect();
            let cold = chain
                .solve(&pr, &mem, None, &s)
                .unwrap_or_else(|e| panic!("{k}: {e}"));
            assert!(cold.report.residual <= s.tolerance);
            let warm = chain.solve(&pr, &mem, Some(cold.states()), &s).unwrap();
            assert!(warm.report.iterations <= 1, "{k}: {:?}", warm.report);
            assert!((warm.states[0].to_vector() - cold.states[0].to_vector()).amax() < 1e-8);
        }
    }
}

#[test]
fn bad_chains_and_inputs_are_typed_errors() {
    let seg = common::ds10();
    let link = Link::new(seg);
    assert_eq!(
        Chain::new(&[], Payload::default()),
        Err(ChainError::SegmentCount { got: 0 })
    );
    assert_eq!(
        Chain::new(&[link; MAX_SEGMENTS + 1], Payload::default()),
        Err(ChainError::SegmentCount { got: 5 })
    );
    let bad = Link {
        top_cap_mass: f64::NAN,
        ..link
    };
    assert!(matches!(
        Chain::new(&[link, bad], Payload::default()),
        Err(ChainError::CapMass { segment: 1, .. })
    ));
    assert!(matches!(
        Chain::new(
            &[link],
            Payload {
                mass: -1.0,
                force: [0.0; 3]
            }
        ),
        Err(ChainError::PayloadMass { .. })
    ));
    assert!(matches!(
        Chain::new(
            &[link],
            Payload {
                mass: 0.0,
                force: [0.0, f64::INFINITY, 0.0]
            }
        ),
        Err(ChainError::PayloadForce { axis: 1, .. })
    ));
    let chain = Chain::new(&[link, link], Payload::default()).unwrap();
    let mem = [seg.initial_memory(), seg.initial_memory()];
    let z = [0.0; 4];
    let s = EquilibriumSettings::default();
    assert!(matches!(
        chain.solve(&[&z], &mem, None, &s),
        Err(ChainError::PerSegment {
            what: "pressures",
            ..
        })
    ));
    assert!(matches!(
        chain.solve(&[&z, &z], &mem[..1], None, &s),
        Err(ChainError::PerSegment { what: "memory", .. })
    ));
    assert!(matches!(
        chain.solve(&[&z, &z[..3]], &mem, None, &s),
        Err(ChainError::Segment { segment: 1, .. })
    ));
    let nan = [0.0, f64::NAN, 0.0, 0.0];
    assert!(matches!(
        chain.solve(&[&nan, &z], &mem, None, &s),
        Err(ChainError::Segment { segment: 0, .. })
    ));
    let bad_start = [State::STRAIGHT, State::new(0.0, 0.0, -1.0, 0.0)];
    assert!(matches!(
        chain.solve(&[&z, &z], &mem, Some(&bad_start), &s),
        Err(ChainError::Segment { segment: 1, .. })
    ));
    let e = ChainError::CapMass {
        segment: 2,
        value: -1.0,
    };
    assert!(e.to_string().starts_with("segments[2].top_cap_mass"));
    assert_eq!(CHAIN_DIM, 16);
}

/// The stacked sensitivity `dQ/dP` against central differences of
/// solves, on a two-segment hanging chain with loads, within 1e-3
/// relative (it is taken from the solve's last Jacobian, which may be one
/// Newton step before the final state); the extrapolated start is far
/// nearer the next equilibrium than the last one.
#[test]
fn the_chain_sensitivity_matches_solves() {
    let s = EquilibriumSettings {
        tolerance: 1e-12,
        ..EquilibriumSettings::default()
    };
    let seg = common::ds10().with_gravity([0.0, 0.0, 9.81]).unwrap();
    let tw = common::twisting(216e3, [193.0, 111.0, 215.0, 82.0], Features::ALL)
        .with_gravity([0.0, 0.0, 9.81])
        .unwrap();
    let links = [
        Link {
            segment: seg,
            top_cap_mass: 0.02,
        },
        Link {
            segment: tw,
            top_cap_mass: 0.03,
        },
    ];
    let chain = Chain::new(
        &links,
        Payload {
            mass: 0.04,
            force: [0.1, 0.0, 0.0],
        },
    )
    .unwrap();
    let mem = memories(&links);
    let (p0, p1) = ([50e3, 10e3, 0.0, 0.0], [40e3, 0.0, 20e3, 0.0]);
    let e = chain.solve(&[&p0, &p1], &mem, None, &s).unwrap();
    let d = e.sensitivity.expect("a sensitivity");
    let h = 100.0;
    for (seg_i, col) in [(0usize, 0usize), (1, 0), (1, 2)] {
        let at = |sign: f64| {
            let (mut a, mut b) = (p0, p1);
            if seg_i == 0 {
                a[col] += sign * h;
            } else {
                b[col] += sign * h;
            }
            chain.solve(&[&a, &b], &mem, Some(e.states()), &s).unwrap()
        };
        let (hi, lo) = (at(1.0), at(-1.0));
        for r in 0..8 {
            let fd = (hi.states[r / 4].to_array()[r % 4] - lo.states[r / 4].to_array()[r % 4])
                / (2.0 * h);
            let got = d[(r, 8 * seg_i + col)];
            assert!(
                (fd - got).abs() < 1e-3 * got.abs() + 1e-12,
                "segment {seg_i} actuator {col} row {r}: {got} vs {fd}"
            );
        }
    }
    // a 5 kPa step: the extrapolated start is far nearer than the old one
    let p0b = [55e3, 10e3, 0.0, 0.0];
    let next = chain.solve(&[&p0b, &p1], &mem, None, &s).unwrap();
    let guess = e.extrapolate(&[&p0b, &p1]).unwrap();
    let err = |q: &[State]| {
        (0..2)
            .map(|i| (q[i].to_vector() - next.states[i].to_vector()).amax())
            .fold(0.0, f64::max)
    };
    assert!(
        err(&guess) < 0.05 * err(&e.states),
        "{} vs {}",
        err(&guess),
        err(&e.states)
    );
    assert!(e.extrapolate(&[&p0b]).is_none());
}
