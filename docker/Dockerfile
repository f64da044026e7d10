# Traverse server image. Build from the repository root:
#   docker build -f docker/Dockerfile -t traverse .
# (or `docker compose -f docker/compose.yaml build`).

# --- build: the toolchain and -dev packages scripts/install-deps.sh installs ---
FROM debian:bookworm-slim AS build
WORKDIR /src
COPY . .
RUN TRAVERSE_DEPS=build scripts/install-deps.sh \
 && cmake --preset release \
 && cmake --build --preset release --target traverse \
 && strip build/release/traverse

# --- runtime: the shared libraries the binary links (PROJ, simdjson, SQLite, OpenSSL's libcrypto,
# zlib for gzip bodies, libzip for zip uploads and exports, GDAL for the exports, expat for WFS
# requests, libpq for --store postgresql://…) and the review page; proj-data comes with
# libproj25 ---
FROM debian:bookworm-slim
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libproj25 libsimdjson14 libsqlite3-0 libssl3 zlib1g libzip4 libgdal32 libexpat1 libpq5 \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin traverse \
 && mkdir -p /data && chown traverse:traverse /data
COPY --from=build /src/build/release/traverse /usr/local/bin/traverse
COPY --from=build /src/build/release/web-dist /usr/local/share/traverse/web
ENV TRAVERSE_WEB_DIR=/usr/local/share/traverse/web
USER traverse
VOLUME /data
EXPOSE 8080
# No curl in slim: bash's /dev/tcp sends one HTTP/1.0 request (the server closes after it).
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\nHost: localhost\\r\\n\\r\\n' >&3 && grep -q '\"status\":\"ok\"' <&3"]
ENTRYPOINT ["traverse", "serve", "--data", "/data", "--listen", "0.0.0.0:8080"]
