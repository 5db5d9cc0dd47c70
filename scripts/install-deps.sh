#!/usr/bin/env bash
# Installs every Debian 12 package panoview needs to build, run and test.
# Idempotent: packages already present are skipped, so a second run costs seconds.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # headless GL: Mesa's EGL (surfaceless) + llvmpipe, libepoxy as the loader
  libegl-dev libegl-mesa0 libgl1-mesa-dri libepoxy-dev
  # windows (GLFW; X11 and Xrandr headers for its native access, the OpenXR GLX binding), and
  # Xvfb so windowed runs are tested without a display
  libglfw3-dev libx11-dev libxrandr-dev xvfb xauth
  # head tracking: OpenHMD (a real DK2 or its null device)
  libopenhmd-dev
  # today's headsets: the OpenXR loader and headers (the runtime is the user's: docs/openxr.md),
  # and the Khronos validation layer (--xr-validation)
  libopenxr-dev libopenxr-loader1 openxr-layer-corevalidation
  # maths
  libeigen3-dev
  # images, camera model and calibration files (only the OpenCV modules we use)
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev libopencv-videoio-dev
  # the simulated robot's scene: real photographs (OpenCV's samples) and glTF/OBJ loading
  opencv-doc libassimp-dev
  # shader compiler: shaderc links statically with Debian's glslang/SPIRV-Tools
  libshaderc-dev glslc glslang-dev glslang-tools spirv-tools
  # command line, configs, logs
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  # network: sockets (standalone Asio) and JPEG (libjpeg-turbo's TurboJPEG API)
  libasio-dev libturbojpeg0-dev
  # forward error correction of frame fragments (Cauchy Reed-Solomon over GF(256))
  libcm256cc-dev
  # range images on the wire (deflated)
  zlib1g-dev
  # the evaluation's plots (panoview eval)
  gnuplot-nox
  # tests and benchmarks; clang for the libFuzzer target of the packet decoder
  libgtest-dev libgmock-dev libbenchmark-dev clang libclang-rt-14-dev
  # the benchmarks bundled with their libraries for a GPU machine (scripts/gpu-bundle.sh)
  patchelf
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
