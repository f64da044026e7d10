#!/usr/bin/python3
"""A bbox page of 1,000 steps over a PostGIS store of 10 million steps, at the reader and over
HTTP. feature_query_bench fills the store (2,000 walks of 5,000 steps in a 10 km city) and
times the reader (median of 50; target under 20 ms); then a `traverse serve --store` on the
same database answers the same box as WFS 2.0 GetFeature (GeoJSON) and as OGC API – Features
items, each the median of 50 requests with the response cache off (every answer read from
PostGIS). A durable PostgreSQL (fsync on) is started for the run (tests/pg_cluster.py).

usage: postgis_http_bench.py [--bin build/release/traverse] [--bench build/release/tests/bench/feature_query_bench]
"""
import argparse
import os
import re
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

RUNS = 50


def median_ms(endpoint, path, token, expect):
    times = []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        r = endpoint.request("GET", path, token=token, timeout=120)
        times.append((time.perf_counter() - t0) * 1e3)
        assert r.status == 200, r
    n = r.body.count(b'"type":"Feature"') + r.body.count(b'"type": "Feature"')
    if n != expect:
        print(f"  warning: {path[:60]}… returned {n} features, not {expect}")
    return statistics.median(times), len(r.body)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    build = os.path.join(here, "..", "..", "build", "release")
    ap.add_argument("--bin", default=os.path.join(build, "traverse"))
    ap.add_argument("--bench", default=os.path.join(build, "tests", "bench", "feature_query_bench"))
    a = ap.parse_args()
    harness.BIN = os.path.realpath(a.bin)
    why = pg_cluster.unavailable()
    if why:
        print("postgis_http_bench: skipped: " + why)
        return 0
    tmp = tempfile.mkdtemp(prefix="traverse-postgis-bench-")
    os.chmod(tmp, 0o755)
    cluster = os.path.join(tmp, "pg")
    server = None
    try:
        admin = pg_cluster.start(cluster, fast=False)
        uri = pg_cluster.create_database(admin, "bench10m")
        out = subprocess.run([a.bench, os.path.join(tmp, "gpkg"), "--postgres", uri],
                             capture_output=True, text=True, check=True).stdout
        pg_part = out[out.find("PostGIS"):] if "PostGIS" in out else out
        print(pg_part.rstrip())
        boxes = re.findall(r"bbox ([-\d.]+),([-\d.]+),([-\d.]+),([-\d.]+) holds (\d+) steps", out)
        box = ",".join(boxes[-1][:4])
        token = harness.run("token", "create", "--store", uri, "--name", "reader", "--role",
                            "reader").stdout.strip().splitlines()[-1]
        server = harness.Server(os.path.join(tmp, "data"), "--response-cache-mb", "0", store=uri).start()
        wfs = ("/wfs?service=WFS&version=2.0.0&request=GetFeature&typeNames=steps&count=1000"
               f"&bbox={box},urn:ogc:def:crs:OGC:1.3:CRS84&outputFormat=application/json")
        oapif = f"/ogc/collections/steps/items?bbox={box}&limit=1000&f=json"
        print(f"\nover HTTP, the same box ({boxes[-1][4]} steps), response cache off, median of {RUNS}:")
        for name, path in (("WFS GetFeature, GeoJSON", wfs), ("OGC API items", oapif)):
            ms, size = median_ms(server, path, token, 1000)
            print(f"  {name:28s} {ms:8.2f} ms  ({size / 1e3:.0f} kB)")
    finally:
        if server:
            server.stop()
        pg_cluster.stop(cluster)
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
