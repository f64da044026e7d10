#!/usr/bin/env python3
"""A real PostgreSQL 15 with PostGIS 3 for the tests: initdb in a directory, started on a free
port, stopped and removed at the end. No mock database.

  pg_cluster.py start DIR   start a cluster in DIR (DIR/uri then holds its admin URI)
  pg_cluster.py stop DIR    stop it and remove DIR

ctest starts one per build (the fixture `postgres`, tests/CMakeLists.txt); the tests read its
URI from TRAVERSE_TEST_PG. As root the cluster runs as the `postgres` user: initdb refuses
root. A template database with PostGIS makes each test's fresh database quick to create.
"""
import os
import shutil
import socket
import subprocess
import sys
import time

BIN = "/usr/lib/postgresql/15/bin"
TEMPLATE = "traverse_template"


def unavailable():
    """Why no cluster can be started here, or None."""
    if not os.path.exists(os.path.join(BIN, "initdb")):
        return "PostgreSQL 15 is not installed (Debian: postgresql-15; scripts/install-deps.sh)"
    if not os.path.exists("/usr/share/postgresql/15/extension/postgis.control"):
        return "PostGIS 3 is not installed (Debian: postgresql-15-postgis-3)"
    return None


def _as_owner(cmd):
    if os.geteuid() == 0:
        return ["runuser", "-u", "postgres", "--"] + cmd
    return cmd


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _psql(uri, sql):
    subprocess.run(["psql", "-X", "-q", "-v", "ON_ERROR_STOP=1", uri, "-c", sql], check=True,
                   stdout=subprocess.DEVNULL)


def start(directory, fast=True):
    """Starts a cluster in `directory`; returns its admin URI (also written to DIR/uri)."""
    why = unavailable()
    if why:
        raise RuntimeError(why)
    os.makedirs(directory, exist_ok=True)
    data = os.path.join(directory, "data")
    if os.geteuid() == 0:
        shutil.chown(directory, "postgres", "postgres")
    subprocess.run(_as_owner([os.path.join(BIN, "initdb"), "-D", data, "-A", "trust", "-U",
                              "postgres", "-E", "UTF8", "--locale=C.UTF-8", "--no-sync"]),
                   check=True, stdout=subprocess.DEVNULL)
    options = ["-c listen_addresses=127.0.0.1", f"-k {directory}", "-c max_connections=300"]
    if fast:  # a test cluster: a crash of the machine loses nothing of value
        options += ["-c fsync=off", "-c synchronous_commit=off", "-c full_page_writes=off"]
    for attempt in range(5):
        port = _free_port()
        result = subprocess.run(
            _as_owner([os.path.join(BIN, "pg_ctl"), "-D", data, "-l",
                       os.path.join(directory, "log"), "-w", "-t", "60", "-o",
                       " ".join(options + [f"-p {port}"]), "start"]),
            stdout=subprocess.DEVNULL)
        if result.returncode == 0:
            break
        time.sleep(0.2)  # the port was taken meanwhile: another one
    else:
        raise RuntimeError("could not start PostgreSQL; see " + os.path.join(directory, "log"))
    uri = f"postgresql://postgres@127.0.0.1:{port}/postgres"
    _psql(uri, f"CREATE DATABASE {TEMPLATE}")
    _psql(f"postgresql://postgres@127.0.0.1:{port}/{TEMPLATE}", "CREATE EXTENSION postgis")
    with open(os.path.join(directory, "uri"), "w") as f:
        f.write(uri + "\n")
    return uri


def create_database(admin_uri, name):
    """A fresh database `name` with PostGIS; returns its URI."""
    _psql(admin_uri, f"CREATE DATABASE {name} TEMPLATE {TEMPLATE}")
    return admin_uri.rsplit("/", 1)[0] + "/" + name


def stop(directory):
    data = os.path.join(directory, "data")
    if os.path.isdir(data):
        subprocess.run(_as_owner([os.path.join(BIN, "pg_ctl"), "-D", data, "-m", "immediate",
                                  "-w", "stop"]), stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
    shutil.rmtree(directory, ignore_errors=True)


def main(argv):
    if len(argv) != 3 or argv[1] not in ("start", "stop"):
        print(__doc__, file=sys.stderr)
        return 2
    if argv[1] == "start":
        why = unavailable()
        if why:
            print("pg_cluster: " + why + "; the PostgreSQL tests will skip", file=sys.stderr)
            return 0
        stop(argv[2])  # what an interrupted run left
        print(start(argv[2]))
    else:
        stop(argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
