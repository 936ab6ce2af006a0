# landoptd in a container: Debian 12, the project's own scripts/setup, one CMake build.
#
#   docker build -f docker/Dockerfile -t landopt:0.1.0 .        (from the repository root)
#   docker run -p 8080:8080 -v landopt-data:/var/lib/landopt \
#     -v "$PWD/docker/tokens.txt:/run/secrets/landopt_tokens:ro" landopt:0.1.0
#
# The daemon listens on 0.0.0.0 inside the container, and landoptd refuses a non-loopback
# address without a tokens file: mount one at /run/secrets/landopt_tokens (docker/README.md).
# Jobs and results live in the SQLite store under /var/lib/landopt: mount a volume there.
FROM debian:12

ENV DEBIAN_FRONTEND=noninteractive \
    LANG=C.UTF-8

# scripts/setup installs every build, test and runtime package with apt-get; Debian's nodejs
# comes without npm, which the dashboard's build needs, so both are installed first.
RUN apt-get update \
    && apt-get install -y --no-install-recommends ca-certificates nodejs npm \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /opt/landopt
COPY . /opt/landopt

# Build: the daemon, the CLI and the dashboard (clients/web/dist), without tests or benchmarks.
RUN scripts/setup \
    && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLANDOPT_TESTS=OFF -DLANDOPT_BENCH=OFF \
    && cmake --build build -j 2 \
    && test -x build/server/landoptd \
    && test -f clients/web/dist/index.html \
    && ln -s /opt/landopt/build/server/landoptd /usr/local/bin/landoptd \
    && ln -s /opt/landopt/build/clients/cli/landopt /usr/local/bin/landopt \
    && rm -rf /var/lib/apt/lists/* /root/.npm

# An unprivileged user owns the data directory.
RUN useradd --system --home-dir /var/lib/landopt --shell /usr/sbin/nologin landopt \
    && mkdir -p /var/lib/landopt \
    && chown landopt:landopt /var/lib/landopt

USER landopt
VOLUME ["/var/lib/landopt"]
EXPOSE 8080

HEALTHCHECK --interval=30s --timeout=5s --retries=3 \
    CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1

# Settings may also come from LANDOPT_<NAME> environment variables (landoptd --help).
ENTRYPOINT ["/usr/local/bin/landoptd"]
CMD ["--host", "0.0.0.0", "--port", "8080", "--data", "/var/lib/landopt", \
     "--tokens", "/run/secrets/landopt_tokens"]
