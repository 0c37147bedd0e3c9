# primesh-server and the primesh client in a slim Debian bookworm image.
#   podman build --network host --pull=never --format docker -f deploy/Dockerfile -t primesh:dev .
#   podman run --network host -v primesh-data:/var/lib/primesh primesh:dev
# (--format docker keeps the HEALTHCHECK, which the OCI image format has no field for.)

# --- build: the same scripts/setup and scripts/build as every other machine -------------------
FROM debian:bookworm AS build
WORKDIR /src
# The package layer is cached until the package list changes.
COPY scripts/setup scripts/setup
RUN scripts/setup --no-web && rm -rf /var/lib/apt/lists/*
COPY . .
# ccache lives in a build cache mount, so that rebuilding the image recompiles only what changed.
RUN --mount=type=cache,target=/ccache \
    rm -rf build && CCACHE_DIR=/ccache scripts/build --target primesh primesh-server \
 && mkdir -p /out && cp build/bin/primesh build/bin/primesh-server /out/ \
 # The runtime packages are those that own the binaries' shared libraries, so that a new
 # dependency (Draco, …) reaches the runtime stage without editing this file. ldd names some
 # libraries by their /lib path and dpkg others by their /usr/lib one (merged /usr): try both.
 && for f in $(for b in /out/primesh /out/primesh-server; do ldd "$b"; done \
               | awk '/=> \//{print $3}' | sort -u); do \
      p=$(dpkg -S "$f" 2>/dev/null || dpkg -S "/usr$f" 2>/dev/null || dpkg -S "${f#/usr}" 2>/dev/null) \
        || { echo "no Debian package owns $f" >&2; exit 1; }; \
      echo "$p" | head -1 | cut -d: -f1; \
    done | sort -u > /out/runtime-packages \
 && cat /out/runtime-packages

# --- runtime: the shared libraries and the two binaries ---------------------------------------
FROM debian:bookworm
COPY --from=build /out/runtime-packages /tmp/runtime-packages
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      $(cat /tmp/runtime-packages) >/dev/null \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages \
 && useradd --system --uid 10001 --user-group --home-dir /var/lib/primesh --create-home \
      --shell /usr/sbin/nologin primesh
COPY --from=build /out/primesh /out/primesh-server /usr/local/bin/
USER 10001:10001
WORKDIR /var/lib/primesh
VOLUME /var/lib/primesh
ENV PRIMESH_PORT=50051 PRIMESH_METRICS_PORT=9464 PRIMESH_WORKERS=1
EXPOSE 50051 9464
HEALTHCHECK --interval=10s --timeout=5s --start-period=5s --retries=3 \
  CMD primesh health --server "127.0.0.1:${PRIMESH_PORT}" || exit 1
STOPSIGNAL SIGTERM
# exec: the server is PID 1's only child-free process and receives SIGTERM itself.
CMD ["sh", "-c", "exec primesh-server --listen \"0.0.0.0:${PRIMESH_PORT}\" --data-dir /var/lib/primesh --metrics-listen \"0.0.0.0:${PRIMESH_METRICS_PORT}\" --workers \"${PRIMESH_WORKERS}\" \"$@\"", "primesh-server"]
