#!/usr/bin/env bash
# Builds graspd's container images without a registry: a Debian bookworm base made locally with
# debootstrap, then runtime images that copy host-built binaries (no Rust toolchain in any image).
#
#   docker/build.sh [--bin-dir target/release] [--tag graspd:local]
#
# Images:
#   graspd-base:bookworm   minbase Debian + curl + CA certificates (made once, then reused)
#   graspd-lb:bookworm     the base + Debian's nginx (the load balancer of docker/compose.yaml)
#   $TAG                   graspd + grasp-cli + examples + models/objects on the base
#   grasp-load:${TAG#*:}   grasp-cli + examples + the compose scenario (the load generator)
#
# --bin-dir holds graspd and grasp-cli built on this host (Debian bookworm, like the base):
# target/release for measurements, target/debug where a second full compile costs too much
# (CI). The binaries may link only glibc-level libraries, which the base provides; any other
# library `ldd` lists is copied into the image.
#
# With a registry at hand, docker/Dockerfile builds the same service from source instead.
set -euo pipefail
cd "$(dirname "$0")/.."

bin_dir=target/release
tag=graspd:local
while [ $# -gt 0 ]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --tag) tag=$2; shift 2 ;;
    *) echo "usage: $0 [--bin-dir DIR] [--tag NAME:TAG]" >&2; exit 2 ;;
  esac
done

base=graspd-base:bookworm
lb=graspd-lb:bookworm
suite=bookworm
mirror=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
cache_dir=${GRASPD_DOCKER_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/graspd-docker}
# The legacy builder: the runtime Dockerfiles need no BuildKit feature, and a Docker CLI without
# the buildx plugin refuses BuildKit builds.
export DOCKER_BUILDKIT=0

log() { printf '[build.sh] %s\n' "$*" >&2; }

have_image() { docker image inspect "$1" >/dev/null 2>&1; }

# The base: `debootstrap --variant=minbase` into a folder, packed as a tarball (cached, so a
# pruned engine re-imports in seconds), imported as an image.
make_base() {
  if have_image "$base"; then
    log "$base: present"
    return
  fi
  local tarball="$cache_dir/$suite-minbase.tar"
  if [ ! -s "$tarball" ]; then
    command -v debootstrap >/dev/null || { apt-get update -qq && apt-get install -y -qq debootstrap; }
    local root
    root=$(mktemp -d)
    log "debootstrap $suite (minbase) into $root"
    debootstrap --variant=minbase --include=ca-certificates,curl "$suite" "$root" "$mirror" >&2
    # Package lists and caches are not needed at run time; the apt sources stay so that derived
    # images (the load balancer) can install Debian packages.
    rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/lib/apt/lists/*
    mkdir -p "$cache_dir"
    tar -C "$root" --numeric-owner -cf "$tarball.tmp" .
    mv "$tarball.tmp" "$tarball"
    rm -rf "$root"
  fi
  log "importing $tarball as $base"
  docker import --change 'CMD ["/bin/bash"]' "$tarball" "$base" >/dev/null
}

make_lb() {
  if have_image "$lb"; then
    log "$lb: present"
    return
  fi
  log "building $lb (Debian's nginx)"
  docker build --network host -q -t "$lb" -f docker/lb.Dockerfile docker >/dev/null
}

# Libraries the base provides (glibc and the GCC runtime of the same Debian release).
base_libs='^(linux-vdso|libc|libm|libdl|librt|libpthread|libgcc_s|ld-linux-x86-64|ld-linux-aarch64)\.so'

# The build context: binaries, their non-base libraries, examples, models and the scenario.
stage_context() {
  local context=$1 bin lib name
  rm -rf "$context"
  mkdir -p "$context/bin" "$context/lib" "$context/models"
  for bin in graspd grasp-cli; do
    [ -x "$bin_dir/$bin" ] || { echo "$bin_dir/$bin: missing (cargo build -p grasp-server -p grasp-cli)" >&2; exit 1; }
    cp "$bin_dir/$bin" "$context/bin/"
    if ldd "$bin_dir/$bin" | grep -q 'not found'; then
      echo "$bin_dir/$bin: unresolved libraries:" >&2; ldd "$bin_dir/$bin" >&2; exit 1
    fi
    # `name => path (address)` or `path (address)`.
    ldd "$bin_dir/$bin" | awk '{ print ($2 == "=>") ? $3 : $1 }' | while read -r lib; do
      name=$(basename "$lib")
      if ! printf '%s\n' "$name" | grep -Eq "$base_libs"; then
        log "$bin links $name beyond glibc: copied into the image"
        cp -L "$lib" "$context/lib/"
      fi
    done
  done
  cp -r examples "$context/examples"
  cp -r models/objects "$context/models/objects"
  cp -r docker/scenario "$context/scenario"
  cp docker/runtime.Dockerfile docker/healthcheck.sh "$context/"
}

make_runtime() {
  local context=target/docker-context version
  version=$("$bin_dir/graspd" --version | awk '{ print $2 }')
  stage_context "$context"
  log "building $tag and $load_tag from $bin_dir (graspd $version)"
  docker build -q --target graspd --build-arg "VERSION=$version" -t "$tag" \
    -f "$context/runtime.Dockerfile" "$context" >/dev/null
  docker build -q --target load --build-arg "VERSION=$version" -t "$load_tag" \
    -f "$context/runtime.Dockerfile" "$context" >/dev/null
}

load_tag="grasp-load:${tag#*:}"
make_base
make_lb
make_runtime
log "images: $base $lb $tag $load_tag"
