#!/usr/bin/env python3
"""Smooths a cloud on a Dask cluster: colorsmooth's tiles (SPEC §10) as jobs.

    python3 scripts/dask_smooth.py IN OUT --scheduler local:N|tcp://HOST:PORT
        [--bin PATH] [--work DIR] [--keep-work] [--job-threads K] [--threads K]
        [--tile-size T | --job-memory SIZE] [every `colorsmooth smooth` option]
    python3 scripts/dask_smooth.py IN… --out-dir DIR --scheduler … [--any-crs] [--skip-colorless]   (a survey)

A survey (SPEC §11: many LAS/LAZ/COPC files smoothed as one cloud; IN may
be a glob such as 'tiles/*.laz' or @LIST, a file of paths one per line)
runs as a graph of the CLI's jobs: the plan reads the files' headers only
(`tiles plan IN… PLAN`), then a bucket job per file (`tiles bucket`), a
tile job per tile once its files' bucket jobs are done (`tiles run`), and
a write job per file once the tiles that own its points are done (`tiles
write`, into DIR under the file's own name) — a file's write starts as
soon as its tiles are, not after every job. The driver then writes
DIR/index.vpc (`colorsmooth vpc`), and reports its own share of the time.
The outputs are the bytes of `colorsmooth smooth IN… --out-dir DIR`.

The job unit is the colorsmooth CLI itself: the driver runs
`colorsmooth tiles plan`, maps `colorsmooth tiles run PLAN K DIR` over the
cluster's workers (one task per tile, retried when it fails), then runs
`colorsmooth tiles merge`. Without --tile-size the tiles are the largest
whose job fits --job-memory (default 2GiB), as `smooth --memory` chooses
them (inputs that stream; an ascii or binary_compressed input needs
--tile-size). OUT is the file a single process writes
(`colorsmooth smooth IN OUT`, byte for byte; with `--tile-size` for batch).

`local:N` starts a LocalCluster of N worker processes on this machine;
`tcp://HOST:PORT` uses a running scheduler, whose workers must see the
input, the binary and the work folder at the same paths (shared storage;
see docs/scale.md). The CLI comes from --bin, else `colorsmooth` on PATH.

The work folder (the plan, its buckets, the jobs' colors) is removed on
every outcome — success, a failed plan, a job failing past its retries —
unless --keep-work is given: a folder the driver made goes whole, in a
given --work folder only what the driver wrote there. A failure (or
Ctrl-C, SIGTERM, SIGHUP) ends with a message naming the step, and exit
status 1.
"""
import argparse
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from dask.distributed import Client, LocalCluster, wait

# Set to a job number, the task for that job fails on its first attempt
# (a file in the work folder remembers it): how the test shows a retry.
FAIL_ONCE = "COLORSMOOTH_DASK_FAIL_ONCE"


def run_job(binary, plan, job, work, job_threads):
    """One tile on a worker: the CLI's `tiles run`; raises on its failure."""
    return run_cli(binary, ["run", plan, str(job), work], f"job {job}", work, job_threads, fail_as=job)


def run_cli(binary, argv, name, work, job_threads, *_after, fail_as=None):
    """The CLI's `tiles ARGV…` on a worker (once the jobs `_after` are done);
    raises on its failure. A tile job numbered as FAIL_ONCE asks fails once."""
    marker = os.path.join(work, f"failed-once-{fail_as}")
    if fail_as is not None and os.environ.get(FAIL_ONCE) == str(fail_as) and not os.path.exists(marker):
        open(marker, "w").close()
        raise RuntimeError(f"{name}: failing once, as {FAIL_ONCE} asks")
    env = dict(os.environ)
    if job_threads:
        env["RAYON_NUM_THREADS"] = str(job_threads)
    began = time.monotonic()
    done = subprocess.run([binary, "tiles", *argv], capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise RuntimeError(f"{name}: {done.stderr.strip()}")
    return time.monotonic() - began


def remove_work(work, made):
    """Removes the work folder if the driver made it, else what it wrote there."""
    if made:
        shutil.rmtree(work, ignore_errors=True)
        return
    shutil.rmtree(os.path.join(work, "plan.buckets"), ignore_errors=True)
    shutil.rmtree(os.path.join(work, "survey.buckets"), ignore_errors=True)
    for name in ["plan.json", "survey.json", *glob.glob(os.path.join(work, "tile-*.bin")),
                 *glob.glob(os.path.join(work, "failed-once-*"))]:
        try:
            os.remove(os.path.join(work, name))
        except FileNotFoundError:
            pass


def step(binary, name, argv, threads):
    """Runs the CLI's `tiles NAME` on the driver; a failure ends the run with its message."""
    env = dict(os.environ)
    if threads:
        env["RAYON_NUM_THREADS"] = str(threads)
    done = subprocess.run([binary, "tiles", name, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True, env=env)
    if done.returncode != 0:
        raise SystemExit(f"dask_smooth: tiles {name} failed (exit {done.returncode}): {done.stderr.strip()}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("paths", nargs="+", help="IN OUT, or with --out-dir the survey's files (globs, @LIST)")
    parser.add_argument("--out-dir", help="smooth the inputs as one survey, each written into this folder")
    parser.add_argument("--scheduler", required=True, help="local:N or tcp://HOST:PORT")
    parser.add_argument("--bin", help="the colorsmooth CLI (default: colorsmooth on PATH)")
    parser.add_argument("--work", help="folder for the plan and the jobs' colors (default: a temporary one)")
    parser.add_argument("--keep-work", action="store_true",
                        help="keep the work folder (the plan, its buckets, the jobs' colors) after the run")
    parser.add_argument("--threads", type=int,
                        help="threads of the driver's plan and merge (default: the driver machine's cores)")
    parser.add_argument("--tile-size", type=float,
                        help="side of the square tiles in the file's unit (default: chosen from --job-memory)")
    parser.add_argument("--job-memory", default="2GiB",
                        help="memory one job may use, which chooses the tile side when --tile-size is not given "
                             "(e.g. 512MiB, 4GB; default: 2GiB)")
    parser.add_argument("--retries", type=int, default=2)
    parser.add_argument("--job-threads", type=int,
                        help="threads of each job (default: the worker machine's cores); plan and merge use the driver's")
    args, smooth_options = parser.parse_known_args()

    if args.out_dir is None and len(args.paths) != 2:
        parser.error("give IN OUT, or IN… --out-dir DIR for a survey")
    binary = args.bin or shutil.which("colorsmooth")
    if binary is None:
        sys.exit("dask_smooth: no colorsmooth on PATH; give --bin")
    binary = os.path.abspath(binary)
    made = args.work is None or not os.path.exists(args.work)
    work = os.path.abspath(args.work or tempfile.mkdtemp(prefix="colorsmooth-dask-"))
    os.makedirs(work, exist_ok=True)
    try:
        if args.out_dir is None:
            report = run(args, binary, work, smooth_options)
        else:
            report = run_survey(args, binary, work, smooth_options)
    finally:
        if not args.keep_work:
            remove_work(work, made)
    print(json.dumps(report))


def survey_inputs(paths):
    """The survey's files: each path, glob (in sorted order) or @LIST as given."""
    files = []
    for path in paths:
        if path.startswith("@"):
            with open(path[1:]) as listed:
                files += [line.strip() for line in listed if line.strip() and not line.startswith("#")]
        elif glob.has_magic(path):
            found = sorted(glob.glob(path))
            if not found:
                raise SystemExit(f"dask_smooth: {path} matches no file")
            files += found
        else:
            files.append(path)
    names = {}
    for f in files:
        name = os.path.basename(f)
        if name in names:
            raise SystemExit(f"dask_smooth: {names[name]} and {f} would both be written to {name}: give files of different names")
        names[name] = f
    return [os.path.abspath(f) for f in files]


def cluster_for(scheduler):
    """A client of the scheduler (a LocalCluster for local:N) and the cluster to close."""
    if scheduler.startswith("local:"):
        workers = int(scheduler.split(":", 1)[1])
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        return cluster, Client(cluster)
    return None, Client(scheduler)


def run_survey(args, binary, work, smooth_options):
    """A survey: the plan from headers, the graph of bucket, tile and write
    jobs on the cluster, the VPC: the timings, the driver's share."""
    inputs = survey_inputs(args.paths)
    out_dir = os.path.abspath(args.out_dir)
    os.makedirs(out_dir, exist_ok=True)
    for f in inputs:
        if os.path.dirname(f) == out_dir:
            raise SystemExit(f"dask_smooth: {f} would be written over itself: give an --out-dir other than its folder")
    plan = os.path.join(work, "survey.json")
    started = time.monotonic()
    size = ["--tile-size", str(args.tile_size)] if args.tile_size else ["--memory", args.job_memory]
    step(binary, "plan", ["--survey", *inputs, plan, "--buckets", os.path.join(work, "survey.buckets"), *size, *smooth_options],
         args.threads)
    planned_json = json.load(open(plan))
    files, tiles = planned_json["files"], planned_json["tiles"]
    outputs = [os.path.join(out_dir, os.path.basename(f["input"])) for f in files]
    planned = time.monotonic()
    cluster, client = cluster_for(args.scheduler)
    threads = args.job_threads
    try:
        buckets = [client.submit(run_cli, binary, ["bucket", plan, str(k)], f"bucket job {k}", work, threads,
                                 retries=args.retries, pure=False, key=f"bucket-{k}")
                   for k in range(len(files))]
        tile_jobs = [client.submit(run_cli, binary, ["run", plan, str(t)], f"tile job {t}", work, threads,
                                   *[buckets[k] for k in tile["files"]], fail_as=t,
                                   retries=args.retries, pure=False, key=f"tile-{t}")
                     for t, tile in enumerate(tiles)]
        writes = [client.submit(run_cli, binary, ["write", plan, str(k), outputs[k]], f"write job {k}", work, threads,
                                *[tile_jobs[t] for t in f["owners"]],
                                retries=args.retries, pure=False, key=f"write-{k}")
                  for k, f in enumerate(files)]
        wait(writes)
        failed = [f for f in [*buckets, *tile_jobs, *writes] if f.status == "error"]
        if failed or any(w.status != "finished" for w in writes):
            first = failed[0].exception() if failed else "a write job did not finish"
            raise SystemExit(f"dask_smooth: {len(failed)} jobs failed past {args.retries} retries: {first}")
        # Each kind of job's seconds on the workers (the last attempt's): the per-job rates.
        kinds = {kind: client.gather(futures) for kind, futures in
                 [("bucket", buckets), ("tile", tile_jobs), ("write", writes)]}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    ran = time.monotonic()
    # Files without colors (--skip-colorless), copied unchanged.
    copied = [os.path.join(out_dir, os.path.basename(f)) for f in planned_json.get("without_colors", [])]
    for source, target in zip(planned_json.get("without_colors", []), copied):
        shutil.copyfile(source, target)
    vpc = os.path.join(out_dir, "index.vpc")
    every = [os.path.join(out_dir, os.path.basename(f)) for f in inputs]  # as given, as the CLI's
    done = subprocess.run([binary, "vpc", vpc, *every], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise SystemExit(f"dask_smooth: vpc failed (exit {done.returncode}): {done.stderr.strip()}")
    indexed = time.monotonic()
    driver = (planned - started) + (indexed - ran)
    return {
        "files": len(files), "tiles": len(tiles), "points": planned_json["points"], "scheduler": args.scheduler,
        "work": work, "out_dir": out_dir, "vpc": vpc,
        "seconds": {"plan": planned - started, "jobs": ran - planned, "vpc": indexed - ran,
                    "total": indexed - started, "driver": driver},
        "driver_share": driver / max(indexed - started, 1e-9),
        "job_seconds": {kind: {"sum": sum(v), "max": max(v, default=0.0), "jobs": len(v)} for kind, v in kinds.items()},
    }


def run(args, binary, work, smooth_options):
    """The plan, the jobs on the cluster and the merge: the timings."""
    args.input, args.output = args.paths
    plan = os.path.join(work, "plan.json")
    started = time.monotonic()
    size = ["--tile-size", str(args.tile_size)] if args.tile_size else ["--memory", args.job_memory]
    step(binary, "plan", [args.input, plan, *size, *smooth_options], args.threads)
    jobs = len(json.load(open(plan))["jobs"])
    planned = time.monotonic()

    cluster, client = cluster_for(args.scheduler)
    try:
        futures = client.map(run_job, [binary] * jobs, [plan] * jobs, range(jobs), [work] * jobs,
                             [args.job_threads] * jobs, retries=args.retries, pure=False)
        wait(futures)
        failed = [f for f in futures if f.status != "finished"]
        if failed:
            raise SystemExit(f"dask_smooth: {len(failed)} of {jobs} jobs failed past {args.retries} retries: "
                             f"{failed[0].exception()}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    ran = time.monotonic()
    step(binary, "merge", [plan, work, args.output], args.threads)
    merged = time.monotonic()
    return {
        "jobs": jobs, "scheduler": args.scheduler, "work": work,
        "seconds": {"plan": planned - started, "jobs": ran - planned, "merge": merged - ran, "total": merged - started},
    }


def stop(signum, _frame):
    """SIGTERM (a scheduler's stop) and SIGHUP end the run as Ctrl-C does: the work folder removed."""
    raise SystemExit(f"dask_smooth: stopped by signal {signum}")


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGHUP, stop)
    try:
        main()
    except KeyboardInterrupt:
        sys.exit("dask_smooth: interrupted")
