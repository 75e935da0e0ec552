# Kinema for a render farm: a build stage that compiles the release binary, and a runtime
# image with that binary and nothing else (distroless: glibc and libgcc only, no shell).
#
#   docker build -f docs/farm/Dockerfile -t kinema:latest .
#   docker run --rm -v "$PWD/work:/work" kinema:latest render /work/scene.glb --out /work/frames/f.png --frames 0..48
#
# Build from the repository root (the context must hold Cargo.toml, Cargo.lock, src/ and crates/).

FROM rust:1-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src ./src
COPY crates ./crates
COPY benches ./benches
COPY assets ./assets
RUN cargo build --release --locked --bin kinema \
 && strip target/release/kinema

FROM gcr.io/distroless/cc-debian12:nonroot
COPY --from=build /src/target/release/kinema /usr/local/bin/kinema
WORKDIR /work
ENTRYPOINT ["/usr/local/bin/kinema"]
