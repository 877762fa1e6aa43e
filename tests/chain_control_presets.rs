//! The chain's controller on the chain presets themselves (issue 21:
//! "controller reach tests as for one segment, on both chain presets"):
//! `arm2-dragonskin10` and `arm3-mixed`, 50 random reachable targets each
//! (tip positions and the top segment's states, alternately), every one
//! reached cold to 1e-9.

use softskin::core::chain::{Chain, ChainEquilibrium};
use softskin::core::chain_control::{ChainControlSettings, ChainController, ChainGoal};
use softskin::core::control::Target;
use softskin::core::mechanics::EquilibriumSettings;
use softskin::core::random::SplitMix64;

/// The equilibrium of random pressures, cold.
fn random_equilibrium(chain: &Chain, rng: &mut SplitMix64) -> ChainEquilibrium {
    let p: Vec<Vec<f64>> = chain
        .links()
        .iter()
        .map(|l| {
            (0..l.segment.n_actuators())
                .map(|_| rng.uniform() * l.segment.max_pressure())
                .collect()
        })
        .collect();
    let rows: Vec<&[f64]> = p.iter().map(|v| &v[..]).collect();
    let mem = chain.initial_memory();
    chain
        .solve(
            &rows,
            &mem[..chain.len()],
            None,
            &EquilibriumSettings::default(),
        )
        .expect("converges")
}

#[test]
fn every_reachable_target_of_the_chain_presets_is_reached() {
    for name in softskin::model::chain_preset_names() {
        let chain = softskin::model::load_chain(name).expect("preset").chain;
        let mut ctl = ChainController::new(chain, ChainControlSettings::default()).unwrap();
        let mut rng = SplitMix64::new(11);
        let top = chain.len() - 1;
        for k in 0..50 {
            let e = random_equilibrium(&chain, &mut rng);
            let goal = if k % 2 == 0 {
                let t = chain.tip_pose(e.states()).translation.vector;
                ChainGoal::Tip {
                    position: [t[0], t[1], t[2]],
                }
            } else {
                let l = chain.links()[top].segment.body().length;
                ChainGoal::Segment {
                    segment: top,
                    target: Target {
                        state: e.states[top],
                        weights: [1.0, 1.0, 2.0 / l, 1.0],
                    },
                }
            };
            ctl.reset();
            let c = ctl.solve(&goal).expect("a command");
            assert!(
                c.reachable,
                "{name} target {k}: error {} after {} starts ({:?})",
                c.error, c.starts, c.report.status
            );
        }
    }
}
