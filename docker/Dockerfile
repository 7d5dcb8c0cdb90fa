# edwardsd and edwards in a Debian bookworm image (docker/README.md).
#
# Build from the repository root:
#   docker build -f docker/Dockerfile -t edwards .
# BASE is a plain Debian bookworm image. Without a registry it is made locally with debootstrap
# (docker/README.md, scripts/container-test); with one, --build-arg BASE=debian:bookworm works.
ARG BASE=edwards-bookworm-base

# ---- build: compilers and -dev packages, only the two programs ------------------------------
FROM ${BASE} AS build
ARG DEBIAN_FRONTEND=noninteractive
# scripts/setup's list without the test, fuzz, style and Python tools (and ccache, git).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      cmake g++ ninja-build pkg-config \
      libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto \
      libeigen3-dev libsqlite3-dev nlohmann-json3-dev libcpp-httplib-dev libcli11-dev libboost-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# Only what the two targets need, so edits to docs, tests or scenes keep the build cached.
COPY CMakeLists.txt ./
COPY cmake cmake
COPY engine engine
COPY storage storage
COPY client client
COPY proto proto
COPY server server
# There is no .git in the build context: the version suffix comes in as an argument
# (scripts/container-test passes `git describe --always --dirty --tags`).
ARG EDWARDS_GIT_DESCRIBE=unknown
# Same flags as the host's Release build (no -march=native, no -ffast-math), so results are
# identical to a host run of the same scene.
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DEDWARDS_BUILD_TESTS=OFF -DEDWARDS_BUILD_BENCH=OFF \
      -DEDWARDS_GIT_DESCRIBE="${EDWARDS_GIT_DESCRIBE}" \
 && cmake --build /build -j"$(nproc)" --target edwards edwardsd \
 && strip /build/bin/edwards /build/bin/edwardsd

# ---- runtime: the shared libraries of the two programs, nothing else ------------------------
FROM ${BASE} AS runtime
ARG DEBIAN_FRONTEND=noninteractive
# The packages of the libraries in `ldd` of both binaries (`dpkg -S`); libc6 and libgcc-s1 are
# in the base.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 libre2-9 libc-ares2 \
      libsqlite3-0 libcpp-httplib0.11 libssl3 libbrotli1 zlib1g libstdc++6 \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin \
 && groupadd --system --gid 10001 edwards \
 && useradd --system --uid 10001 --gid edwards --home-dir /data --no-create-home \
      --shell /usr/sbin/nologin edwards \
 && mkdir /data && chown edwards:edwards /data
COPY --from=build /build/bin/edwards /build/bin/edwardsd /usr/local/bin/
USER edwards
WORKDIR /data
# The database (and its -wal/-shm files). A new named volume takes /data's owner from here.
VOLUME /data
EXPOSE 50051 8080
# GET /healthz (200 only while gRPC health is SERVING) with bash's /dev/tcp: no curl needed.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.1\\r\\nHost: localhost\\r\\nConnection: close\\r\\n\\r\\n' >&3 && head -n 1 <&3 | grep -q ' 200 '"]
# edwardsd is PID 1: it blocks SIGTERM/SIGINT and takes them with sigwait (server/main.cpp), so
# `docker stop` reaches it (PID 1 gets no default signal actions). It checkpoints running jobs,
# which go back to QUEUED, and exits 0. Inside the container it listens on all interfaces;
# publish the ports on 127.0.0.1 on the host (docker/compose.yaml). Extra flags, e.g.
# `--workers 2` or `--token-file /run/secrets/edwards_token`, go after the image name.
STOPSIGNAL SIGTERM
ENTRYPOINT ["edwardsd", "--db", "/data/edwards.sqlite", "--grpc", "0.0.0.0:50051", "--http", "0.0.0.0:8080"]
CMD []
