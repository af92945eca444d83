#!/usr/bin/env bash
# Installs the independent ROS 2 interop client's dependencies: a venv with Eclipse Cyclone DDS's
# Python binding (its wheel ships the Cyclone DDS C library, so nothing else is needed).
# Idempotent. The venv's python path is printed on the last line.
#   GCS_INTEROP_VENV  venv directory (default: $HOME/.cache/gcs-planner/interop-venv)
#   PYTHON            interpreter to create it with (default: python3)
set -euo pipefail

CYCLONEDDS_VERSION="11.0.1"
VENV="${GCS_INTEROP_VENV:-${HOME}/.cache/gcs-planner/interop-venv}"
PY="${PYTHON:-python3}"
VPY="${VENV}/bin/python"

if [ ! -x "${VPY}" ]; then
    echo "install_interop_deps: creating venv ${VENV}" >&2
    mkdir -p "$(dirname "${VENV}")"
    "${PY}" -m venv "${VENV}"
fi

have="$("${VPY}" -c 'import importlib.metadata as m; print(m.version("cyclonedds"))' 2>/dev/null || true)"
if [ "${have}" != "${CYCLONEDDS_VERSION}" ]; then
    echo "install_interop_deps: installing cyclonedds==${CYCLONEDDS_VERSION} (found: ${have:-none})" >&2
    "${VPY}" -m pip install --disable-pip-version-check --quiet "cyclonedds==${CYCLONEDDS_VERSION}" >&2
fi

# Check the import works (the wheel's bundled libddsc must load).
"${VPY}" -c 'import cyclonedds.domain, cyclonedds.idl' >&2 || {
    echo "install_interop_deps: cyclonedds installed but does not import" >&2
    exit 1
}
echo "${VPY}"
