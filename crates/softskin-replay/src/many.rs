//! Many logs at once: a batch of replays spread over the cores.
//!
//! A batch is a list of [`Job`]s (an input log and its output), made by
//! [`jobs`] from the inputs and where their outputs go ([`Outputs`]): beside
//! each input, into one folder (`DIR/NAME.replay.mcap`, the name of
//! [`default_output`]; the folder and its parents are created when missing,
//! like `mkdir -p`, once the batch has been checked), or at given paths.
//! [`replay_many`] runs it: a shared queue (an atomic index) feeds worker
//! threads, each taking the next file; one file's failure (missing, not
//! MCAP, an output that exists) is that file's result and the others go on.
//! Results come back in the input order, whatever order the files ended in.
//!
//! Before anything runs, [`check_jobs`] refuses a batch whose outputs
//! would collide ([`BatchError::SameOutput`], two inputs of the same file
//! name in different folders replayed into one folder) or whose output is
//! another input of the same batch ([`BatchError::OutputIsInput`]);
//! [`softskin_files::check_output`] refuses a replay onto its own input.
//!
//! Threads: [`ReplaySettings::threads`] is the whole batch's budget `T` (0:
//! one per core). [`thread_plan`] runs `W = min(T, files)` files at once and
//! gives each file's pipeline `max(1, T / W)` threads, so that `W` times
//! that is at most `T` (one file gets all `T`; three files on two cores run
//! two at a time with one thread each). The output's bytes do not depend on
//! the threads (the replay's own rule), so neither do a batch's.

use crate::error::ReplayError;
use crate::replay::{default_output, replay, Diagnostic, ReplaySettings};
use crate::summary::ReplaySummary;
use softskin_files::{check_output, FileError, Overwrite};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

/// One file of a batch: the log read and the MCAP file written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Job {
    /// The input log.
    pub input: PathBuf,
    /// The output file.
    pub output: PathBuf,
}

/// Where the outputs of a batch go.
#[derive(Clone, Copy, Debug)]
pub enum Outputs<'a> {
    /// `NAME.replay.mcap` beside each input ([`default_output`]).
    Beside,
    /// `DIR/NAME.replay.mcap` for each input (created when missing).
    Folder(&'a Path),
    /// These paths, one per input, in order.
    Paths(&'a [PathBuf]),
}

/// Why a batch was refused before any file was replayed.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// No input was given.
    #[error("no input log given")]
    NoInputs,
    /// [`Outputs::Paths`] with another count than the inputs.
    #[error("{outputs} outputs for {inputs} inputs: give one output per input")]
    OutputCount {
        /// Inputs given.
        inputs: usize,
        /// Outputs given.
        outputs: usize,
    },
    /// Two inputs would be replayed into the same output.
    #[error("{first} and {second} would both be replayed into {output}: give them different file names or replay them into different folders")]
    SameOutput {
        /// The output both would write.
        output: PathBuf,
        /// The first input (in the batch's order).
        first: PathBuf,
        /// The second.
        second: PathBuf,
    },
    /// The output of one input is another input of the batch.
    #[error("{output}: the output of {input} is the input {other} of the same batch: refusing to write onto it")]
    OutputIsInput {
        /// The output path.
        output: PathBuf,
        /// The input whose output it is.
        input: PathBuf,
        /// The other input it is.
        other: PathBuf,
    },
    /// The output folder could not be created.
    #[error("{path}: creating the output folder: {source}")]
    Folder {
        /// The folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// What [`replay_many`] reports as it goes, with the index of the job (in
/// the batch's order) it is about.
#[derive(Debug)]
pub enum BatchEvent<'a> {
    /// Bytes of job `job`'s input read so far.
    Progress {
        /// The job's index.
        job: usize,
        /// Bytes read.
        bytes: u64,
    },
    /// A bad record of job `job`'s input (also a `/softskin/log` line in
    /// its output).
    Diagnostic {
        /// The job's index.
        job: usize,
        /// The record.
        diagnostic: &'a Diagnostic,
    },
    /// Job `job` ended (the same result [`replay_many`] returns for it).
    Finished {
        /// The job's index.
        job: usize,
        /// Its result.
        result: &'a Result<ReplaySummary, ReplayError>,
    },
}

/// The jobs of a batch: each input with its output ([`Outputs`]), checked
/// ([`check_jobs`]); for [`Outputs::Folder`], the folder is then created
/// when missing (with its parents).
pub fn jobs(inputs: &[PathBuf], outputs: Outputs<'_>) -> Result<Vec<Job>, BatchError> {
    if inputs.is_empty() {
        return Err(BatchError::NoInputs);
    }
    let job = |input: &PathBuf, output: PathBuf| Job {
        input: input.clone(),
        output,
    };
    let list: Vec<Job> = match outputs {
        Outputs::Beside => inputs.iter().map(|i| job(i, default_output(i))).collect(),
        Outputs::Folder(dir) => inputs.iter().map(|i| job(i, in_folder(dir, i))).collect(),
        Outputs::Paths(paths) => {
            if paths.len() != inputs.len() {
                return Err(BatchError::OutputCount {
                    inputs: inputs.len(),
                    outputs: paths.len(),
                });
            }
            inputs
                .iter()
                .zip(paths)
                .map(|(i, o)| job(i, o.clone()))
                .collect()
        }
    };
    check_jobs(&list)?;
    if let Outputs::Folder(dir) = outputs {
        std::fs::create_dir_all(dir).map_err(|source| BatchError::Folder {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    Ok(list)
}

/// `DIR/NAME.replay.mcap`: [`default_output`]'s name, in `dir`.
fn in_folder(dir: &Path, input: &Path) -> PathBuf {
    let beside = default_output(input);
    match beside.file_name() {
        Some(name) => dir.join(name),
        None => dir.join("log.replay.mcap"),
    }
}

/// A path as a comparable key: its folder resolved (links, `..`), else
/// made absolute as written (a folder that does not exist yet), and its
/// file name.
fn key(path: &Path) -> PathBuf {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let folder = std::fs::canonicalize(&folder)
        .or_else(|_| std::path::absolute(&folder))
        .unwrap_or(folder);
    match path.file_name() {
        Some(name) => folder.join(name),
        None => folder,
    }
}

/// Refuses a batch whose outputs collide or whose output is another input
/// of the batch (see the module docs): by path (a file not written yet
/// included) and, for files that exist, by device and inode
/// ([`softskin_files::check_output`]'s rule, through links).
pub fn check_jobs(jobs: &[Job]) -> Result<(), BatchError> {
    let outs: Vec<PathBuf> = jobs.iter().map(|j| key(&j.output)).collect();
    let ins: Vec<PathBuf> = jobs.iter().map(|j| key(&j.input)).collect();
    for (i, a) in jobs.iter().enumerate() {
        if let Some(k) = (0..i).find(|&k| outs[k] == outs[i]) {
            return Err(BatchError::SameOutput {
                output: a.output.clone(),
                first: jobs[k].input.clone(),
                second: a.input.clone(),
            });
        }
        let others: Vec<&Path> = jobs
            .iter()
            .enumerate()
            .filter(|&(k, _)| k != i)
            .map(|(_, j)| j.input.as_path())
            .collect();
        let by_path = (0..jobs.len()).find(|&k| k != i && ins[k] == outs[i]);
        let by_file = match check_output(&a.output, &others, Overwrite::Replace) {
            Err(FileError::SameAsInput { input, .. }) => Some(input),
            // anything else is this file's own problem, met by its replay
            _ => None,
        };
        if let Some(other) = by_path.map(|k| jobs[k].input.clone()).or(by_file) {
            return Err(BatchError::OutputIsInput {
                output: a.output.clone(),
                input: a.input.clone(),
                other,
            });
        }
    }
    Ok(())
}

/// The cores of this machine (1 when they cannot be told).
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// How a batch of `files` uses a budget of `threads` (0: one per core):
/// `(files at once, threads of each file's pipeline)`, see the module
/// docs. Both are at least 1.
pub fn thread_plan(threads: usize, files: usize) -> (usize, usize) {
    let total = if threads == 0 { cores() } else { threads };
    let workers = total.min(files).max(1);
    (workers, (total / workers).max(1))
}

/// A message from a worker to the thread that called [`replay_many`].
enum Report {
    Progress(usize, u64),
    Diagnostic(usize, Diagnostic),
    // boxed: a summary is large beside the progress reports
    Finished(usize, Box<Result<ReplaySummary, ReplayError>>),
}

/// One file's replay; a panic in it (a bug) is this file's error, not the
/// batch's end.
fn replay_job(job: &Job, opts: &ReplaySettings, index: usize, tx: &mpsc::Sender<Report>) {
    let run = std::panic::AssertUnwindSafe(|| {
        replay(
            &job.input,
            &job.output,
            opts,
            &mut |bytes| {
                let _ = tx.send(Report::Progress(index, bytes));
            },
            &mut |d| {
                let _ = tx.send(Report::Diagnostic(index, d.clone()));
            },
        )
    });
    let result = std::panic::catch_unwind(run).unwrap_or_else(|cause| {
        let what = cause
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| cause.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(ReplayError::Setup(format!(
            "{}: the replay stopped on an internal error (a bug, please report it): {what}",
            job.input.display()
        )))
    });
    let _ = tx.send(Report::Finished(index, Box::new(result)));
}

/// Replays every job of a batch (see the module docs), `opts.threads`
/// being the whole batch's threads ([`thread_plan`]). `on_event` is called
/// on the calling thread as the files go ([`BatchEvent`]). Returns one
/// result per job, in the jobs' order, each what
/// [`replay`](fn@crate::replay::replay) returned for it; a batch refused by
/// [`check_jobs`] replays nothing.
pub fn replay_many(
    jobs: &[Job],
    opts: &ReplaySettings,
    on_event: &mut dyn FnMut(BatchEvent<'_>),
) -> Result<Vec<Result<ReplaySummary, ReplayError>>, BatchError> {
    check_jobs(jobs)?;
    let (workers, per_file) = thread_plan(opts.threads, jobs.len());
    let opts = ReplaySettings {
        threads: per_file,
        ..opts.clone()
    };
    let mut results: Vec<Option<Result<ReplaySummary, ReplayError>>> =
        jobs.iter().map(|_| None).collect();
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|scope| {
        for _ in 0..workers {
            let tx = tx.clone();
            let (next, opts) = (&next, &opts);
            scope.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = jobs.get(i) else { break };
                replay_job(job, opts, i, &tx);
            });
        }
        // the workers hold the only senders: the loop ends with the last
        drop(tx);
        for report in rx {
            match report {
                Report::Progress(job, bytes) => on_event(BatchEvent::Progress { job, bytes }),
                Report::Diagnostic(job, d) => on_event(BatchEvent::Diagnostic {
                    job,
                    diagnostic: &d,
                }),
                Report::Finished(job, result) => {
                    on_event(BatchEvent::Finished {
                        job,
                        result: &result,
                    });
                    if let Some(slot) = results.get_mut(job) {
                        *slot = Some(*result);
                    }
                }
            }
        }
    });
    Ok(results
        .into_iter()
        .zip(jobs)
        .map(|(r, job)| {
            r.unwrap_or_else(|| {
                Err(ReplayError::Setup(format!(
                    "{}: the replay's thread ended without a result",
                    job.input.display()
                )))
            })
        })
        .collect())
}

/// One file's result as the JSON object of `softskin replay --json`: the
/// summary's serde serialization when it was replayed; else `{"input",
/// "output", "complete": false, "error", "failed": true}` (the error's
/// message).
pub fn result_json(job: &Job, result: &Result<ReplaySummary, ReplayError>) -> serde_json::Value {
    match result {
        Ok(s) => serde_json::to_value(s).unwrap_or_else(|e| {
            failed_json(job, &format!("the summary could not be serialized: {e}"))
        }),
        Err(e) => failed_json(job, &e.to_string()),
    }
}

fn failed_json(job: &Job, error: &str) -> serde_json::Value {
    serde_json::json!({
        "input": job.input.display().to_string(),
        "output": job.output.display().to_string(),
        "complete": false,
        "error": error,
        "failed": true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_never_oversubscribes() {
        for t in 1..=16 {
            for f in 1..=20 {
                let (w, per) = thread_plan(t, f);
                assert!(w >= 1 && per >= 1);
                assert!(w <= f, "{t} threads, {f} files: {w} at once");
                assert!(w * per <= t, "{t} threads, {f} files: {w} x {per}");
            }
        }
        // one file: every thread to it; several on two cores: one each
        assert_eq!(thread_plan(4, 1), (1, 4));
        assert_eq!(thread_plan(2, 3), (2, 1));
        assert_eq!(thread_plan(8, 3), (3, 2));
        let (w, per) = thread_plan(0, 1);
        assert_eq!((w, per), (1, cores()));
    }

    #[test]
    fn folder_outputs_use_the_default_name() {
        let j = jobs(
            &[PathBuf::from("a/x.mcap"), PathBuf::from("b/y.log")],
            Outputs::Paths(&[PathBuf::from("o1"), PathBuf::from("o2")]),
        )
        .unwrap();
        assert_eq!(j[1].output, PathBuf::from("o2"));
        assert_eq!(
            in_folder(Path::new("out"), Path::new("a/x.mcap")),
            PathBuf::from("out/x.replay.mcap")
        );
        assert!(matches!(
            jobs(&[PathBuf::from("a")], Outputs::Paths(&[])),
            Err(BatchError::OutputCount {
                inputs: 1,
                outputs: 0
            })
        ));
        assert!(matches!(
            jobs(&[], Outputs::Beside),
            Err(BatchError::NoInputs)
        ));
    }
}
