#!/usr/bin/python3
"""Hostile-load benchmark (issue 26): the attacks that once took the server down, all at once,
at the strength they were found with, for --seconds (default 60), on 127.0.0.1 only:

  - 16 connections announcing 256 MB bodies, a byte every 5 s (POST /healthz, and uploads
    without a token), each reconnecting a second after it is cut;
  - invented 60 kB HTTP methods, pipelined, at 2,000 requests/s or more;
  - four concurrent WFS filters of 900 BBOX terms in EPSG:2056 over ~60,000 steps, and four
    of 16 (the most a filter may have), which are run;
  - a 40 MB XML POST to /wfs, again and again;
  - 16 gzip bombs (260 kB inflating to 255 MB) without a token, sixteen a second;
  - two zips of 1,000 entries sharing one 200 MB deflate stream, with a device token.

Meanwhile it asks /healthz every second (each must answer within 100 ms), uploads a normal
session every few seconds and reads a page of the WFS every second (each must succeed), and
samples the server's resident memory (its peak must stay under 1 GB).

usage: attack_bench.py [--bin build/release/traverse] [--seconds 60] [--walks 10]
Prints each attack's count of requests and answers, the health latencies, the normal requests'
successes and the peak RSS, then PASS or FAIL against those three targets.
"""
import argparse
import collections
import gzip
import json
import multiprocessing as mp
import os
import random
import shutil
import socket
import struct
import sys
import tempfile
import threading
import time
import zlib
import http.client

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "server"))
import harness  # noqa: E402

MB = 1 << 20


def status_of(answer):
    """The status code of the first HTTP response in `answer`, or a word for what happened."""
    if not answer:
        return "closed"
    try:
        return answer.split(b" ", 2)[1].decode()
    except IndexError:
        return "garbled"


def exchange(port, data, read_timeout=30, pace=None):
    """Sends `data` (all, or its first part then `pace` bytes by bytes) and returns the answer."""
    s = socket.create_connection(("127.0.0.1", port), timeout=read_timeout)
    answer = b""
    try:
        s.sendall(data)
        while True:
            part = s.recv(65536)
            if not part:
                break
            answer += part
            if b"\r\n\r\n" in answer:
                head, _, rest = answer.partition(b"\r\n\r\n")
                length = [l for l in head.split(b"\r\n") if l.lower().startswith(b"content-length:")]
                if length and len(rest) >= int(length[0].split(b":")[1]):
                    break
    except (ConnectionResetError, BrokenPipeError, socket.timeout):
        pass
    finally:
        s.close()
    return answer


# --- the attacks: each runs in its own process until `until` and returns a Counter ------------

def post_loop(name, port, until, path, ctype, body, pause, token=None, encoding=None, timeout=120,
              out=None):
    """POSTs `body` again and again (one connection each), `pause` s apart, counting answers."""
    head = f"POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: {ctype}\r\n"
    if token:
        head += f"Authorization: Bearer {token}\r\n"
    if encoding:
        head += f"Content-Encoding: {encoding}\r\n"
    request = (head + f"Content-Length: {len(body)}\r\nConnection: close\r\n\r\n").encode() + body
    seen = collections.Counter()
    while time.time() < until:
        seen[status_of(exchange(port, request, timeout))] += 1
        time.sleep(pause)
    out.put((name, seen))


def announce(port, until, path, out):
    """One connection announcing 256 MB, then a byte every 5 s, reconnecting when cut."""
    seen = collections.Counter()
    while time.time() < until:
        try:
            s = socket.create_connection(("127.0.0.1", port), timeout=6)
            s.sendall(f"POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                      f"Content-Length: 268435455\r\n\r\n".encode())
            answer = b""
            while time.time() < until:
                s.settimeout(5)
                try:
                    part = s.recv(4096)
                    if not part:
                        break
                    answer += part
                    break
                except socket.timeout:
                    s.sendall(b"x")
            seen[status_of(answer) if answer else "held"] += 1
            s.close()
            time.sleep(1)  # then the next connection: 16 at a time, as the attack was found
        except OSError as e:
            seen[type(e).__name__] += 1
            time.sleep(0.1)
    out.put(("16 x announce 256 MB " + path, seen))


def methods(port, until, out):
    """Invented 60 kB methods, pipelined 32 at a time on keep-alive connections."""
    seen = collections.Counter()
    # Random bytes mapped onto letters: every method is new (as the metrics attack needs).
    letters = bytes(ord("A") + i % 26 for i in range(256))
    while time.time() < until:
        try:
            s = socket.create_connection(("127.0.0.1", port), timeout=10)
            f = s.makefile("rb")
            while time.time() < until:
                batch = b"".join(os.urandom(60000).translate(letters) + b" /healthz HTTP/1.1\r\n"
                                 b"Host: x\r\n\r\n" for _ in range(32))
                s.sendall(batch)
                for _ in range(32):
                    line = f.readline()
                    if not line:
                        raise ConnectionResetError
                    code = line.split(b" ", 2)[1].decode()
                    length = 0
                    while (h := f.readline()) not in (b"\r\n", b""):
                        if h.lower().startswith(b"content-length:"):
                            length = int(h.split(b":")[1])
                    f.read(length)
                    seen[code] += 1
            s.close()
        except OSError as e:
            seen[type(e).__name__] += 1
    out.put(("invented 60 kB methods", seen))


def box_filter(boxes):
    terms = "".join(
        f'<fes:BBOX><fes:ValueReference>geom</fes:ValueReference><gml:Envelope srsName="EPSG:2056">'
        f"<gml:lowerCorner>{x} {y}</gml:lowerCorner><gml:upperCorner>{x + 20} {y + 20}"
        f"</gml:upperCorner></gml:Envelope></fes:BBOX>" for x, y in boxes)
    return ('<?xml version="1.0"?><wfs:GetFeature service="WFS" version="2.0.0" '
            'xmlns:wfs="http://www.opengis.net/wfs/2.0" xmlns:fes="http://www.opengis.net/fes/2.0" '
            'xmlns:gml="http://www.opengis.net/gml/3.2"><wfs:Query typeNames="steps">'
            f"<fes:Filter><fes:Or>{terms}</fes:Or></fes:Filter></wfs:Query></wfs:GetFeature>").encode()


def filters(port, until, reader, boxes, out):
    rng = random.Random(os.getpid())
    body = box_filter([(2538000 + rng.uniform(-800, 800), 1152000 + rng.uniform(-800, 800))
                       for _ in range(boxes)])
    # Four at a time, as found; a pause after each answer, not a flood of refusals.
    post_loop(f"4 x WFS filter of {boxes} BBOX in EPSG:2056 ({len(body) // 1024} kB)", port, until,
              "/wfs", "text/xml", body, 0.5, token=reader, out=out)


def big_xml(port, until, reader, out):
    seen = collections.Counter()
    body = b"<x/>" * (10 * MB)  # 40 MB
    while time.time() < until:
        s = socket.create_connection(("127.0.0.1", port), timeout=30)
        answer = b""
        try:
            s.sendall(b"POST /wfs HTTP/1.1\r\nHost: x\r\nContent-Type: text/xml\r\nAuthorization: Bearer " +
                      reader.encode() + b"\r\nContent-Length: %d\r\n\r\n" % len(body))
            s.sendall(body)
        except (BrokenPipeError, ConnectionResetError):
            pass
        try:
            answer = s.recv(65536)
        except OSError:
            pass
        s.close()
        seen[status_of(answer)] += 1
    out.put(("40 MB XML POST /wfs", seen))


def bombs(port, until, bomb, out):
    post_loop("16 x gzip bomb, no token", port, until, "/api/v1/sessions", "application/json",
              bomb, 1.0, encoding="gzip", timeout=30, out=out)  # sixteen bombs a second


def overlapping_zip(entries=1000, inflated=200 * MB):
    """A zip whose every central-directory entry points at the same local file: one deflate
    stream of `inflated` zeros."""
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    data = b"".join(c.compress(b"\0" * MB) for _ in range(inflated // MB)) + c.flush()
    crc = 0
    block = b"\0" * MB
    for _ in range(inflated // MB):
        crc = zlib.crc32(block, crc)
    name = b"Accelerometer.csv"
    local = struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, 8, 0, 0, crc, len(data), inflated,
                        len(name), 0) + name
    central = b""
    for i in range(entries):
        n = name if i == 0 else b"Accelerometer%d.csv" % i
        central += struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, 8, 0, 0, crc, len(data),
                               inflated, len(n), 0, 0, 0, 0, 0, 0) + n
    offset = len(local) + len(data)
    end = struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, entries, entries, len(central), offset, 0)
    return local + data + central + end


def zips(port, until, device, archive, out):
    post_loop(f"2 x overlapping-entry zip ({len(archive) // 1024} kB, 1,000 entries)", port, until,
              "/api/v1/sessions", "application/zip", archive, 1.0, token=device, timeout=900, out=out)


def rss_kb(pid, field="VmRSS"):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return 0


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(here, "..", "..", "build", "release", "traverse"))
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("--walks", type=int, default=10, help="one-hour walks in the store (~6,000 steps each)")
    a = ap.parse_args()
    harness.BIN = os.path.realpath(a.bin)
    tmp = tempfile.mkdtemp(prefix="traverse-attack-bench-")
    store = os.path.join(tmp, "data")
    tok = {role: harness.run("token", "create", "--data", store, "--name", role, "--role", role).stdout.split()[-1]
           for role in ("device", "reader")}
    server = harness.Server(store).start()
    procs = []
    try:
        # The store: `walks` one-hour walks at Lausanne.
        ids = []
        for seed in range(1, a.walks + 1):
            path = os.path.join(tmp, f"hour{seed}.json")
            harness.run("simulate", "hour", "-o", path, "--seed", str(seed))
            with open(path, "rb") as f:
                r = server.request("POST", "/api/v1/sessions", f.read(), {"Content-Type": "application/json"},
                                   token=tok["device"], timeout=300)
            assert r.status == 201, r
            ids.append(r.json()["id"])
        steps = sum(server.wait_done(i, tok["reader"], timeout=900)["steps"] for i in ids)
        normal = []
        for seed in range(100, 140):
            path = os.path.join(tmp, f"straight{seed}.json")
            harness.run("simulate", "straight", "-o", path, "--seed", str(seed))
            with open(path, "rb") as f:
                normal.append(f.read())
        bomb = gzip.compress(b"\0" * (255 * MB), 9)
        archive = overlapping_zip()
        print(f"store: {steps} steps in {len(ids)} walks; gzip bomb {len(bomb) // 1024} kB; "
              f"attacks for {a.seconds:.0f} s on 127.0.0.1:{server.port}", flush=True)
        pid, port = server.proc.pid, server.port
        base_rss = rss_kb(pid)
        out = mp.Queue()
        until = time.time() + a.seconds
        jobs = ([(announce, (port, until, "/healthz" if i % 2 else "/api/v1/sessions", out)) for i in range(16)] +
                [(methods, (port, until, out)) for _ in range(4)] +
                [(filters, (port, until, tok["reader"], 900, out)) for _ in range(4)] +
                # and the costliest filter admitted (16 spatial operators), four at a time
                [(filters, (port, until, tok["reader"], 16, out)) for _ in range(4)] +
                [(big_xml, (port, until, tok["reader"], out))] +
                [(bombs, (port, until, bomb, out)) for _ in range(16)] +
                [(zips, (port, until, tok["device"], archive, out)) for _ in range(2)])
        for fn, args in jobs:
            p = mp.Process(target=fn, args=args, daemon=True)
            p.start()
            procs.append(p)

        peak = [base_rss]
        stop = threading.Event()

        def sample():
            while not stop.is_set():
                peak[0] = max(peak[0], rss_kb(pid))
                time.sleep(0.1)
        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()

        health, uploads, reads = [], collections.Counter(), collections.Counter()
        wfs = ("/wfs?SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=steps&COUNT=100"
               "&OUTPUTFORMAT=application/json")

        def normal_load():
            k = 0
            while time.time() < until:
                try:
                    r = server.request("POST", "/api/v1/sessions", normal[k % len(normal)],
                                       {"Content-Type": "application/json"}, token=tok["device"], timeout=30)
                    uploads[str(r.status)] += 1
                except OSError as e:
                    uploads[type(e).__name__] += 1
                k += 1
                try:
                    r = server.request("GET", wfs, token=tok["reader"], timeout=30)
                    ok = r.status == 200 and r.body.count(b'"Feature"') == 100
                    reads["200" if ok else str(r.status)] += 1
                except OSError as e:
                    reads[type(e).__name__] += 1
                time.sleep(1.0)
        loader = threading.Thread(target=normal_load, daemon=True)
        loader.start()
        next_t = time.time()
        while time.time() < until:
            next_t += 1.0
            t0 = time.time()
            try:
                conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
                conn.request("GET", "/healthz")
                ok = conn.getresponse().status == 200
                conn.close()
            except OSError:
                ok = False
            health.append((time.time() - t0) * 1000 if ok else float("inf"))
            time.sleep(max(0.0, next_t - time.time()))
        loader.join(60)
        results = []
        for _ in procs:
            try:
                results.append(out.get(timeout=180))
            except Exception:
                break
        stop.set()
        sampler.join()
        peak_mb = max(peak[0], rss_kb(pid, "VmHWM")) / 1024
        alive = server.proc.poll() is None

        grouped = collections.OrderedDict()
        for name, seen in results:
            grouped.setdefault(name.replace("/api/v1/sessions", "(upload, no token)"), collections.Counter()).update(seen)
        print("attack                                              requests  answers")
        for name, seen in grouped.items():
            total = sum(seen.values())
            rate = f" ({total / a.seconds:.0f}/s) [target: >= 2000/s]" if "methods" in name else ""
            print(f"  {name:<50} {total:>7}{rate}  {dict(seen.most_common())}")
        finite = sorted(h for h in health if h != float("inf"))
        worst = max(health) if health else float("inf")
        print(f"/healthz: {len(health)} asked, {len(finite)} answered; median {finite[len(finite) // 2]:.1f} ms, "
              f"worst {worst:.1f} ms  [target: every one within 100 ms]")
        print(f"normal uploads: {dict(uploads)}; normal WFS pages: {dict(reads)}  [target: all succeed]")
        print(f"peak RSS {peak_mb:.0f} MB (at start {base_rss / 1024:.0f} MB)  [target: < 1024 MB]; "
              f"server {'alive' if alive else 'DEAD'}")
        good_uploads = sum(n for k, n in uploads.items() if k in ("200", "201"))
        method_rate = sum(sum(v.values()) for k, v in grouped.items() if "methods" in k) / a.seconds
        passed = (alive and worst <= 100 and method_rate >= 2000 and peak_mb < 1024 and good_uploads == sum(uploads.values()) > 0
                  and reads.get("200", 0) == sum(reads.values()) > 0)
        print("PASS" if passed else "FAIL")
        return 0 if passed else 1
    finally:
        for p in procs:
            if p.is_alive():
                p.terminate()
        server.stop()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
