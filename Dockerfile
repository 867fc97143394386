# syntax=docker/dockerfile:1
# Multi-stage build of the bridge-dynamics service: a pinned Rust toolchain builds the release
# binary from the lock file; the runtime image is distroless (glibc + CA certs, no shell), runs as
# an unprivileged user and serves on 8080 (probes: GET /healthz, GET /readyz).

FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin bridge-dynamics \
    && cp target/release/bridge-dynamics /bridge-dynamics

FROM gcr.io/distroless/cc-debian12:nonroot
COPY --from=build /bridge-dynamics /usr/local/bin/bridge-dynamics
USER 65532:65532
EXPOSE 8080
ENV BRIDGE_DYNAMICS_ADDR=0.0.0.0:8080 \
    BRIDGE_DYNAMICS_LOG_FORMAT=json
# distroless has no shell or curl: the binary probes itself (`--probe` exits 0 when /healthz answers).
HEALTHCHECK --interval=15s --timeout=3s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/bridge-dynamics", "--probe", "http://127.0.0.1:8080/healthz"]
ENTRYPOINT ["/usr/local/bin/bridge-dynamics"]
