#!/usr/bin/env bash
# Seeds the fuzz corpora in fuzz/corpus/<target>/ (git-ignored). Idempotent:
# files already there are kept, so a rerun only adds what is missing.
#
#   import_gltf:       the animated glTF samples of tests/data/gltf (and the
#                      optimiser test files of tests/data/optimised) and, when
#                      ../shared is there, bench/legocar.glb (self-contained
#                      copies), the project's assets/*.glb, and
#                      every one of them run through optimisers: gltfpack
#                      (default, -noq, -c, -cc, -kn -km, -mi) and glTF-Transform
#                      (quantize, meshopt, draco, weld, dedup, resample, webp,
#                      instance),
#                      plus a copy of each output without extensionsRequired so
#                      that mutations get past the required-extension check.
#                      The hand-written spec-edge files (fuzz/seeds/spec-edge)
#                      and past crashers (tests/fuzz-regressions/import_gltf)
#                      are not copied: run.sh passes them as extra corpus dirs.
#   import_structured: deterministic pseudo-random inputs of 0.25-4 KiB (the
#                      model decodes any bytes; larger seeds skip libFuzzer's
#                      slow length ramp-up).
#   bvh, anim_sample:  deterministic pseudo-random triangles/rays and keyframes
#                      in the byte layouts the targets read.
#
# The optimisers come from npm, pinned below, installed into fuzz/.tools.
# Without npm (or when a tool fails on a file) those seeds are skipped with a
# note; the script still succeeds.
#
# Environment: KINEMA_SHARED (default: ../shared beside the repository; optional,
# only legocar comes from it), FUZZ_NO_NPM=1 to skip the optimisers.
set -uo pipefail
cd "$(dirname "$0")"
fuzz=$(pwd)
repo=$(cd .. && pwd)
shared=${KINEMA_SHARED:-$repo/../shared}

# The pinned optimiser versions, from the script that installs them (one place to change).
eval "$(grep -E '^GLTF(PACK|_TRANSFORM)_VERSION=[0-9.]+$' "$repo/tests/tools/install-gltf-tools.sh")"

start=$(date +%s)
mkdir -p corpus/import_gltf corpus/import_structured corpus/bvh corpus/anim_sample
out=corpus/import_gltf
note() { echo "make_corpus: $*" >&2; }

# --- the inputs: every .gltf/.glb of the test samples, legocar, the project's assets -------------
[ -f "$shared/bench/legocar.glb" ] || note "$shared/bench/legocar.glb absent (optional): corpus made without it"
inputs=()
while IFS= read -r f; do inputs+=("$f"); done < <(
  { find "$repo/tests/data/gltf" "$repo/tests/data/optimised" -name '*.gltf' -o -name '*.glb' 2>/dev/null
    ls "$shared/bench/legocar.glb" 2>/dev/null
    ls "$repo"/assets/*.glb 2>/dev/null; } | sort)
[ ${#inputs[@]} -gt 0 ] || note "no input assets found (tests/data/gltf, $shared/bench, assets/)"

# Name for a corpus file: the input's base name without extension.
stem() { local b; b=$(basename "$1"); echo "${b%.*}"; }

# The originals: .glb and self-contained .gltf copied as they are; a .gltf
# with external files is made self-contained by the optimiser step below
# (the fuzz target has no folder to resolve URIs in).
for f in "${inputs[@]}"; do
  if [[ $f == *.glb ]] || ! grep -oE '"uri" *: *"[^"]*"' "$f" | grep -qv '"data:'; then
    cp -n "$f" "$out/$(stem "$f").${f##*.}"
  fi
done

# --- the optimisers ---------------------------------------------------------------------------------
tools=$fuzz/.tools
bin=$tools/node_modules/.bin
have_tools=0
if [ "${FUZZ_NO_NPM:-0}" = 1 ]; then
  note "FUZZ_NO_NPM=1: optimiser outputs skipped"
elif "$repo/tests/tools/install-gltf-tools.sh"; then
  have_tools=1
else
  note "optimisers not installed: optimiser outputs skipped"
fi

run() {
  local name=$1; shift
  [ -s "$out/$name" ] && return 0
  local err="$fuzz/.tools/error-$name.txt"
  if ! timeout 120 "$@" >/dev/null 2>"$err"; then
    note "skipped $name: $(head -c 200 "$err" | tr '\n' ' ')"
    rm -f "$out/$name" "$err"
    return 0
  fi
  rm -f "$err"
  [ -s "$out/$name" ] || { note "skipped $name: no output"; rm -f "$out/$name"; }
}

# Optimiser outputs depend only on the inputs and the pinned versions: they are kept in a cache
# outside the repository (KINEMA_FUZZ_CACHE; default ~/.cache/kinema-fuzz/...), so a fresh clone
# on the same machine (CI) copies them instead of running the optimisers again.
cache=${KINEMA_FUZZ_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/kinema-fuzz/gltfpack-$GLTFPACK_VERSION-gltf-transform-$GLTF_TRANSFORM_VERSION}
if [ -d "$cache" ]; then
  cp -n "$cache"/* "$out"/ 2>/dev/null
  note "copied $(find "$cache" -type f | wc -l) cached optimiser outputs from $cache"
fi

if [ $have_tools = 1 ]; then
  t0=$(date +%s)
  # One input's variants; two inputs at a time (one per core).
  optimise() {
    local f=$1 s
    s=$(stem "$f")
    run "$s--gltfpack.glb"        "$bin/gltfpack" -i "$f" -o "$out/$s--gltfpack.glb"
    run "$s--gltfpack-noq.glb"    "$bin/gltfpack" -i "$f" -o "$out/$s--gltfpack-noq.glb" -noq
    run "$s--gltfpack-c.glb"      "$bin/gltfpack" -i "$f" -o "$out/$s--gltfpack-c.glb" -c
    run "$s--gltfpack-cc.glb"     "$bin/gltfpack" -i "$f" -o "$out/$s--gltfpack-cc.glb" -cc
    run "$s--gltfpack-kn-km.glb"  "$bin/gltfpack" -i "$f" -o "$out/$s--gltfpack-kn-km.glb" -kn -km
    # EXT_mesh_gpu_instancing where meshes repeat (tests/data/optimised/boxes.gltf does).
    run "$s--gltfpack-mi.glb"     "$bin/gltfpack" -i "$f" -o "$out/$s--gltfpack-mi.glb" -mi
    for op in copy quantize meshopt draco weld dedup resample webp instance; do
      run "$s--gt-$op.glb" "$bin/gltf-transform" "$op" "$f" "$out/$s--gt-$op.glb"
    done
    # One embedded .gltf per input (the JSON form of the same data).
    [ -s "$out/$s--gt-copy.glb" ] &&
      run "$s--embedded.gltf" node "$fuzz/tools/gltf-variants.mjs" embed "$out/$s--gt-copy.glb" "$out/$s--embedded.gltf"
    return 0
  }
  for f in "${inputs[@]}"; do
    # The compressed test files and their references are optimiser outputs already: seeds as
    # they are, not run through the optimisers again.
    case $(basename "$f") in *.meshopt*|*.draco*) continue ;; esac
    while [ "$(jobs -rp | wc -l)" -ge "${FUZZ_CORPUS_JOBS:-2}" ]; do wait -n; done
    optimise "$f" &
  done
  wait
  # Outputs that require extensions Kinema refuses: a copy that does not require them.
  for g in "$out"/*--gltfpack*.glb "$out"/*--gt-*.glb; do
    [ -e "$g" ] || continue
    n="${g%.glb}--noreq.glb"
    [ -s "$n" ] && continue
    node "$fuzz/tools/gltf-variants.mjs" noreq "$g" "$n" 2>/dev/null
    rc=$?
    [ $rc = 0 ] || [ $rc = 3 ] || { note "skipped $(basename "$n"): variant script failed"; rm -f "$n"; }
  done
  note "optimiser outputs in $(( $(date +%s) - t0 ))s"
  if mkdir -p "$cache" 2>/dev/null; then
    for g in "$out"/*--*; do
      [ -e "$g" ] && cp -n "$g" "$cache"/ 2>/dev/null
    done
  fi
fi

# --- synthetic seeds for the other targets ------------------------------------------------------
if command -v python3 >/dev/null 2>&1; then
  python3 - <<'PY'
import os, random, struct
rng = random.Random(19)
def write(target, name, data):
    path = os.path.join("corpus", target, name)
    if not os.path.exists(path):
        with open(path, "wb") as f:
            f.write(data)
# import_structured: any bytes decode; a spread of sizes.
for i in range(48):
    n = 256 + (i * 797) % 3840
    write("import_structured", f"seed-{i:02}", bytes(rng.randrange(256) for _ in range(n)))
# bvh: byte 0 preset, byte 1 geometry length / 4 floats, then triangles, then rays.
for i in range(24):
    tris = rng.randrange(1, 28)
    geom = [rng.uniform(-2, 2) for _ in range(tris * 9)]
    rays = []
    for _ in range(rng.randrange(1, 16)):
        o = [rng.uniform(-4, 4) for _ in range(3)]
        d = [rng.uniform(-1, 1) for _ in range(3)]
        rays += o + d + [0.0, rng.choice([1e30, 10.0, 1.0])]
    data = bytes([i % 3, tris * 9]) + struct.pack(f"<{len(geom)}f", *geom) + struct.pack(f"<{len(rays)}f", *rays)
    write("bvh", f"seed-{i:02}", data)
# anim_sample: byte 0 interpolation (+0x80 sorts the times), byte 1 keys - 1, then floats.
for i in range(24):
    keys = rng.randrange(1, 16)
    interp = i % 3
    times = sorted(rng.uniform(0, 4) for _ in range(keys))
    per_key = 3 if interp == 2 else 1
    vals = [rng.uniform(-2, 2) for _ in range(keys * per_key * 4 + 4)]
    data = bytes([interp | (0x80 if i % 2 else 0), keys - 1]) + struct.pack(f"<{keys + len(vals)}f", *(times + vals))
    write("anim_sample", f"seed-{i:02}", data)
PY
else
  note "python3 not found: synthetic seeds for import_structured, bvh and anim_sample skipped"
fi

for t in import_gltf import_structured bvh anim_sample; do
  echo "make_corpus: corpus/$t: $(find "corpus/$t" -type f | wc -l) files, $(du -sk "corpus/$t" | cut -f1) KiB"
done
echo "make_corpus: done in $(( $(date +%s) - start ))s"
