#!/usr/bin/env bash
# Installs Debian's headless-capable Chromium (package `chromium`) for the viewer's browser test
# (tests/view.rs), unless a chromium is already on PATH. Needs root and Debian's package
# registry; where it cannot install, it says so and the test's browser checks skip.
set -uo pipefail
command -v chromium >/dev/null 2>&1 && exit 0
export DEBIAN_FRONTEND=noninteractive
if ! apt-get install -y -q chromium >/dev/null 2>&1; then
  apt-get update -q >/dev/null 2>&1 && apt-get install -y -q chromium >/dev/null 2>&1 \
    || echo "warning: chromium could not be installed; the viewer's browser checks will skip" >&2
fi
exit 0
