# millkin-server on Debian 12: the same install script and build as CI, nothing else.
# Build from the repository root:  docker build -f docker/Dockerfile -t millkin .
# (Not built or run on the development machines, which have no Docker engine.)
FROM debian:12

WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN bash scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DMILLKIN_BUILD_TESTS=OFF -DMILLKIN_BUILD_BENCH=OFF \
 && cmake --build build -j"$(nproc)" --target millkin-server millkin \
 && install -m 0755 build/server/millkin-server build/client/millkin /usr/local/bin/

# The job store (SQLite, WAL: keep the volume on a local disk, not a network filesystem) and HDF5 results.
VOLUME /data
ENV MILLKIN_PORT=8080 \
    MILLKIN_WORKERS=0
EXPOSE 8080
# Inside a container the server must bind all interfaces to be reachable through the published port;
# set MILLKIN_TOKEN so that POST and DELETE need a bearer token.
CMD ["sh", "-c", "exec millkin-server --host 0.0.0.0 --port \"$MILLKIN_PORT\" --data-dir /data --workers \"$MILLKIN_WORKERS\" --api-dir /src/api"]
