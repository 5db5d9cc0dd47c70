#!/usr/bin/env bash
# Runs a test program against the Monado OpenXR runtime (../shared/peers/build-monado.sh,
# built by scripts/peers.sh into ${PANOVIEW_MONADO_PREFIX:-/opt/panoview-peers/monado}), with
# the Khronos validation layer on offer, everything Monado and Mesa write kept in a
# scratch folder. XR_RUNTIME_JSON already set: that runtime is used instead.
# Exit 77 (skipped) with the reason when there is no runtime.
#   with_monado.sh SCRATCH PROGRAM [ARGS...]
set -uo pipefail
scratch=$1
shift
if [ -z "${XR_RUNTIME_JSON:-}" ]; then
  prefix=${PANOVIEW_MONADO_PREFIX:-/opt/panoview-peers/monado}
  if [ ! -f "$prefix/env.sh" ]; then
    echo "SKIPPED: no Monado OpenXR runtime at $prefix: run scripts/peers.sh (needs ../shared/peers beside the" \
         "checkout), set PANOVIEW_MONADO_PREFIX to a built one, or XR_RUNTIME_JSON to an installed runtime's manifest"
    exit 77
  fi
  # shellcheck disable=SC1091
  . "$prefix/env.sh"
fi
mkdir -p "$scratch/config" "$scratch/cache"
export XDG_CONFIG_HOME="$scratch/config" XDG_CACHE_HOME="$scratch/cache"
exec "$@"
