# Runtime images from host-built binaries (docker/build.sh stages the context): no compiler in
# the image and no registry needed, the base being made locally from Debian's packages.
#   graspd: the service (and grasp-cli); grasp-load: the load generator of docker/compose.yaml.
ARG BASE=graspd-base:bookworm

FROM ${BASE} AS common
# Libraries the binaries link beyond the base's glibc (none for graspd today: build.sh checks).
COPY lib/ /usr/local/lib/
RUN ldconfig && useradd --system --uid 10001 --home-dir /opt/graspd graspd
COPY examples /opt/graspd/examples
LABEL org.opencontainers.image.source="https://example.invalid/graspd" \
      org.opencontainers.image.licenses="Apache-2.0" \
      org.opencontainers.image.vendor="graspd"

FROM common AS graspd
ARG VERSION=dev
LABEL org.opencontainers.image.title="graspd" \
      org.opencontainers.image.description="Grasp-planning service: REST and gRPC" \
      org.opencontainers.image.version="${VERSION}"
COPY bin/graspd bin/grasp-cli /usr/local/bin/
COPY healthcheck.sh /usr/local/bin/graspd-healthcheck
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

FROM common AS load
ARG VERSION=dev
LABEL org.opencontainers.image.title="grasp-load" \
      org.opencontainers.image.description="grasp-cli bench load: closed-loop load on graspd" \
      org.opencontainers.image.version="${VERSION}"
COPY bin/grasp-cli /usr/local/bin/
COPY scenario /opt/graspd/scenario
WORKDIR /opt/graspd
USER graspd
ENTRYPOINT ["/usr/local/bin/grasp-cli"]
CMD ["--help"]
