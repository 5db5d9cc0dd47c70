#!/usr/bin/env bash
# The GPU bundle (scripts/gpu-bundle.sh) stands on its own: packed from this build and
# unpacked elsewhere, its benchmark starts a renderer with the inputs pointed at the tree
# (and the OpenCV peer still splices the shader's atlas), and every library the loader
# brings in comes from the bundle, except the GL driver's own (here Mesa's EGL and
# llvmpipe with what they link; on a GPU machine NVIDIA's).
# Usage: check_gpu_bundle.sh SOURCE_DIR BUILD_DIR WORK_DIR
set -euo pipefail
src=$1 build=$2 work=$3
command -v patchelf >/dev/null || { echo "patchelf is missing (scripts/install-deps.sh installs it)"; exit 1; }
rm -rf "$work"
mkdir -p "$work/root"
root="$work/root"
PANOVIEW_GPU_ROOT="$root" NO_BUILD=1 BUILD_DIR="$build" BUNDLE_OUT="$work/bundle.tar.gz" \
  bash "$src/scripts/gpu-bundle.sh"
tar -C "$root" -xzf "$work/bundle.tar.gz"

log="$work/run.txt"
(cd "$work" && env LD_DEBUG=libs LD_DEBUG_OUTPUT="$work/ld" \
   PANOVIEW_ASSET_DIR="$src/assets" PANOVIEW_SHADER_DIR="$src/shaders" PANOVIEW_BENCH_PROFILE_DIR="$src/bench/profiles" \
   "$root/bin/panoview_bench" --benchmark_filter='BM_Upload/640|BM_StereoPassHeadset/dk2|BM_SpliceShaderVsOpenCv' \
     --benchmark_min_time=0.01) \
  > "$log" 2>&1 || { cat "$log"; echo "the bundled benchmark failed"; exit 1; }
grep -Eq '^BM_StereoPassHeadset/dk2[^ ]* +[0-9]' "$log" || { cat "$log"; echo "the bundled renderer did not run"; exit 1; }
# The OpenCV peer checks it splices the same atlas as the shader before timing (PSNR).
if grep -q 'ERROR OCCURRED' "$log"; then cat "$log"; echo "a bundled benchmark reported an error"; exit 1; fi

# Every object the loader initialised, by path (one trace file per process).
loaded=$(cat "$work"/ld.* | sed -n 's/.*calling init: \(.*\)$/\1/p' | sort -u)
[ -n "$loaded" ] || { echo "no loader trace read"; exit 1; }
# The GL driver's entry points are what lies outside the bundle by design; their closure
# (what ldd says they link) may come from the machine too.
driver=$(printf '%s\n' "$loaded" | grep -v "^$root/" | grep -E '_mesa|/dri/|_nvidia' || true)
[ -n "$driver" ] || { echo "no GL driver seen among the loaded objects:"; printf '%s\n' "$loaded"; exit 1; }
allowed=$( { printf '%s\n' "$driver"; for d in $driver; do ldd "$d" | awk '$3 ~ /^\// {print $3}'; done; } | xargs -n1 realpath | sort -u)
bad=""
for f in $(printf '%s\n' "$loaded" | grep -v "^$root/"); do
  printf '%s\n' "$allowed" | grep -qxF "$(realpath "$f")" || bad="$bad $f"
done
if [ -n "$bad" ]; then
  echo "loaded from the machine although not the GL driver's:$bad"
  exit 1
fi
echo "bundle ran: $(printf '%s\n' "$loaded" | grep -c "^$root/") objects from the bundle, $(printf '%s\n' "$driver" | wc -l) driver entry points"
