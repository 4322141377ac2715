# graspd: multi-stage build. The model, gripper and robot defaults are embedded in the binary;
# the runtime image adds the object library that /evaluate's object_id names.
#   docker build -f docker/Dockerfile -t graspd .
#   docker run --rm -p 8080:8080 -p 50051:50051 graspd
FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p grasp-server -p grasp-cli \
 && cp target/release/graspd target/release/grasp-cli /usr/local/bin/

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 graspd
COPY --from=build /usr/local/bin/graspd /usr/local/bin/grasp-cli /usr/local/bin/
COPY examples /opt/graspd/examples
COPY models/objects /opt/graspd/models/objects
USER graspd
ENV GRASPD_HTTP_ADDR=0.0.0.0:8080 \
    GRASPD_GRPC_ADDR=0.0.0.0:50051 \
    GRASPD_OBJECTS_DIR=/opt/graspd/models/objects \
    RUST_LOG=info
EXPOSE 8080 50051
ENTRYPOINT ["/usr/local/bin/graspd"]
