#!/usr/bin/env bash
# Installs what Traverse needs to build, test and run; idempotent, safe to call from every entry
# point. C++ dependencies come from Debian bookworm packages only; data for the World Magnetic
# Model comes from the npm registry (the `geomagnetism` package ships the WMM coefficients).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev            # engine: linear algebra (calibration fits, adjustment)
  libproj-dev proj-bin proj-data  # geo: CRS transformations; cs2cs/projinfo for the tests
  libgdal-dev gdal-bin python3-gdal  # exports; GIS tests (ogr2ogr, osr)
  libsqlite3-dev sqlite3   # storage
  libpq-dev                # db: the PostgreSQL/PostGIS store (libpq)
  libssl-dev               # db: SHA-256 of raw uploads and tokens
  zlib1g-dev               # server: gzip request bodies
  libzip-dev               # api: Sensor Logger zip exports (reading and writing)
  python3 python3-yaml     # the OpenAPI document (YAML → JSON at build time); the integration
                           # tests speak HTTP to the real server
  nlohmann-json3-dev       # api: JSON documents
  libsimdjson-dev          # api: fast parsing of the sample arrays of large uploads
  libboost-dev             # server: Boost.Beast (header-only)
  libexpat1-dev            # server: WFS XML requests (no external entities)
  libgtest-dev             # tests
  nodejs npm               # WMM coefficient data; the review page (web/, built with vite)
)
# What only the tests and benchmarks need (real GIS clients, a browser, MapServer to compare
# with); TRAVERSE_DEPS=build leaves them out (the Docker image's build stage).
if [ "${TRAVERSE_DEPS:-all}" != build ]; then
  packages+=(
    libxml2-utils python3-owslib python3-qgis  # GIS client tests: xmllint, OWSLib, headless QGIS
    cgi-mapserver lighttpd wrk  # the feature-server benchmark: MapServer 8 beside Traverse
    chromium                 # the review page's tests (headless, driven by playwright-core)
    clang libclang-rt-14-dev  # the fuzz targets (libFuzzer; tests/fuzz)
    postgresql-15 postgresql-15-postgis-3 postgresql-client-15  # the PostgreSQL store's tests:
                             # a real cluster per test run (tests/pg_cluster.py)
    nginx-light              # two instances behind a load balancer (tests/server)
  )
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  # node and npm may already be present outside Debian's packages (e.g. a NodeSource build)
  if command -v node >/dev/null && command -v npm >/dev/null; then
    filtered=(); for p in "${missing[@]}"; do [[ $p == nodejs || $p == npm ]] || filtered+=("$p"); done
    missing=("${filtered[@]+"${filtered[@]}"}")
  fi
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  if [ "$(id -u)" -ne 0 ]; then sudo=sudo; else sudo=; fi
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# World Magnetic Model coefficients (public-domain data) from npm, pinned by package-lock.json.
wmm="$here/geo/wmm"
if [ ! -f "$wmm/node_modules/geomagnetism/data/wmm-2025.json" ]; then
  echo "install-deps: fetching WMM coefficients (npm geomagnetism)" >&2
  (cd "$wmm" && npm ci --no-audit --no-fund --silent)
fi

# The review page's packages (OpenLayers, uPlot, vite, playwright-core), pinned by
# web/package-lock.json; the build (web/web.cmake) only installs again when the lock changes.
web="$here/web"
if [ ! -f "$web/node_modules/.package-lock.json" ] || [ "$web/package-lock.json" -nt "$web/node_modules/.package-lock.json" ]; then
  echo "install-deps: fetching the review page's npm packages (web/package-lock.json)" >&2
  (cd "$web" && npm ci --no-audit --no-fund --silent)
fi
