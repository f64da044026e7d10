#!/bin/sh
# The postgis service's start (docker/postgis.Dockerfile). An empty data directory becomes a
# cluster with the login role and database `traverse`, PostGIS created in it by the superuser
# (so that traverse needs no superuser right), then PostgreSQL runs in the foreground as the
# user postgres. TRAVERSE_DB_PASSWORD is the role's password; it is read from the environment,
# never passed on a command line.
set -eu
BIN=/usr/lib/postgresql/15/bin
PGDATA=${PGDATA:-/var/lib/postgresql/data}
export PGDATA

if [ -z "${TRAVERSE_DB_PASSWORD:-}" ]; then
  echo "postgis: TRAVERSE_DB_PASSWORD is not set: set it (in docker/.env, or the shell that runs" \
       "docker compose) to the password the traverse instances connect with" >&2
  exit 2
fi
install -d -o postgres -g postgres -m 2775 /var/run/postgresql

if [ ! -s "$PGDATA/PG_VERSION" ]; then
  install -d -o postgres -g postgres -m 700 "$PGDATA"
  runuser -u postgres -- "$BIN/initdb" -D "$PGDATA" -U postgres -E UTF8 --locale=C.UTF-8 \
    --auth-local=peer --auth-host=scram-sha-256 >/dev/null
  # Other containers reach it over the compose network, with the password; nobody without one.
  echo "listen_addresses = '*'" >>"$PGDATA/postgresql.conf"
  echo "host traverse traverse all scram-sha-256" >>"$PGDATA/pg_hba.conf"
  # Set up over the local socket only, before anyone can connect over the network.
  runuser -u postgres -- "$BIN/pg_ctl" -D "$PGDATA" -o "-c listen_addresses=''" -w -s start
  runuser -u postgres -- psql -X -q -v ON_ERROR_STOP=1 -d postgres <<'SQL'
\getenv password TRAVERSE_DB_PASSWORD
CREATE ROLE traverse LOGIN PASSWORD :'password';
CREATE DATABASE traverse OWNER traverse;
\connect traverse
CREATE EXTENSION postgis;
SQL
  runuser -u postgres -- "$BIN/pg_ctl" -D "$PGDATA" -m fast -w -s stop
  echo "postgis: created the database traverse in $PGDATA" >&2
fi
# setpriv execs (no process in between): PostgreSQL gets docker's stop signal itself.
exec setpriv --reuid=postgres --regid=postgres --init-groups "$BIN/postgres" -D "$PGDATA"
