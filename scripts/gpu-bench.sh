#!/usr/bin/env bash
# Runs the bundled benchmarks (scripts/gpu-bundle.sh) on a GPU machine, from the root of a
# copy of this repository (shaders, assets and headset profiles are read from it), and
# writes what it found and measured to ${OUT:-build/gpu-results}: machine.txt (the GPU,
# driver, EGL vendor files), renderer.{txt,json}, grid.{txt,json} (the stereo pass through
# the lens grid as on llvmpipe, for comparison), net.{txt,json}, memory.md.
# Sized for a device lease of 15 minutes that also pays for the machine's start: each run
# is cut off by `timeout`, so the whole takes at most 6.5 minutes (probe 60 s, renderer
# 180, grid 45, net 45, memory 60; 60 more if the GLSL retry runs).
#   device: run(command="bash scripts/gpu-bench.sh", carry=["build/gpu-bench.tar.gz"], timeout_s=450)
#   here (a dry run on llvmpipe): bash scripts/gpu-bundle.sh && QUICK=1 bash scripts/gpu-bench.sh
set -uo pipefail  # not -e: one benchmark binary failing must not lose the others' figures
cd "$(dirname "$0")/.."
bundle=${1:-build/gpu-bench.tar.gz}
root=${PANOVIEW_GPU_ROOT:-/tmp/panoview-gpu}  # the path gpu-bundle.sh patched into the binaries
out=${OUT:-build/gpu-results}
min_time=${MIN_TIME:-0.1}
[ "${QUICK:-0}" = 1 ] && min_time=0.01
mkdir -p "$out"
[ -f "$bundle" ] || { echo "gpu-bench: no bundle at $bundle (run scripts/gpu-bundle.sh first)" | tee "$out/machine.txt" >&2; exit 1; }
rm -rf "$root" && mkdir -p "$root" && tar -C "$root" -xzf "$bundle"

# What this machine is, and where its GL driver's EGL vendor library lives.
vendor_lib=$(ls /usr/lib/x86_64-linux-gnu/libEGL_nvidia.so.0 /usr/lib64/libEGL_nvidia.so.0 /usr/lib/libEGL_nvidia.so.0 2>/dev/null | head -1)
[ -n "$vendor_lib" ] || vendor_lib=$(ldconfig -p 2>/dev/null | awk '/libEGL_nvidia.so.0 /{print $NF; exit}')
{
  echo "bundle: $(cat "$root/BUILD" | tr '\n' ' ')"
  echo "date: $(date -u +%FT%TZ)"
  uname -srm
  grep -m1 PRETTY_NAME /etc/os-release 2>/dev/null
  echo "cpus: $(nproc); $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null)"
  grep -m1 MemTotal /proc/meminfo
  if command -v nvidia-smi >/dev/null; then
    nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv
    nvidia-smi --query-gpu=clocks.max.sm,clocks.max.memory,pcie.link.gen.max --format=csv || true
  fi
  echo "device nodes: $(ls /dev/nvidia* /dev/dri/* 2>/dev/null | tr '\n' ' ')"
  echo "EGL vendor library: ${vendor_lib:-none found}"
  echo "EGL vendor files: $(ls /etc/glvnd/egl_vendor.d /usr/share/glvnd/egl_vendor.d 2>/dev/null | tr '\n' ' ')"
} > "$out/machine.txt" 2>&1
cat "$out/machine.txt"

# GLVND finds a vendor through its JSON files; a machine given the library without them
# (some container setups) gets one naming it.
envs=(LD_LIBRARY_PATH="$root/lib"
      PANOVIEW_ASSET_DIR="$PWD/assets" PANOVIEW_SHADER_DIR="$PWD/shaders" PANOVIEW_BENCH_PROFILE_DIR="$PWD/bench/profiles")
if [ -n "$vendor_lib" ] && ! grep -qs nvidia /etc/glvnd/egl_vendor.d/*.json /usr/share/glvnd/egl_vendor.d/*.json; then
  mkdir -p "$root/egl_vendor.d"
  printf '{"file_format_version": "1.0.0", "ICD": {"library_path": "%s"}}\n' "$vendor_lib" > "$root/egl_vendor.d/10_nvidia.json"
  envs+=(__EGL_VENDOR_LIBRARY_DIRS="$root/egl_vendor.d")
  echo "EGL vendor file written for $vendor_lib" | tee -a "$out/machine.txt"
fi
[ -n "${PANOVIEW_EGL_PLATFORM:-}" ] && envs+=(PANOVIEW_EGL_PLATFORM="$PANOVIEW_EGL_PLATFORM")

# `env` sets the bundle's library path for our binaries only: the machine's own tools
# (timeout, tee) must keep the machine's C library.
more=()  # settings for the next run only
bench() {  # seconds name binary args...
  local s=$1 name=$2 bin=$3
  shift 3
  echo "== $name (at most ${s} s) ${more[*]}"
  timeout "$s" env "${envs[@]}" "${more[@]}" "$root/bin/$bin" "$@" > "$out/$name.txt" 2>&1
  local rc=$?
  tail -n 60 "$out/$name.txt"
  [ $rc -eq 0 ] || echo "gpu-bench: $name exited with $rc" | tee -a "$out/machine.txt"
  more=()
}
json() { echo "--benchmark_out=$out/$1.json --benchmark_out_format=json"; }

# The GL context and one renderer first (seconds): a machine whose GL cannot start ends
# here, and one whose driver refuses the SPIR-V programs tries the GLSL sources instead.
bench 60 probe panoview_bench --benchmark_filter='BM_Upload/640|BM_StereoPassHeadset/dk2' --benchmark_min_time=0.01
grep -q 'BM_Upload' "$out/probe.txt" || { echo "gpu-bench: no GL context; see $out/probe.txt"; exit 1; }
# (a benchmark that failed prints ERROR OCCURRED in place of its time)
ran() { grep -Eq "^$1[^ ]* +[0-9]" "$out/probe.txt"; }
if ! ran BM_StereoPassHeadset/dk2; then
  mv "$out/probe.txt" "$out/probe-spirv.txt"
  more=(PANOVIEW_SHADER_BACKEND=glsl)
  bench 60 probe panoview_bench --benchmark_filter='BM_StereoPassHeadset/dk2' --benchmark_min_time=0.01
  ran BM_StereoPassHeadset/dk2 || { echo "gpu-bench: the renderer cannot start; see $out/probe*.txt"; exit 1; }
  envs+=(PANOVIEW_SHADER_BACKEND=glsl)
  echo "gpu-bench: SPIR-V programs failed here (probe-spirv.txt), GLSL sources used" | tee -a "$out/machine.txt"
fi
# Everything but the paired A/B comparisons (a tool for llvmpipe's drift).
bench 180 renderer panoview_bench --benchmark_filter='-BM_Paired' --benchmark_min_time="$min_time" $(json renderer)
# The same stereo passes through the lens grid, the path Auto takes on llvmpipe.
more=(PANOVIEW_STEREO_PATH=grid)
bench 45 grid panoview_bench --benchmark_filter='BM_StereoPassHeadset|BM_StereoPassDk2/' \
  --benchmark_min_time="$min_time" $(json grid)
bench 45 net panoview_bench_net --benchmark_min_time="$min_time" $(json net)
bench 60 memory panoview_bench_memory --frames "${MEMORY_FRAMES:-300}"
mv "$out/memory.txt" "$out/memory.md" 2>/dev/null
echo "gpu-bench: results in $out"
