#!/usr/bin/env bash
# Builds the real third-party peers the interop tests run against, once per machine, from
# ../shared/peers (beside the checkout) into a cache outside the build tree:
#   YARP 4.0 (yarpserver, fake cameras, fake head)  -> ${PANOVIEW_YARP_PREFIX:-/opt/panoview-peers/yarp}
#   Monado 24 (OpenXR runtime, null compositor)     -> ${PANOVIEW_MONADO_PREFIX:-/opt/panoview-peers/monado}
#   the same with GLX (the window binding's test)  -> ${PANOVIEW_MONADO_GLX_PREFIX:-/opt/panoview-peers/monado-glx}
# The peer's script does nothing when its stamp matches (a second run costs a second).
# Without ../shared this says so and does nothing: the interop tests then skip, saying how
# to supply the peer.
set -euo pipefail
cd "$(dirname "$0")/.."
peers=$(cd .. && pwd)/shared/peers
if [ ! -f "$peers/build-yarp.sh" ]; then
  echo "peers: no $peers/build-yarp.sh: the YARP interop tests will be skipped (set PANOVIEW_YARP_PREFIX to an installed YARP 4.0)"
  exit 0
fi
prefix=${PANOVIEW_YARP_PREFIX:-/opt/panoview-peers/yarp}
echo "peers: YARP 4.0 into $prefix (about 15-17 min on two cores the first time)"
bash "$peers/build-yarp.sh" "$prefix"
if [ -f "$peers/build-monado.sh" ]; then
  mprefix=${PANOVIEW_MONADO_PREFIX:-/opt/panoview-peers/monado}
  # Monado's configure needs udev's headers, which its script does not install.
  if ! dpkg-query -W -f='${Status}' libudev-dev 2>/dev/null | grep -q "install ok installed"; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends libudev-dev ||
      { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends libudev-dev; }
  fi
  echo "peers: Monado OpenXR runtime into $mprefix (about 2-4 min the first time)"
  bash "$peers/build-monado.sh" "$mprefix"
  # The same Monado with GLX and Xlib on: the runtime of the OpenXR window (desktop)
  # binding's test. Its build script, with those two switches turned, from a scratch folder
  # beside links to the same sources.
  gprefix=${PANOVIEW_MONADO_GLX_PREFIX:-/opt/panoview-peers/monado-glx}
  variant=$(mktemp -d)
  sed -e 's/-DXRT_HAVE_OPENGL_GLX=OFF/-DXRT_HAVE_OPENGL_GLX=ON/' -e 's/-DXRT_HAVE_XLIB=OFF/-DXRT_HAVE_XLIB=ON/' \
    "$peers/build-monado.sh" > "$variant/build-monado.sh"
  if grep -q 'XRT_HAVE_OPENGL_GLX=ON' "$variant/build-monado.sh" && grep -q 'XRT_HAVE_XLIB=ON' "$variant/build-monado.sh"; then
    ln -s "$peers/monado-src.tar.gz" "$peers/monado-comp-main.patch" "$variant/"
    echo "peers: Monado with GLX into $gprefix (about 2-4 min the first time)"
    bash "$variant/build-monado.sh" "$gprefix"
  else
    echo "peers: build-monado.sh no longer has the GLX switches: the OpenXR window-binding test will be skipped"
  fi
  rm -rf "$variant"
fi
