# edwardsd as a service (docker-compose 1.29 and `docker compose` v2). From the repository root:
#   docker-compose -f docker/compose.yaml up -d      # builds the image the first time
#   curl -s 127.0.0.1:8080/healthz
#   docker-compose -f docker/compose.yaml down       # SIGTERM: jobs checkpoint; the volume stays
# See docker/README.md (the base image, the token, the ports).
version: "3.8"

services:
  edwardsd:
    image: ${EDWARDS_IMAGE:-edwards:latest}
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        BASE: ${EDWARDS_BASE:-edwards-bookworm-base}
    # Published on the host's loopback only: the server has no TLS, and without a token anyone
    # who reaches the port can submit jobs.
    ports:
      - "127.0.0.1:${EDWARDS_GRPC_PORT:-50051}:50051"
      - "127.0.0.1:${EDWARDS_HTTP_PORT:-8080}:8080"
    volumes:
      - edwards-data:/data
    # SIGTERM makes running jobs checkpoint (one SQLite write each) and the server exit 0
    # after at most 2 s of RPC draining; 30 s leaves room for a slow disk.
    stop_grace_period: 30s
    restart: unless-stopped
    # Flags after the image's ENTRYPOINT (edwardsd --db /data/edwards.sqlite --grpc ... --http ...):
    # command: ["--workers", "2"]
    #
    # A token for submit and cancel: put it in docker/edwards-token (readable by uid 10001,
    # e.g. `chown 10001 docker/edwards-token && chmod 600 docker/edwards-token`), then
    # uncomment these three lines and the `secrets:` section at the end.
    # command: ["--token-file", "/run/secrets/edwards_token"]
    # secrets:
    #   - edwards_token

volumes:
  edwards-data:

# secrets:
#   edwards_token:
#     file: ./edwards-token
