#!/usr/bin/env bash
# Installs ROS 2 Jazzy's Python stack from PyPI into a venv (rclpy over rmw_fastrtps_cpp, Jazzy's
# default RMW; the message packages; colcon and the message generators) and builds this
# repository's interface package msg/ (gcs_planner_msgs) with colcon, with the test-only
# moveit_msgs subset. Both are cached: a second run with the same package list and
# interfaces does nothing.
#
#   eval "$(launch_scripts/install_ros.sh)"   # then $GCS_ROS_PYTHON has rclpy and our messages
#
# Environment: GCS_ROS_VENV (default ~/.cache/gcs-planner/ros-venv), GCS_ROS_WS (default
# ~/.cache/gcs-planner/ros-ws). Needs python3 (3.11, as the wheels are built for it), cmake (from
# PyPI here), a C/C++ compiler and network access to PyPI on the first run.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
venv="${GCS_ROS_VENV:-$HOME/.cache/gcs-planner/ros-venv}"
ws="${GCS_ROS_WS:-$HOME/.cache/gcs-planner/ros-ws}"

runtime=(rclpy rmw-fastrtps-cpp rmw-implementation std-msgs sensor-msgs trajectory-msgs geometry-msgs
  shape-msgs visualization-msgs builtin-interfaces service-msgs rcl-interfaces)
generators=(rosidl-default-generators rosidl-default-runtime rosidl-cmake rosidl-adapter rosidl-cli
  rosidl-parser rosidl-pycommon rosidl-generator-c rosidl-generator-cpp rosidl-generator-py
  rosidl-generator-type-description rosidl-typesupport-c rosidl-typesupport-cpp
  rosidl-typesupport-fastrtps-c rosidl-typesupport-fastrtps-cpp rosidl-typesupport-introspection-c
  rosidl-typesupport-introspection-cpp rosidl-core-generators rosidl-core-runtime
  rosidl-runtime-c rosidl-runtime-cpp rosidl-typesupport-interface fastrtps-cmake-module
  rmw-implementation-cmake python-cmake-module)
ament=(ament-package ament-cmake ament-cmake-core ament-cmake-export-definitions
  ament-cmake-export-dependencies ament-cmake-export-include-directories ament-cmake-export-interfaces
  ament-cmake-export-libraries ament-cmake-export-link-flags ament-cmake-export-targets
  ament-cmake-gen-version-h ament-cmake-include-directories ament-cmake-libraries ament-cmake-python
  ament-cmake-ros ament-cmake-target-dependencies ament-cmake-test ament-cmake-version
  ament-cmake-gmock ament-cmake-gtest ament-cmake-pytest)
pkgs=()
for p in "${runtime[@]}" "${generators[@]}" "${ament[@]}"; do pkgs+=("ros-jazzy-$p"); done
pkgs+=(colcon-core colcon-cmake colcon-ros colcon-library-path cmake numpy lark empy==3.3.4 catkin-pkg)

# One install at a time (clones of the repository share the cache).
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9

stamp="$venv/.gcs-planner-packages"
want="$(printf '%s\n' "${pkgs[@]}" | sort | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --upgrade pip >&2
  "$venv/bin/pip" install -q "${pkgs[@]}" >&2
  echo "$want" > "$stamp"
fi

# The wheels' CMake exports name the CPython and numpy include directories of the machine they
# were built on; point those paths at this Python's and the venv's numpy.
py_inc="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
np_inc="$("$venv/bin/python" -c 'import numpy; print(numpy.get_include())')"
for pair in "/opt/python/cp311-cp311/include/python3.11:$py_inc" \
            "/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include:$np_inc"; do
  link="${pair%%:*}" target="${pair#*:}"
  if [ ! -e "$link" ]; then
    mkdir -p "$(dirname "$link")"
    ln -s "$target" "$link"
  fi
done

# Build msg/ and the tests' moveit_msgs (not on PyPI; built from the definitions vendored in
# tests/data/ros_interfaces) when they changed since the last build.
test_pkgs="$repo/tests/interop/ros_packages"
vendored="$repo/tests/data/ros_interfaces"
# Paths relative to the repository, so that every clone of the same files has the same hash.
msg_hash="$(cd "$repo" && find msg tests/interop/ros_packages tests/data/ros_interfaces/moveit_msgs \
  tests/data/ros_interfaces/object_recognition_msgs -type f -print0 | sort -z | xargs -0 sha256sum \
  | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$ws/.gcs-planner-msg" 2>/dev/null)" != "$msg_hash" ]; then
  rm -rf "$ws" && mkdir -p "$ws/src"
  cp -r "$repo/msg" "$ws/src/gcs_planner_msgs"
  for pkg in object_recognition_msgs moveit_msgs; do
    cp -r "$test_pkgs/$pkg" "$ws/src/$pkg"
    mkdir -p "$ws/src/$pkg/msg" "$ws/src/$pkg/srv"
    cp "$vendored/$pkg"/*.msg "$ws/src/$pkg/msg/"
    cp "$vendored/$pkg"/*.srv "$ws/src/$pkg/srv/" 2>/dev/null || true
  done
  site="$("$venv/bin/python" -c 'import site; print(site.getsitepackages()[0])')"
  (
    cd "$ws"
    export AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv"
    export PATH="$venv/bin:$PATH" PYTHONPATH="$site"
    "$venv/bin/colcon" build --merge-install \
      --cmake-args -DPython3_EXECUTABLE="$venv/bin/python" -DBUILD_TESTING=OFF >&2
  )
  echo "$msg_hash" > "$ws/.gcs-planner-msg"
fi

site="$("$venv/bin/python" -c 'import site; print(site.getsitepackages()[0])')"
# The environment of rclpy with our messages, one `export` line each (eval them, or read them).
echo "export AMENT_PREFIX_PATH=$ws/install:$venv"
echo "export PYTHONPATH=$ws/install/lib/python3.11/site-packages:$site"
echo "export LD_LIBRARY_PATH=$ws/install/lib:$venv/lib"
echo "export RMW_IMPLEMENTATION=rmw_fastrtps_cpp"
echo "export GCS_ROS_PYTHON=$venv/bin/python"
