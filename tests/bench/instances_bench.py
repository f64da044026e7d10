#!/usr/bin/python3
"""Several instances on one PostGIS: throughput with one and with two `traverse serve --store`
instances on the same database, measured side by side in one run, each behind the same nginx
(docker/nginx.conf) so that the only difference is the number of instances. Prints medians
and the ratio two : one.

  uploads → done   N simulated walks posted by 4 clients at once through nginx, from the
                   first byte to the last session `done` (polling): sessions per second
  WFS GetFeature   wrk through nginx, a page of 100 steps, the response cache off (every
                   answer read from PostGIS): requests per second and p99

A real PostgreSQL 15 + PostGIS is started for the run (tests/pg_cluster.py) with its durable
defaults (fsync on): the figures are a deployment's, not the test cluster's.

usage: instances_bench.py [--bin build/release/traverse] [--rounds 3] [--walks 16] [--seconds 10]
"""
import argparse
import concurrent.futures
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "server"))
sys.path.insert(0, os.path.join(here, ".."))
import harness  # noqa: E402
import pg_cluster  # noqa: E402
from test_instances import NGINX, Nginx  # noqa: E402
from wfs_bench import wrk  # noqa: E402


def one_round(tmp, admin_uri, instances, walks, seconds, round_no):
    name = f"bench_{instances}_{round_no}"
    uri = pg_cluster.create_database(admin_uri, name)
    tokens = {}
    for role in ("device", "reader"):
        out = harness.run("token", "create", "--store", uri, "--name", role, "--role", role)
        tokens[role] = out.stdout.strip().splitlines()[-1]
    servers = []
    for i in range(instances):
        servers.append(harness.Server(os.path.join(tmp, f"{name}-{i}"), "--response-cache-mb", "0",
                                      store=uri).start())
    ports = [s.port for s in servers]
    lb = Nginx(os.path.join(tmp, f"{name}-nginx"), ports if instances == 2 else ports * 2).start()
    try:
        started = time.time()

        def upload(body):
            r = lb.request("POST", "/api/v1/sessions", body, {"Content-Type": "application/json"},
                           token=tokens["device"], timeout=300)
            assert r.status == 201, r
            return r.json()["id"]

        with concurrent.futures.ThreadPoolExecutor(4) as pool:
            ids = list(pool.map(upload, walks))
        for sid in ids:
            assert lb.wait_done(sid, tokens["reader"], timeout=600)["status"] == "done", sid
        uploads_per_s = len(walks) / (time.time() - started)

        path = ("/wfs?service=WFS&version=2.0.0&request=GetFeature&typeNames=steps&count=100"
                "&startIndex=200&outputFormat=application/json")
        rps, p99, errors, socket_errors = wrk(f"http://127.0.0.1:{lb.port}{path}", seconds, 2,
                                              headers=[f"Authorization: Bearer {tokens['reader']}"])
        if errors or socket_errors:
            print(f"  warning: {errors} non-2xx answers, socket errors {socket_errors}")
        return uploads_per_s, rps, p99
    finally:
        lb.stop()
        for s in servers:
            s.stop()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(here, "..", "..", "build", "release", "traverse"))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--walks", type=int, default=16)
    ap.add_argument("--seconds", type=int, default=10)
    a = ap.parse_args()
    harness.BIN = os.path.realpath(a.bin)
    why = pg_cluster.unavailable()
    if why or not os.access(NGINX, os.X_OK) or not shutil.which("wrk"):
        print("instances_bench: skipped: " + (why or "nginx or wrk is not installed"))
        return 0
    tmp = tempfile.mkdtemp(prefix="traverse-instances-bench-")
    os.chmod(tmp, 0o755)
    cluster = os.path.join(tmp, "pg")
    try:
        admin = pg_cluster.start(cluster, fast=False)
        walks = [harness.simulate(s, tmp, "--seed", str(seed))
                 for seed in range(1, a.walks // 2 + 1) for s in ("straight", "loop")]
        print(f"{len(walks)} simulated walks per round ({sum(map(len, walks)) / 1e6:.1f} MB), "
              f"{os.cpu_count()} cores; nginx round robin in front of 1 or 2 instances; "
              f"wrk -t2 -c32 -d{a.seconds}s")
        figures = {1: [], 2: []}
        for r in range(a.rounds):  # interleaved, so that a busy moment hits both alike
            for n in (1, 2):
                f = one_round(tmp, admin, n, walks, a.seconds, r)
                figures[n].append(f)
                print(f"  round {r + 1}, {n} instance{'s' if n > 1 else ''}: {f[0]:.2f} uploads/s, "
                      f"WFS {f[1]:.0f} req/s p99 {f[2]:.1f} ms")
        med = {n: [statistics.median(x[i] for x in figures[n]) for i in range(3)] for n in (1, 2)}
        print(f"uploads reconstructed (201 to done): one {med[1][0]:.2f}/s, two {med[2][0]:.2f}/s, "
              f"ratio {med[2][0] / med[1][0]:.2f} (target >= 0.9)")
        print(f"WFS GetFeature, 100 steps: one {med[1][1]:.0f} req/s (p99 {med[1][2]:.1f} ms), "
              f"two {med[2][1]:.0f} req/s (p99 {med[2][2]:.1f} ms), ratio "
              f"{med[2][1] / med[1][1]:.2f} (target >= 0.9)")
    finally:
        pg_cluster.stop(cluster)
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
