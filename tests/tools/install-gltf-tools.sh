#!/usr/bin/env bash
# Installs the pinned glTF optimisers (gltfpack, glTF-Transform's CLI) and the Khronos
# glTF-Validator (for the quantized-export test) from npm into
# fuzz/.tools, where the optimiser-variant tests (crates/kinema-anim/tests/optimiser_variants.rs)
# and fuzz/make_corpus.sh find them. Does nothing when the pinned versions are there already.
# Exit status 0 when all three are installed, 1 (with a note on stderr) when they cannot be:
# no npm/node, or npm failed.
set -uo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
tools=$repo/fuzz/.tools
bin=$tools/node_modules/.bin
GLTFPACK_VERSION=1.3.0
GLTF_TRANSFORM_VERSION=4.5.1
GLTF_VALIDATOR_VERSION=2.0.0-dev.3.10
note() { echo "install-gltf-tools: $*" >&2; }

if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  note "npm/node not found"
  exit 1
fi
want="gltfpack@$GLTFPACK_VERSION @gltf-transform/cli@$GLTF_TRANSFORM_VERSION gltf-validator@$GLTF_VALIDATOR_VERSION"
if [ "$(cat "$tools/.installed" 2>/dev/null)" != "$want" ]; then
  t0=$(date +%s)
  # shellcheck disable=SC2086
  if npm install --prefix "$tools" --no-audit --no-fund --loglevel=error $want >&2; then
    echo "$want" > "$tools/.installed"
    note "installed $want in $(( $(date +%s) - t0 ))s"
  else
    note "npm install failed"
    exit 1
  fi
fi
[ -x "$bin/gltfpack" ] && [ -x "$bin/gltf-transform" ] && [ -d "$tools/node_modules/gltf-validator" ]
