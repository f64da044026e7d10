# nginx from Debian bookworm in front of the traverse instances (docker/compose.yaml, service
# loadbalancer). Its configuration is docker/nginx.conf, the file tests/server/test_instances.py
# runs nginx with; compose mounts it and names the instances in TRAVERSE_1 and TRAVERSE_2.
FROM debian:bookworm-slim
RUN apt-get update \
 && apt-get install -y --no-install-recommends nginx-light gettext-base \
 && rm -rf /var/lib/apt/lists/* \
 && install -d -o www-data -g www-data /run/traverse-lb
USER www-data
EXPOSE 8080
# The configuration with the instances' addresses filled in (nginx's own $variables left as
# they are), then nginx in the foreground with everything it writes under /run/traverse-lb.
CMD ["sh", "-c", "envsubst '$TRAVERSE_LISTEN $TRAVERSE_1 $TRAVERSE_2' < /etc/traverse/nginx.conf > /run/traverse-lb/nginx.conf && exec nginx -p /run/traverse-lb -c /run/traverse-lb/nginx.conf -e stderr"]
