"""Damaged and extreme sessions through `traverse reconstruct`: each is refused with exit status 2
and one line saying what and where, or reconstructed into GeoJSON a parser reads, with finite
coordinates. Never exit 1, a signal or a sanitizer report. The fixed cases are the ones
mutation fuzzing found; the seeded ones are a deterministic sample of the same mutations."""
import io
import json
import math
import os
import random
import re
import shutil
import tempfile
import unittest
import zipfile

from harness import run

EXTREMES = [b"nan", b"1e309", b"-1e309", b"1e300", b"-1e300", b"0", b"-0", b"1e-320", b"", b"null",
            b'"x"', b"[]", b"9223372036854775807", b"-9223372036854775808", b"18446744073709551616",
            b"1.5.3", b"1e", b"-", b"4294967296", b"2147483648", b"\x00", b"1\x007"]
NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def mutate(data, rng):
    b = bytearray(data)
    k = rng.randrange(6)
    if k == 0:  # numbers become extremes
        spans = [m.span() for m in NUMBER.finditer(data)]
        for s, e in sorted(rng.sample(spans, min(len(spans), rng.randint(1, 4))), reverse=True):
            b[s:e] = rng.choice(EXTREMES)
    elif k == 1:  # cut short
        del b[rng.randrange(len(b)):]
    elif k == 2:  # bytes changed
        for _ in range(rng.randint(1, 6)):
            b[rng.randrange(len(b))] = rng.randrange(256)
    elif k == 3:  # a stretch removed
        i = rng.randrange(len(b))
        del b[i:i + rng.randint(1, 3000)]
    elif k == 4:  # a stretch repeated (times go back)
        i = rng.randrange(len(b))
        b[i:i] = b[i:i + rng.randint(1, 3000)]
    else:  # lines swapped or dropped
        lines = bytes(b).split(b"\n")
        for _ in range(rng.randint(1, 3)):
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            if rng.random() < 0.5:
                lines[i], lines[j] = lines[j], lines[i]
            elif len(lines) > 1:
                del lines[i]
        b = bytearray(b"\n".join(lines))
    return bytes(b)


def mutate_zip(data, rng):
    z = zipfile.ZipFile(io.BytesIO(data))
    files = {n: z.read(n) for n in z.namelist()}
    name = rng.choice(sorted(files))
    if rng.random() < 0.15:
        del files[name]
    else:
        files[name] = mutate(files[name], rng)
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as w:
        for n, d in files.items():
            w.writestr(n, d)
    return out.getvalue()


class Mutations(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="mutations")
        cls.seeds = {}
        for scenario, form, ext in (("floors", "native", "json"), ("stairs-down", "sensorlogger-json", "json"),
                                    ("stairs-down", "sensorlogger-zip", "zip")):
            path = os.path.join(cls.tmp, f"{scenario}.{form}.{ext}")
            run("simulate", scenario, "-o", path, "--as", form)
            with open(path, "rb") as f:
                cls.seeds[form] = f.read()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def reconstruct(self, data, ext, *args):
        path = os.path.join(self.tmp, "input." + ext)
        with open(path, "wb") as f:
            f.write(data)
        p = run("reconstruct", path, "-q", *args, check=False)
        return p, path

    def assert_refused_or_written(self, data, ext, what, *args):
        p, path = self.reconstruct(data, ext, *args)
        self.assertNotIn("runtime error", p.stderr, what)
        self.assertNotIn("Sanitizer", p.stderr, what)
        self.assertIn(p.returncode, (0, 2), f"{what}: exit {p.returncode}: {p.stderr[-800:]}")
        if p.returncode == 2:
            lines = p.stderr.strip().splitlines()
            self.assertEqual(len(lines), 1, f"{what}: {p.stderr[-800:]}")
            self.assertTrue(lines[0].startswith("traverse reconstruct: "), f"{what}: {lines[0]}")
            return p
        doc = json.loads(p.stdout)  # a document a parser reads
        for f in doc["features"]:
            c = f["geometry"]["coordinates"]
            for pos in c if f["geometry"]["type"] == "LineString" else [c]:
                self.assertTrue(all(math.isfinite(v) for v in pos), f"{what}: {pos}")
        return p

    def native(self, change):
        doc = json.loads(self.seeds["native"])
        change(doc)
        return json.dumps(doc).encode()

    def test_what_fuzzing_found(self):
        def leg(d):
            d["subject"]["leg_length_m"] = 1.45  # accepted, then the step model refused it

        def alt(d):
            d["control_points"][0]["alt"] = 1e9  # reached the magnetic model's height domain

        def far(d):  # dates past the year 9999
            for s in d["streams"].values():
                s["t"] = [t + 1e12 for t in s["t"]]

        for change, says in ((leg, "subject.leg_length_m: expected a leg length in metres between 0.25 and 1.4"),
                             (alt, "control_points[0].alt = 1e+09: expected a height in metres"),
                             (far, "t0 + t is after the year 9999")):
            p = self.assert_refused_or_written(self.native(change), "json", change.__name__)
            self.assertEqual(p.returncode, 2, change.__name__)
            self.assertIn(says, p.stderr)

        # A NUL inside a number: shown escaped, not cutting the message off at a valid-looking number.
        data = re.sub(rb'("y":\s*\[)(-?[0-9.]+)', lambda m: m.group(1) + m.group(2) + b"\x007", self.seeds["native"], 1)
        p = self.assert_refused_or_written(data, "json", "NUL")
        self.assertIn("\\x00", p.stderr)

        # A Sensor Logger time of -2^63 overflowed the difference to the first time.
        data = re.sub(rb'"time":"\d+"', b'"time":"-9223372036854775808"', self.seeds["sensorlogger-json"], 1)
        p = self.assert_refused_or_written(data, "json", "time -2^63")
        self.assertEqual(p.returncode, 2)
        self.assertIn("expected an integer time in nanoseconds since 1970", p.stderr)

        # A clock reset to 1970: reconstructed, without a declination extrapolated 45 years.
        def reset(d):
            d["t0"] = "1970-01-01T00:00:00Z"
        path = os.path.join(self.tmp, "reset.json")
        with open(path, "wb") as f:
            f.write(self.native(reset))
        p = run("reconstruct", path)
        self.assertIn("outside the years the World Magnetic Model answers for", p.stderr)

    def test_seeded_mutations(self):
        rng = random.Random(20261223)
        outcomes = {}
        for i in range(36):
            form = ("native", "sensorlogger-json", "sensorlogger-zip")[i % 3]
            seed = self.seeds[form]
            data = mutate_zip(seed, rng) if form == "sensorlogger-zip" else mutate(seed, rng)
            mode = ("post", "realtime")[i % 2]
            p = self.assert_refused_or_written(data, "zip" if form == "sensorlogger-zip" else "json",
                                               f"mutation {i} of {form}", "--mode", mode)
            outcomes[p.returncode] = outcomes.get(p.returncode, 0) + 1
        # The sample holds both outcomes: damage that is refused, and damage that is survived.
        self.assertGreater(outcomes.get(0, 0), 3, outcomes)
        self.assertGreater(outcomes.get(2, 0), 3, outcomes)


if __name__ == "__main__":
    unittest.main()
