# PostgreSQL 15 with PostGIS 3 from Debian bookworm, for several `traverse serve --store` instances
# to share (docker/compose.yaml, service postgis). Build from the repository root:
#   docker build -f docker/postgis.Dockerfile -t traverse-postgis .
FROM debian:bookworm-slim
# Debian's package would make a cluster inside the image; the start script makes it in the
# volume instead, on the first start.
RUN apt-get update \
 && apt-get install -y --no-install-recommends postgresql-common \
 && sed -ri 's/#?\s*(create_main_cluster)\s*=.*/\1 = false/' /etc/postgresql-common/createcluster.conf \
 && apt-get install -y --no-install-recommends postgresql-15 postgresql-15-postgis-3 \
 && rm -rf /var/lib/apt/lists/*
COPY docker/postgis-start.sh /usr/local/bin/postgis-start
ENV PGDATA=/var/lib/postgresql/data
VOLUME /var/lib/postgresql/data
EXPOSE 5432
# PostgreSQL's fast shutdown: connections are closed, what was committed is on disk.
STOPSIGNAL SIGINT
HEALTHCHECK --interval=10s --timeout=5s --start-period=30s --retries=5 \
  CMD ["/usr/lib/postgresql/15/bin/pg_isready", "-h", "127.0.0.1", "-d", "traverse", "-U", "traverse"]
ENTRYPOINT ["/usr/local/bin/postgis-start"]
