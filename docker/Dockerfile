# syntax=docker/dockerfile:1
# graspd from source: a multi-stage build with BuildKit cache mounts (the cargo registry and
# target/ persist between builds, so a source change recompiles only the workspace crates).
# The model, gripper and robot defaults are embedded in the binary; the runtime image adds the
# object library that /evaluate's object_id names.
#   docker build -f docker/Dockerfile -t graspd .
#   docker run --rm -p 8080:8080 -p 50051:50051 graspd
# Without a registry (no base image can be pulled), docker/build.sh makes the same service
# from host-built binaries on a locally made Debian base.
ARG RUST_IMAGE=rust:1.95-bookworm
ARG RUNTIME_IMAGE=debian:bookworm-slim

FROM ${RUST_IMAGE} AS build
WORKDIR /src
COPY . .
RUN --mount=type=cache,target=/usr/local/cargo/registry \
    --mount=type=cache,target=/usr/local/cargo/git \
    --mount=type=cache,target=/src/target \
    cargo build --release --locked -p grasp-server -p grasp-cli \
 && cp target/release/graspd target/release/grasp-cli /usr/local/bin/

FROM ${RUNTIME_IMAGE}
ARG VERSION=0.1.0
LABEL org.opencontainers.image.title="graspd" \
      org.opencontainers.image.description="Grasp-planning service: REST and gRPC" \
      org.opencontainers.image.version="${VERSION}" \
      org.opencontainers.image.licenses="Apache-2.0" \
      org.opencontainers.image.source="https://example.invalid/graspd"
# curl: the health check (REST readiness and gRPC health over HTTP/2).
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /opt/graspd graspd
COPY --from=build /usr/local/bin/graspd /usr/local/bin/grasp-cli /usr/local/bin/
COPY docker/healthcheck.sh /usr/local/bin/graspd-healthcheck
COPY examples /opt/graspd/examples
COPY models/objects /opt/graspd/models/objects
WORKDIR /opt/graspd
USER graspd
ENV GRASPD_HTTP_ADDR=0.0.0.0:8080 \
    GRASPD_GRPC_ADDR=0.0.0.0:50051 \
    GRASPD_OBJECTS_DIR=/opt/graspd/models/objects \
    RUST_LOG=info
EXPOSE 8080 50051
HEALTHCHECK --interval=10s --timeout=5s --start-period=60s --retries=3 \
  CMD ["/usr/local/bin/graspd-healthcheck"]
ENTRYPOINT ["/usr/local/bin/graspd"]
