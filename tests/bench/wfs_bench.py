#!/usr/bin/python3
"""Feature-server benchmark: GetFeature of 1,000 steps as GeoJSON and as GML 3.2 at 32
concurrent connections (wrk), Traverse side by side with MapServer 8 (Debian's mapserv as
FastCGI behind lighttpd, the same GeoPackage, the same request), measured in the same run.

usage: wfs_bench.py [--bin build/release/traverse] [--seconds 10] [--threads 2]
Prints requests/s and the 99th-percentile latency of each; the goal is at least 5x MapServer's
throughput and p99 under 50 ms. First it prints the machine's floor: the same wrk against
lighttpd sending a 12-byte static file, whose p99 no server measured this way can go below.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "server"))
import harness  # noqa: E402

MAPFILE = """MAP
  NAME "traverse_bench"
  EXTENT -180 -90 180 90
  PROJECTION "init=epsg:4326" END
  OUTPUTFORMAT
    NAME "geojson"
    DRIVER "OGR/GEOJSON"
    MIMETYPE "application/json; subtype=geojson"
    FORMATOPTION "STORAGE=stream"
    FORMATOPTION "FORM=SIMPLE"
  END
  WEB
    METADATA
      "wfs_title" "MapServer on the Traverse GeoPackage"
      "wfs_onlineresource" "http://127.0.0.1:{port}/mapserv?"
      "wfs_srs" "EPSG:4326"
      "wfs_enable_request" "*"
      "wfs_getfeature_formatlist" "geojson"
    END
  END
  LAYER
    NAME "steps"
    TYPE POINT
    STATUS ON
    CONNECTIONTYPE OGR
    CONNECTION "{gpkg}"
    DATA "steps"
    PROJECTION "init=epsg:4326" END
    METADATA
      "wfs_title" "steps"
      "gml_include_items" "all"
      "gml_types" "auto"
      "wfs_enable_request" "*"
      "wfs_getfeature_formatlist" "geojson"
    END
  END
END
"""

LIGHTTPD = """server.document-root = "{root}"
server.port = {port}
server.bind = "127.0.0.1"
server.modules = ("mod_fastcgi")
server.errorlog = "{root}/lighttpd.err"
fastcgi.server = ("/mapserv" => ((
  "socket" => "{root}/mapserv.sock",
  "bin-path" => "/usr/bin/mapserv",
  "bin-environment" => ("MAPSERVER_CONFIG_FILE" => "{root}/mapserver.conf"),
  "max-procs" => {procs},
  "check-local" => "disable"
)))
"""


def wrk(url, seconds, threads, connections=32, headers=()):
    cmd = ["wrk", "-t", str(threads), "-c", str(connections), "-d", f"{seconds}s", "--latency"]
    for h in headers:
        cmd += ["-H", h]
    out = subprocess.run(cmd + [url], capture_output=True, text=True, check=True).stdout
    rps = float(re.search(r"Requests/sec:\s+([\d.]+)", out).group(1))
    p99 = re.search(r"99%\s+([\d.]+)(us|ms|s)", out)
    scale = {"us": 1e-3, "ms": 1.0, "s": 1e3}[p99.group(2)]
    errors = re.search(r"Non-2xx or 3xx responses: (\d+)", out)
    socket_errors = re.search(r"Socket errors: (.*)", out)
    return rps, float(p99.group(1)) * scale, (int(errors.group(1)) if errors else 0), socket_errors


def fetch(url):
    with urllib.request.urlopen(url, timeout=60) as r:
        return r.read()


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(here, "..", "..", "build", "release", "traverse"))
    ap.add_argument("--seconds", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    harness.BIN = os.path.realpath(a.bin)
    for tool in ("wrk", "lighttpd", "mapserv"):
        if not shutil.which(tool):
            sys.exit(f"wfs_bench: {tool} is not installed (scripts/install-deps.sh installs it)")
    tmp = tempfile.mkdtemp(prefix="traverse-wfs-bench-")
    store = os.path.join(tmp, "data")
    device = harness.run("token", "create", "--data", store, "--name", "d", "--role", "device").stdout.split()[-1]
    path = os.path.join(tmp, "hour.json")
    harness.run("simulate", "hour", "-o", path)
    server = harness.Server(store, "--public-read").start()
    ms_port = server.port + 1
    uncached = None
    lighttpd = None
    try:
        with open(path, "rb") as f:
            r = server.request("POST", "/api/v1/sessions", f.read(), {"Content-Type": "application/json"},
                               token=device, timeout=300)
        assert r.status == 201, r
        sid = r.json()["id"]
        while True:
            st = server.request("GET", f"/api/v1/sessions/{sid}").json()
            if st["status"] in ("done", "failed"):
                break
            time.sleep(0.05)
        assert st["status"] == "done", st
        gpkg = os.path.join(store, "traverse.gpkg")
        with open(os.path.join(tmp, "bench.map"), "w") as f:
            f.write(MAPFILE.format(port=ms_port, gpkg=gpkg))
        # MapServer 8 reads its map file's location from a config file.
        with open(os.path.join(tmp, "mapserver.conf"), "w") as f:
            f.write(f'CONFIG\n  ENV\n    MS_MAP_PATTERN "^{tmp}/"\n    MS_MAPFILE "{tmp}/bench.map"\n  END\nEND\n')
        with open(os.path.join(tmp, "lighttpd.conf"), "w") as f:
            f.write(LIGHTTPD.format(root=tmp, port=ms_port, procs=os.cpu_count() or 2))
        lighttpd = subprocess.Popen(["lighttpd", "-D", "-f", os.path.join(tmp, "lighttpd.conf")])
        # The same store behind a second Traverse without its response cache: every request is
        # read from the GeoPackage and encoded again.
        server.stop()
        server = harness.Server(store, "--public-read").start()
        uncached = harness.Server(store, "--public-read", "--response-cache-mb", "0")
        uncached.log_path = os.path.join(tmp, "uncached.log")
        uncached.start()
        time.sleep(1.0)
        q = "SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&COUNT=1000"
        cases = {
            "GeoJSON": (f"/wfs?{q}&TYPENAMES=traverse:steps&OUTPUTFORMAT=application/json",
                        f"http://127.0.0.1:{ms_port}/mapserv?{q}&TYPENAMES=steps&OUTPUTFORMAT=geojson"),
            "GML 3.2": (f"/wfs?{q}&TYPENAMES=traverse:steps",
                        f"http://127.0.0.1:{ms_port}/mapserv?{q}&TYPENAMES=steps"),
        }
        print(f"store: {st['steps']} steps of a one-hour walk; wrk -t{a.threads} -c32 -d{a.seconds}s; "
              f"MapServer 8 FastCGI with {os.cpu_count()} processes")
        # The floor of this machine: the same wrk against lighttpd sending a 12-byte static file.
        # Its p99 is what the load generator and the server sharing the cores cost by themselves
        # (on a 2-core VM, tens of ms while its median is a fraction of one).
        with open(os.path.join(tmp, "floor.txt"), "w") as f:
            f.write("hello world\n")
        floor = wrk(f"http://127.0.0.1:{ms_port}/floor.txt", a.seconds, a.threads)
        print(f"floor, lighttpd static 12-byte file: {floor[0]:.0f} req/s p99 {floor[1]:.1f} ms")
        for name, (path, theirs) in cases.items():
            urls = {"Traverse": f"http://127.0.0.1:{server.port}{path}",
                    "Traverse, no cache": f"http://127.0.0.1:{uncached.port}{path}",
                    "MapServer": theirs}
            for who, url in urls.items():
                body = fetch(url)
                n = body.count(b'"Feature"') if name == "GeoJSON" else body.count(b"<wfs:member")
                if n != 1000:
                    print(f"  warning: {who} {name} returned {n} features: {body[:300]!r}")
            rows = {who: wrk(url, a.seconds, a.threads) for who, url in urls.items()}
            m = rows["MapServer"]
            line = f"GetFeature 1,000 steps, {name}:"
            for who in ("Traverse", "Traverse, no cache"):
                t = rows[who]
                line += (f" {who} {t[0]:.0f} req/s p99 {t[1]:.1f} ms ({t[2]} non-2xx, "
                         f"{t[0] / m[0]:.1f}x MapServer);")
            line += f" MapServer {m[0]:.0f} req/s p99 {m[1]:.1f} ms ({m[2]} non-2xx)"
            print(line + "  [goal: >= 5x MapServer, p99 < 50 ms]")
    finally:
        if lighttpd:
            lighttpd.terminate()
            lighttpd.wait()
        server.stop()
        if uncached:
            uncached.stop()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
