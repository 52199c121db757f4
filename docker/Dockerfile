# millkin-server on Debian 12, in two stages: the build stage has the compilers, nodejs and npm (the web
# page's libraries); the runtime stage only the shared libraries the programs load, and runs as a
# non-root user. Build from the repository root (bash scripts/container-check.sh does it with podman):
#   podman build --pull=never --network=host -f docker/Dockerfile -t millkin .
#   docker build -f docker/Dockerfile -t millkin .

# --- build: the same install script as CI, without the test-only packages (chromium, gtest, scipy) ---
FROM docker.io/library/debian:12 AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN MILLKIN_DEPS_BUILD_ONLY=1 bash scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
# npm fetches the page's libraries over TLS; behind an intercepting proxy the builder passes its CA
# bundle as the secret ca_bundle (scripts/container-check.sh does), never stored in a layer.
RUN --mount=type=secret,id=ca_bundle \
    if [ -f /run/secrets/ca_bundle ]; then export NODE_EXTRA_CA_CERTS=/run/secrets/ca_bundle; fi \
 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DMILLKIN_BUILD_TESTS=OFF -DMILLKIN_BUILD_BENCH=OFF \
 && cmake --build build -j"$(nproc)" --target millkin-server millkin millkin-run \
 && mkdir -p /out/bin /out/share \
 && install -m 0755 build/server/millkin-server build/client/millkin build/engine/millkin-run /out/bin/ \
 && cp -r api /out/share/api && cp -r build/ui /out/share/ui && cp -r examples /out/share/examples

# --- runtime: shared libraries only (no compilers, no nodejs/npm, no chromium) ---
FROM docker.io/library/debian:12 AS runtime
RUN apt-get update -q \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      libstdc++6 libgomp1 libsundials-cvodes6 libhdf5-103-1 libsqlite3-0 libcpp-httplib0.11 \
      libgoogle-glog0v6 libgflags2.2 libcholmod3 libcxsparse3 libmetis5 libopenblas0 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /out/bin/ /usr/local/bin/
COPY --from=build /out/share/ /usr/local/share/millkin/
# Fail the build, not the first start, if a library is missing.
RUN ! ldd /usr/local/bin/millkin-server /usr/local/bin/millkin /usr/local/bin/millkin-run | grep "not found"
# The job store (SQLite, WAL: keep the volume on a local disk, not a network filesystem) and HDF5 results,
# owned by the unprivileged user the server runs as.
RUN useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin millkin \
 && mkdir -p /data && chown millkin:millkin /data
USER millkin
VOLUME /data
ENV MILLKIN_PORT=8080 \
    MILLKIN_WORKERS=0 \
    MILLKIN_WEB_DIR=/usr/local/share/millkin/ui
EXPOSE 8080
# Inside a container the server must bind all interfaces to be reachable through the published port;
# set MILLKIN_TOKEN so that POST and DELETE need a bearer token. The page is at /ui/.
CMD ["sh", "-c", "exec millkin-server --host 0.0.0.0 --port \"$MILLKIN_PORT\" --data-dir /data --workers \"$MILLKIN_WORKERS\" --api-dir /usr/local/share/millkin/api"]
