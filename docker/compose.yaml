# Two deployments (docker/README.md):
#   one machine, the GeoPackage in a volume:
#     docker compose -f docker/compose.yaml up -d --build
#   PostGIS with two instances behind nginx (http://localhost:8081):
#     TRAVERSE_DB_PASSWORD=… docker compose -f docker/compose.yaml --profile postgis up -d --build loadbalancer
#   moving the first into the second:
#     docker compose -f docker/compose.yaml --profile postgis --profile migrate run --rm migrate
x-traverse-image: &traverse-image
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: traverse:latest
  restart: unless-stopped

# An instance on the shared database: the password comes from the environment (libpq reads
# PGPASSWORD), so that it is in no command line and no log.
x-traverse-instance: &traverse-instance
  <<: *traverse-image
  profiles: ["postgis"]
  command: ["--store", "postgresql://traverse@postgis:5432/traverse"]
  environment:
    PGPASSWORD: "${TRAVERSE_DB_PASSWORD:-}"
    # The address clients use: the load balancer's.
    TRAVERSE_PUBLIC_URL: "http://localhost:8081"
  depends_on:
    postgis:
      condition: service_healthy

services:
  # One machine: the store is /data/traverse.gpkg with the raw uploads beside it.
  traverse:
    <<: *traverse-image
    ports:
      - "8080:8080"
    volumes:
      - traverse-data:/data
    environment:
      # The URL clients reach the server at (used in Location headers and links).
      TRAVERSE_PUBLIC_URL: "http://localhost:8080"
      # TRAVERSE_PUBLIC_READ: "1"      # reads without a token
      # TRAVERSE_MAX_UPLOAD_MB: "256"

  # Several instances: PostgreSQL 15 with PostGIS 3 holds everything (uploads included).
  postgis:
    profiles: ["postgis"]
    build:
      context: ..
      dockerfile: docker/postgis.Dockerfile
    image: traverse-postgis:latest
    restart: unless-stopped
    environment:
      TRAVERSE_DB_PASSWORD: "${TRAVERSE_DB_PASSWORD:-}"
    volumes:
      - postgis-data:/var/lib/postgresql/data
    # No published port: only the instances (and `docker compose exec`) reach it. Publish
    # "5432:5432" to open the layers in QGIS or ogrinfo PG:… directly.

  traverse-1:
    <<: *traverse-instance
  traverse-2:
    <<: *traverse-instance

  loadbalancer:
    profiles: ["postgis"]
    build:
      context: ..
      dockerfile: docker/loadbalancer.Dockerfile
    image: traverse-loadbalancer:latest
    restart: unless-stopped
    ports:
      - "8081:8080"
    volumes:
      # The configuration the tests run (tests/server/test_instances.py).
      - ./nginx.conf:/etc/traverse/nginx.conf:ro
    environment:
      TRAVERSE_LISTEN: "8080"
      TRAVERSE_1: "traverse-1:8080"
      TRAVERSE_2: "traverse-2:8080"
    depends_on:
      traverse-1:
        condition: service_healthy
      traverse-2:
        condition: service_healthy

  # Moving the one-machine store into PostGIS, once (docker/README.md): copies the GeoPackage
  # volume into the empty database and checks the copy; refuses a database that holds a store.
  migrate:
    <<: *traverse-image
    profiles: ["migrate"]
    restart: "no"
    entrypoint: ["traverse", "migrate", "--from", "/data/traverse.gpkg",
                 "--to", "postgresql://traverse@postgis:5432/traverse"]
    volumes:
      - traverse-data:/data
    environment:
      PGPASSWORD: "${TRAVERSE_DB_PASSWORD:-}"
    depends_on:
      postgis:
        condition: service_healthy

volumes:
  traverse-data:
  postgis-data:
