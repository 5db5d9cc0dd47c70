#!/usr/bin/env bash
# Packs the compositor's benchmarks with every shared library they load, down to the C
# library and its loader, into ${BUILD_DIR:-build}/gpu-bench.tar.gz, for a GPU machine
# that has its driver and nothing else (the device machines: no package manager, another
# distribution). Only the GL driver itself is left to that machine: GLVND's dispatch
# libraries travel, the vendor library (NVIDIA's libEGL_nvidia) is the machine's.
# scripts/gpu-bench.sh unpacks and runs it there (docs/performance.md, "Reproducing").
#
# The binaries are patched (patchelf) to use the bundled loader at /tmp/panoview-gpu/lib
# (PANOVIEW_GPU_ROOT: elsewhere) and to find their libraries beside it, so they run
# whatever C library the machine has, and panoview_bench_memory can re-run itself
# through /proc/self/exe. NO_BUILD=1 packs what the build holds without building;
# BUNDLE_OUT names the archive (tests/check_gpu_bundle.sh uses both).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
root=${PANOVIEW_GPU_ROOT:-/tmp/panoview-gpu}  # where scripts/gpu-bench.sh unpacks it
benches=(panoview_bench panoview_bench_net panoview_bench_memory)

command -v patchelf >/dev/null || { echo "gpu-bundle: patchelf missing (scripts/install-deps.sh installs it)" >&2; exit 1; }
[ "${NO_BUILD:-0}" = 1 ] || bash scripts/build.sh >/dev/null
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/bin" "$stage/lib"

# Libraries: what the binaries link, what libepoxy opens at run time (GLVND's EGL and GL
# dispatch), and the rest of glibc (vendor drivers link libdl, libpthread and librt).
libs=()
for b in "${benches[@]}"; do
  install -m 755 "$build/bench/$b" "$stage/bin/$b"
  strip --strip-debug "$stage/bin/$b"
  while read -r path; do libs+=("$path"); done < <(ldd "$build/bench/$b" | awk '$3 ~ /^\// {print $3}')
done
multiarch=/lib/x86_64-linux-gnu
for name in libEGL.so.1 libOpenGL.so.0 libGL.so.1 libGLX.so.0 libGLdispatch.so.0 \
            libdl.so.2 libpthread.so.0 librt.so.1; do
  libs+=("$multiarch/$name")
  while read -r path; do libs+=("$path"); done < <(ldd "$multiarch/$name" | awk '$3 ~ /^\// {print $3}')
done
for lib in $(printf '%s\n' "${libs[@]}" | sort -u); do
  case "$(basename "$lib")" in
    *_mesa*|libgallium*|*_dri.so) continue ;;  # the machine's own GL driver, never ours
  esac
  cp -L "$lib" "$stage/lib/$(basename "$lib")"
done
loader=$(readelf -l "$build/bench/panoview_bench" | sed -n 's/.*interpreter: \(.*\)]/\1/p')
cp -L "$loader" "$stage/lib/$(basename "$loader")"
for b in "${benches[@]}"; do
  patchelf --set-interpreter "$root/lib/$(basename "$loader")" --force-rpath --set-rpath '$ORIGIN/../lib' "$stage/bin/$b"
done

{
  echo "built: $(date -u +%FT%TZ) from $(git rev-parse --short HEAD)$(git diff --quiet HEAD || echo '+changes')"
  echo "on: $(. /etc/os-release && echo "$PRETTY_NAME"), $(ldd --version | head -1)"
} > "$stage/BUILD"
out=${BUNDLE_OUT:-$build/gpu-bench.tar.gz}
tar -C "$stage" -czf "$out" .
echo "gpu-bundle: $out ($(du -h "$out" | cut -f1), $(ls "$stage/lib" | wc -l) libraries)"
