//! The replay as a pipeline: input -> estimation -> prediction -> render ->
//! sink, each stage sequential over the samples, the stages spread over
//! threads with bounded channels of batches between them. The batches keep
//! their order, and every stage does the same work whatever the grouping,
//! so the output's bytes do not depend on the number of threads.

use super::estimation::Estimation;
use super::input::Input;
use super::item::{Batch, Item};
use super::prediction::Prediction;
use super::render::Render;
use super::sink::Sink;
use crate::error::ReplayError;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

/// Batches in flight between two threads.
const CHANNEL_BATCHES: usize = 4;

/// The stages in pipeline order, without the sink.
pub(super) struct Stages<'a> {
    pub input: Input<'a>,
    pub estimation: Estimation,
    pub prediction: Prediction,
    pub render: Render,
}

/// A stage after the input.
enum Step {
    Estimation(Box<Estimation>),
    Prediction(Box<Prediction>),
    Render(Box<Render>),
}

impl Step {
    fn process(&mut self, b: &mut Batch) -> Result<(), ReplayError> {
        match self {
            Step::Estimation(s) => s.process(b),
            Step::Prediction(s) => s.process(b),
            Step::Render(s) => s.process(b),
        }
    }
}

/// Relative cost of each stage per sample (input, estimation, prediction,
/// render, sink), which decides how the stages are grouped onto threads.
/// `perf` on a one-thread replay of the 30 000-sample 1 kHz spiral of
/// `benches/replay.rs` puts the sink (writing, zstd; half of it the copies
/// of the input's records) at ~31 %, the input at ~17 % and the rest at
/// 7-14 % each, but the input's reading and decompressing costs more beside
/// other threads than alone: on 2 threads (session 9, 2-core AMD EPYC)
/// input + estimation | the rest ran 29 000-34 000 samples/s, input ..
/// prediction | render + sink 24 000-27 000 and everything but the sink |
/// the sink 24 000-26 000. These weights choose the first.
const COST: [f64; 5] = [30.0, 12.0, 14.0, 7.0, 31.0];

/// The stages' grouping onto `threads` threads: the sizes of contiguous
/// groups (in pipeline order, summing to 5) whose largest cost is least.
fn grouping(threads: usize) -> Vec<usize> {
    let n = COST.len();
    let k = threads.clamp(1, n);
    // every split into k contiguous non-empty groups (at most C(4, 4) = 1 ..
    // C(4, 2) = 6 of them): the one with the least largest group
    let mut best: (f64, Vec<usize>) = (f64::INFINITY, vec![n]);
    let mut sizes = vec![1; k];
    fn visit(i: usize, left: usize, sizes: &mut Vec<usize>, best: &mut (f64, Vec<usize>)) {
        if i + 1 == sizes.len() {
            sizes[i] = left;
            let mut at = 0;
            let mut worst = 0.0f64;
            for &s in sizes.iter() {
                worst = worst.max(COST[at..at + s].iter().sum());
                at += s;
            }
            if worst < best.0 {
                *best = (worst, sizes.clone());
            }
            return;
        }
        for s in 1..=left - (sizes.len() - i - 1) {
            sizes[i] = s;
            visit(i + 1, left - s, sizes, best);
        }
    }
    visit(0, n, &mut sizes, &mut best);
    best.1
}

/// The number of threads `threads` asks for: itself, or one per core when 0.
pub(super) fn thread_count(threads: usize) -> usize {
    if threads > 0 {
        threads
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }
}

/// Runs the pipeline to the end of the input (or a fatal item) on
/// `threads` threads (the caller's among them: the sink runs there).
/// Returns the stages with their counts.
pub(super) fn run<'a>(
    stages: Stages<'a>,
    sink: &mut Sink<'_>,
    threads: usize,
) -> Result<Stages<'a>, ReplayError> {
    let Stages {
        mut input,
        estimation,
        prediction,
        render,
    } = stages;
    let mut steps = vec![
        Step::Estimation(Box::new(estimation)),
        Step::Prediction(Box::new(prediction)),
        Step::Render(Box::new(render)),
    ];
    let groups = grouping(thread_count(threads));
    if groups.len() == 1 {
        let r = run_alone(&mut input, &mut steps, sink);
        return r.and_then(|()| reassemble(input, steps));
    }
    // group 0 holds the input and the first (size - 1) steps; the last
    // group's steps run on this thread before the sink
    let mut rest = steps.into_iter();
    let mut take = |n: usize| -> Vec<Step> { rest.by_ref().take(n).collect() };
    let first_steps = take(groups[0] - 1);
    let middle: Vec<Vec<Step>> = groups[1..groups.len() - 1]
        .iter()
        .map(|&s| take(s))
        .collect();
    let last_steps = take(groups[groups.len() - 1].saturating_sub(1));
    std::thread::scope(|scope| {
        let (tx, mut rx) = sync_channel::<Batch>(CHANNEL_BATCHES);
        let source = scope.spawn(move || {
            let mut steps = first_steps;
            while let Some(mut b) = input.next_batch() {
                let stop = process(&mut steps, &mut b);
                if tx.send(b).is_err() || stop {
                    break;
                }
            }
            (input, steps)
        });
        let mut workers = Vec::new();
        for steps in middle {
            let (tx, next) = sync_channel::<Batch>(CHANNEL_BATCHES);
            let from = std::mem::replace(&mut rx, next);
            workers.push(scope.spawn(move || relay(steps, from, tx)));
        }
        let mut last = last_steps;
        let mut result = Ok(());
        for mut b in rx.iter() {
            process(&mut last, &mut b);
            if let Err(e) = sink.write(b) {
                result = Err(e);
                break;
            }
        }
        drop(rx);
        let joined = source.join();
        let mut all = Vec::new();
        let input = match joined {
            Ok((input, steps)) => {
                all.extend(steps);
                Some(input)
            }
            Err(_) => None,
        };
        for w in workers {
            match w.join() {
                Ok(steps) => all.extend(steps),
                Err(_) => result = result.and(Err(panicked())),
            }
        }
        all.extend(last);
        result?;
        let input = input.ok_or_else(panicked)?;
        reassemble(input, all)
    })
}

/// A middle group: batches from `from`, through `steps`, to `to`.
fn relay(mut steps: Vec<Step>, from: Receiver<Batch>, to: SyncSender<Batch>) -> Vec<Step> {
    for mut b in from.iter() {
        let stop = process(&mut steps, &mut b);
        if to.send(b).is_err() || stop {
            break;
        }
    }
    steps
}

/// The batch through `steps`; a stage's error is put in the batch as a
/// fatal item (the sink ends the replay on it) and says stop.
fn process(steps: &mut [Step], b: &mut Batch) -> bool {
    for s in steps.iter_mut() {
        if let Err(e) = s.process(b) {
            b.items.push(Item::Fatal(e));
            return true;
        }
    }
    false
}

/// Every stage on this thread, batch by batch.
fn run_alone(
    input: &mut Input<'_>,
    steps: &mut [Step],
    sink: &mut Sink<'_>,
) -> Result<(), ReplayError> {
    while let Some(mut b) = input.next_batch() {
        process(steps, &mut b);
        sink.write(b)?;
    }
    Ok(())
}

fn panicked() -> ReplayError {
    ReplayError::Setup("a replay thread stopped unexpectedly".into())
}

fn reassemble(input: Input<'_>, steps: Vec<Step>) -> Result<Stages<'_>, ReplayError> {
    let (mut e, mut p, mut r) = (None, None, None);
    for s in steps {
        match s {
            Step::Estimation(s) => e = Some(s),
            Step::Prediction(s) => p = Some(s),
            Step::Render(s) => r = Some(s),
        }
    }
    match (e, p, r) {
        (Some(estimation), Some(prediction), Some(render)) => Ok(Stages {
            input,
            estimation: *estimation,
            prediction: *prediction,
            render: *render,
        }),
        _ => Err(panicked()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groupings_cover_the_stages_in_order() {
        for threads in 1..=8 {
            let g = grouping(threads);
            assert_eq!(g.iter().sum::<usize>(), COST.len());
            assert_eq!(g.len(), threads.min(COST.len()));
            assert!(g.iter().all(|&s| s >= 1));
        }
        assert_eq!(grouping(1), vec![5]);
        assert_eq!(grouping(5), vec![1; 5]);
        // two threads: input and estimation beside the rest
        assert_eq!(grouping(2), vec![2, 3]);
    }
}
