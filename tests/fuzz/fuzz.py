#!/usr/bin/python3
"""Seeds and runs the fuzz targets (tests/fuzz/README.md).

The seeds are made here, small, from `traverse simulate` (the sessions cut to their first
seconds, coarsened, in every upload format, and as fuzz_engine records), plus the hand-written
query strings, XML bodies and walls files of tests/fuzz/seeds and the inputs that found bugs
(seeds/engine: each, minimised, once made the live feed differ from reconstruct()). Each target then runs for a number
of inputs (--runs: the same inputs on every run of the same build, as CI wants) or seconds.
Exit status 1 names the targets that found something and where their findings are.
"""
import argparse
import io
import json
import os
import shutil
import struct
import subprocess
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))

# Inputs per target for --runs (scaled by --scale): each takes roughly 10–20 s on one core.
RUNS = {
    "fuzz_upload": 20000,
    "fuzz_engine": 150,
    "fuzz_push": 15000,
    "fuzz_zip": 100000,
    "fuzz_walls": 200000,
    "fuzz_wfs": 200000,
    "fuzz_oapif": 300000,
}
MAX_LEN = {"fuzz_upload": 100000, "fuzz_engine": 60000, "fuzz_push": 40000, "fuzz_zip": 60000}


def simulate(traverse, scenario, path, *extra):
    subprocess.run([traverse, "simulate", scenario, "-o", path, *extra], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


# The part of each simulated walk kept in the seeds (s): walking, after the standing start.
WINDOW = (12.0, 30.0)


def cut_native(session, every=2):
    """The session's WINDOW, every `every`th sample, values to 3 decimals."""
    lo, hi = WINDOW
    out = json.loads(json.dumps(session))
    for stream in out["streams"].values():
        keep = [i for i, t in enumerate(stream["t"]) if lo <= t <= hi and i % every == 0]
        for field in stream:
            stream[field] = [None if stream[field][i] is None else round(stream[field][i], 3)
                             for i in keep]
    cps = out.get("control_points", [])
    out["control_points"] = [c for c in cps if lo <= c.get("t", 0) <= hi] or cps[:1]
    return out


def engine_records(session):
    """fuzz_engine's 8-byte records (scaled int16 values) of the WINDOW, merged by time."""
    lo, hi = WINDOW
    scale = {"accelerometer": (0, 1000), "gyroscope": (1, 5000), "magnetometer": (2, 300)}
    events = []
    for name, (kind, k) in scale.items():
        s = session["streams"].get(name)
        for i, t in enumerate(s["t"] if s else []):
            if lo <= t <= hi:
                events.append((t - lo, kind, [s["x"][i] * k, s["y"][i] * k, s["z"][i] * k]))
    b = session["streams"].get("barometer")
    for i, t in enumerate(b["t"] if b else []):
        if lo <= t <= hi:
            events.append((t - lo, 3, [(b["pressure_hpa"][i] - 1013.25) * 100, 0, 0]))
    events.sort(key=lambda e: e[0])
    out, clock = bytearray(), 0.0
    for t, kind, values in events:
        step_ms = max(0, min(254, round((t - clock) * 1000)))
        clock += step_ms / 1000
        clipped = [max(-32768, min(32767, round(v))) for v in values]
        out += struct.pack("<BB3h", kind, step_ms, *clipped)
    return bytes(out)


def getsensordata(session):
    """The session as a GetSensorData log: header, sensor records, one landmark, two fixes."""
    lines = ["% LogFile created by the 'GetSensorData' App for Android.",
             "% LogFile version: 2.1", "%", "% Phone used for this logfile:",
             "% Manufacturer:  simulated", "% Model:  traverse", "%"]
    tags = {"accelerometer": "ACCE", "gyroscope": "GYRO", "magnetometer": "MAGN"}
    records = []
    for name, tag in tags.items():
        s = session["streams"].get(name)
        for i, t in enumerate(s["t"] if s else []):
            if WINDOW[0] <= t <= WINDOW[1] and i % 2 == 0:
                records.append((t, f"{tag};{t:.3f};{t + 1000:.3f};{s['x'][i]:.4f};"
                                   f"{s['y'][i]:.4f};{s['z'][i]:.4f};3"))
    b = session["streams"].get("barometer")
    for i, t in enumerate(b["t"] if b else []):
        if WINDOW[0] <= t <= WINDOW[1]:
            records.append((t, f"PRES;{t:.3f};{t + 1000:.3f};{b['pressure_hpa'][i]:.4f};3"))
    t = WINDOW[0] + 1
    fix = f"GNSS;{t:.3f};{1780304400 + t:.1f};46.51912;6.56684;400.1;0.0;5.0;0.0;12;8"
    records += [(WINDOW[0], f"POSI;{WINDOW[0]:.3f};1;46.5191;6.5668;0;0"), (t, fix), (t, fix)]
    records.sort(key=lambda r: r[0])
    return "\n".join(lines + [r for _, r in records]) + "\n"


def cut_zip(data, lines):
    """The export with each CSV cut to its first `lines` lines, deflated and stored."""
    src = zipfile.ZipFile(io.BytesIO(data))
    out = {}
    for method, name in ((zipfile.ZIP_DEFLATED, "deflated"), (zipfile.ZIP_STORED, "stored")):
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", method) as z:
            for n in src.namelist():
                z.writestr(n, "\n".join(src.read(n).decode().splitlines()[:lines]) + "\n")
        out[name] = buf.getvalue()
    return out


def make_seeds(traverse, corpus, scratch):
    dirs = {t: os.path.join(corpus, t.removeprefix("fuzz_")) for t in RUNS}
    for d in dirs.values():
        os.makedirs(d, exist_ok=True)

    def put(target, name, data):
        mode = "wb" if isinstance(data, bytes) else "w"
        with open(os.path.join(dirs[target], name), mode) as f:
            f.write(data)

    for scenario in ("stairs-down", "floors", "motion-patterns", "loop"):
        path = os.path.join(scratch, scenario + ".json")
        simulate(traverse, scenario, path)
        with open(path) as f:
            session = json.load(f)
        put("fuzz_upload", scenario + ".json",
            json.dumps(cut_native(session), separators=(",", ":")))
        put("fuzz_engine", scenario + ".bin", engine_records(session))
        if scenario == "stairs-down":
            put("fuzz_upload", "gsd.txt", getsensordata(session))

    zip_path = os.path.join(scratch, "walk.zip")
    simulate(traverse, "straight", zip_path, "--as", "sensorlogger-zip")
    with open(zip_path, "rb") as f:
        for name, data in cut_zip(f.read(), 80).items():
            put("fuzz_upload", name + ".zip", data)
            put("fuzz_zip", name + ".zip", data)

    json_path = os.path.join(scratch, "walk.sl.json")
    simulate(traverse, "straight", json_path, "--as", "sensorlogger-json")
    with open(json_path) as f:
        put("fuzz_upload", "sensorlogger.json", json.dumps(json.load(f)[:400]))

    push_path = os.path.join(scratch, "walk.push")
    simulate(traverse, "straight", push_path, "--as", "sensorlogger-push")
    with open(push_path) as f:
        messages = [json.loads(line) for line in f.read().splitlines()[:3]]
    for m in messages:
        m["payload"] = m["payload"][:60]
    bodies = [json.dumps(m) for m in messages]
    put("fuzz_push", "three", "\x1e".join(bodies))
    put("fuzz_push", "one", bodies[0])

    for kind in ("wfs", "oapif", "walls", "engine"):
        src = os.path.join(HERE, "seeds", kind)
        for name in sorted(os.listdir(src)):
            shutil.copy(os.path.join(src, name), dirs["fuzz_" + kind])
    return dirs


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--traverse", required=True, help="the traverse binary (for the seeds)")
    ap.add_argument("--fuzzers", required=True, help="folder of the fuzz_* programs")
    ap.add_argument("--work", required=True,
                    help="scratch folder: corpus/ (grows as the fuzzers learn), findings/")
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--runs", action="store_true",
                       help="a fixed number of inputs per target (default; reproducible)")
    group.add_argument("--seconds", type=int, help="run each target this long instead")
    ap.add_argument("--scale", type=float, default=1.0, help="multiplies the --runs counts")
    ap.add_argument("--only", nargs="*", default=None, help="these targets only (fuzz_upload …)")
    args = ap.parse_args()

    scratch = os.path.join(args.work, "scratch")
    findings = os.path.join(args.work, "findings")
    os.makedirs(scratch, exist_ok=True)
    os.makedirs(findings, exist_ok=True)
    corpus = os.path.join(args.work, "corpus")
    if not args.seconds:  # the same inputs every time: start from the seeds alone
        shutil.rmtree(corpus, ignore_errors=True)
    dirs = make_seeds(args.traverse, corpus, scratch)

    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
    failed = []
    for target, runs in RUNS.items():
        if args.only is not None and target not in args.only:
            continue
        cmd = [os.path.join(args.fuzzers, target), dirs[target], "-seed=1", "-timeout=30",
               "-rss_limit_mb=4096", f"-max_len={MAX_LEN.get(target, 8192)}",
               f"-artifact_prefix={findings}/{target}-", "-print_final_stats=1"]
        if args.seconds:
            cmd.append(f"-max_total_time={args.seconds}")
        else:
            cmd.append(f"-runs={max(1, int(runs * args.scale))}")
        log_path = os.path.join(args.work, target + ".log")
        with open(log_path, "w") as log:
            rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env).returncode
        with open(log_path, errors="replace") as f:
            text = f.read()
        done = [line for line in text.splitlines() if line.startswith("Done ")]
        print(f"{target}: {done[-1] if done else 'no summary'} (exit {rc}, log {log_path})")
        if rc != 0:
            failed.append(target)
            for line in text.splitlines():
                if "ERROR" in line or "SUMMARY" in line or "Test unit written" in line:
                    print("  " + line)
    if failed:
        print("findings in: " + ", ".join(failed) + f" (inputs in {findings})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
