"""Replay many logs at once, from one call, a thread pool, Ray or Dask.

``softskin.replay`` runs ``softskin replay`` (every sample of a sensor log
through the estimator and the mechanics prediction, into a new MCAP file
that Foxglove draws) and releases the GIL while it works: a list of logs in
one call is spread over the cores in Rust, and one call per log from Python
threads, Ray tasks or Dask tasks runs side by side. Each result is the
dict of ``softskin replay --json`` (``samples``: ``input == output +
rejected``; ``markers``: the error of seed 000 eq. 20).

The bundled logs (``fixtures/logs/*.mcap``) are replayed into OUTPUT_DIR
(default: ``./replayed``). Ray and Dask are used when installed (they are
optional); across machines, the paths must be on storage every worker
sees.

Run: python python/examples/04_replay_many.py [OUTPUT_DIR]
"""

import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import softskin

logs = sorted((Path(__file__).resolve().parents[2] / "fixtures" / "logs").glob("*.mcap"))
out = Path(sys.argv[1] if len(sys.argv) > 1 else "replayed")


def show(how, results, seconds):
    print(f"\n{how}: {len(results)} logs in {seconds:.2f} s")
    for r in results:
        if r.get("failed"):
            print(f"  {r['input']}: failed: {r['error']}")
            continue
        s = r["samples"]
        eq20 = (r["markers"] or {}).get("estimate", {}).get("overall")
        err = f", eq. 20 error {eq20 * 100:.2f} %" if eq20 is not None else ""
        print(f"  {Path(r['output']).name}: in {s['input']} = out {s['output']} + rejected {s['rejected']}{err}")


# 1. One call, a list: spread over the cores in Rust (threads=0: all of them).
t = time.perf_counter()
results = softskin.replay(logs, output_dir=out / "batch", force=True)
show("one call, a list", results, time.perf_counter() - t)

# 2. One call per log from a thread pool: the GIL is released during each
# replay, so the threads really run at once (one pipeline thread each).
t = time.perf_counter()
with ThreadPoolExecutor(max_workers=2) as pool:
    futures = [pool.submit(softskin.replay, p, output_dir=out / "threads", threads=1, force=True) for p in logs]
    results = [f.result() for f in futures]
show("a thread pool", results, time.perf_counter() - t)

# 3. Ray: one task per log (here on this machine; ray.init(address=...)
# for a cluster, with the logs on shared storage).
try:
    import ray
except ImportError:
    print("\nRay: not installed (pip install ray), skipped")
else:
    ray.init(num_cpus=2, include_dashboard=False, ignore_reinit_error=True)

    @ray.remote
    def replay_one(path, folder):
        return softskin.replay(path, output_dir=folder, threads=1, force=True)

    t = time.perf_counter()
    results = ray.get([replay_one.remote(str(p), str(out / "ray")) for p in logs])
    show("Ray", results, time.perf_counter() - t)
    ray.shutdown()

# 4. Dask: one delayed task per log, computed by the threaded scheduler
# (with dask.distributed, `Client(...).compute(tasks)` runs them on a
# cluster's workers).
try:
    import dask
except ImportError:
    print("\nDask: not installed (pip install dask), skipped")
else:
    tasks = [
        dask.delayed(softskin.replay)(str(p), output_dir=str(out / "dask"), threads=1, force=True)
        for p in logs
    ]
    t = time.perf_counter()
    results = list(dask.compute(*tasks, scheduler="threads"))
    show("Dask", results, time.perf_counter() - t)
