#!/usr/bin/env bash
# Copyright 2026 The sensor_placement_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

# Create or update the project environment in <repo>/.venv:
#   1. a virtual environment from a CPython 3.10-3.13 ($PYTHON if set);
#   2. the pinned packages of requirements.txt (ROS 2 Jazzy wheels, solvers, test tools);
#   3. the ROS wheels' CMake exports repaired (they name /opt/python/cpXY-cpXY include dirs
#      of the machine that built them);
#   4. interfaces/sensor_placement_interfaces built with cmake in build/interfaces and
#      installed into the .venv prefix, the same layout the ROS wheels use (and, where the
#      wheels lack it, tf2_msgs/TFMessage from scripts/vendor/tf2_msgs, in build/tf2_msgs);
#   5. this package installed in editable mode.
# Every step is skipped when its inputs are unchanged (stamp files in .venv/.setup-stamps).
# Nothing outside the repository is written, apart from pip's own download cache.

set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${ROOT}/.venv"
STAMPS="${VENV}/.setup-stamps"
IFACE_SRC="${ROOT}/interfaces/sensor_placement_interfaces"

log() { printf '[setup] %s\n' "$*" >&2; }
die() { printf '[setup] error: %s\n' "$*" >&2; exit 1; }

# Succeeds when "$1" runs and is CPython 3.10-3.13 (it must say so: any program that
# exits 0, such as /bin/true, is no Python).
python_ok() {
  [[ "$("$1" -c 'import sys; print("ok" if sys.implementation.name == "cpython" and \
(3, 10) <= sys.version_info[:2] <= (3, 13) else "no")' 2>/dev/null)" == ok ]]
}

# A $PYTHON that is set must work, whether a .venv is to be made or checked against it.
if [[ -n "${PYTHON:-}" ]] && ! python_ok "${PYTHON}"; then
  die "PYTHON=${PYTHON} is not a working Python 3.10-3.13"
fi

pick_python() {
  if [[ -n "${PYTHON:-}" ]]; then
    printf '%s\n' "${PYTHON}"
    return
  fi
  local candidate
  for candidate in python3.11 python3.12 python3.13 python3.10 python3; do
    if command -v "${candidate}" >/dev/null 2>&1 && python_ok "${candidate}"; then
      printf '%s\n' "${candidate}"
      return
    fi
  done
  die 'no Python 3.10-3.13 found; install one or set PYTHON=/path/to/python3.X'
}

# Prints the sha256 of the contents and names of the given files.
hash_files() {
  local file
  for file in "$@"; do
    printf '%s\n' "${file#"${ROOT}"/}"
    cat "${file}"
  done | sha256sum | cut -d' ' -f1
}

stamp_matches() { [[ -f "${STAMPS}/$1" && "$(cat "${STAMPS}/$1")" == "$2" ]]; }
write_stamp() { mkdir -p "${STAMPS}"; printf '%s\n' "$2" > "${STAMPS}/$1"; }

command -v cmake >/dev/null 2>&1 || die 'cmake not found (needed to build the interface package)'
command -v cc >/dev/null 2>&1 || command -v gcc >/dev/null 2>&1 \
  || die 'no C compiler found (cc or gcc)'
command -v c++ >/dev/null 2>&1 || command -v g++ >/dev/null 2>&1 \
  || die 'no C++ compiler found (c++ or g++)'

# Succeeds when "$1" (a venv's interpreter) has pip: Debian and Ubuntu ship venv's ensurepip
# apart (python3-venv), and without it `python3 -m venv` fails after creating bin/python.
venv_has_pip() { "$1" -c 'import pip' >/dev/null 2>&1; }

# 1. The virtual environment.
if [[ -x "${VENV}/bin/python" ]] && python_ok "${VENV}/bin/python" \
    && venv_has_pip "${VENV}/bin/python"; then
  if [[ -n "${PYTHON:-}" ]]; then
    want="$("${PYTHON}" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
    have="$("${VENV}/bin/python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
    [[ "${want}" == "${have}" ]] \
      || die ".venv uses Python ${have} but PYTHON is ${want}; run 'make distclean' first"
  fi
else
  [[ -e "${VENV}" ]] && { log 'removing a broken .venv'; rm -rf "${VENV}"; }
  python="$(pick_python)"
  log "creating .venv with $("${python}" --version 2>&1) (${python})"
  if ! "${python}" -m venv "${VENV}" || ! venv_has_pip "${VENV}/bin/python"; then
    # Leave no .venv without pip behind: the next run would take it for a working one.
    rm -rf "${VENV}"
    version="$("${python}" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
    die "${python} could not create a virtual environment with pip (Debian/Ubuntu: \
install python${version}-venv)"
  fi
fi
VPY="${VENV}/bin/python"
PYVER="$("${VPY}" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
SITE="$("${VPY}" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"

# 2. Pinned packages.
req_hash="$(hash_files "${ROOT}/requirements.txt")-py${PYVER}"
if ! stamp_matches requirements "${req_hash}"; then
  log 'installing pinned packages from requirements.txt (about a minute on first run)'
  "${VPY}" -m pip install --disable-pip-version-check --quiet -r "${ROOT}/requirements.txt"
  write_stamp requirements "${req_hash}"
  # (The tf2_msgs stamp stays: it tells step 4 that tf2_msgs is the vendored build, which
  # its hash, carrying req_hash, now rebuilds; without it the old build, still importable,
  # would pass for an environment's own tf2_msgs and stay built against the old wheels.)
  rm -f "${STAMPS}/interfaces" "${STAMPS}/package"
fi

# 3. Repair the include directories the ROS wheels' CMake exports name: they point at the
# wheel builder's /opt/python/cpXY-cpXY tree; use this interpreter's and numpy's instead.
"${VPY}" - "${VENV}" <<'PYEOF'
import glob
import os
import re
import sys
import sysconfig

import numpy

venv = sys.argv[1]
python_include = sysconfig.get_paths()['include']
numpy_include = numpy.get_include()
bogus_numpy = re.compile(
    r'/opt/python/cp3\d+-cp3\d+[^";]*/site-packages/numpy/(?:_?core/)?include')
bogus_python = re.compile(r'/opt/python/cp3\d+-cp3\d+/include/python3\.\d+t?')
for path in glob.glob(os.path.join(venv, 'share', '*', 'cmake', '*.cmake')):
    with open(path, encoding='utf-8') as handle:
        text = handle.read()
    if '/opt/python/' not in text:
        continue
    fixed = bogus_python.sub(python_include, bogus_numpy.sub(numpy_include, text))
    if fixed != text:
        with open(path, 'w', encoding='utf-8') as handle:
            handle.write(fixed)
        print('[setup] repaired include paths in', os.path.relpath(path, venv), file=sys.stderr)
PYEOF

# The wheels' import hook (ros_wheels_bootstrapper.pth) puts <prefix>/lib on LD_LIBRARY_PATH,
# which is where the interface libraries get installed. This .pth adds the prefix to
# AMENT_PREFIX_PATH so ament_index finds the packages installed here without sourcing anything.
AMENT_PTH="${SITE}/sensor_placement_ament_prefix.pth"
AMENT_PTH_LINE="import os, sys; _p = os.environ.get('AMENT_PREFIX_PATH', ''); \
sys.prefix in _p.split(os.pathsep) or os.environ.__setitem__('AMENT_PREFIX_PATH', \
os.pathsep.join(x for x in (sys.prefix, _p) if x)); del _p"
if [[ ! -f "${AMENT_PTH}" || "$(cat "${AMENT_PTH}")" != "${AMENT_PTH_LINE}" ]]; then
  printf '%s\n' "${AMENT_PTH_LINE}" > "${AMENT_PTH}"
fi

# 4. Interface packages, built with cmake and installed into the venv prefix:
#    build_interfaces NAME SOURCE_DIR STAMP IMPORT_CHECK
build_interfaces() {
  local name="$1" source="$2" stamp="$3" check="$4"
  local build="${ROOT}/build/${stamp}" files hash jobs old_manifest installed
  mapfile -t files < <(find "${source}" -type f | LC_ALL=C sort)
  hash="$(hash_files "${files[@]}")-${req_hash}-$(cmake --version | head -n1)"
  stamp_matches "${stamp}" "${hash}" && return 0
  log "building ${name} (cmake, build/${stamp})"
  mkdir -p "${ROOT}/build"
  old_manifest="${ROOT}/build/${stamp}-manifest.previous"
  if [[ -f "${build}/install_manifest.txt" ]]; then
    mv -f "${build}/install_manifest.txt" "${old_manifest}"
  fi
  # Always a fresh build tree: rosidl installs its output directories whole, so files
  # generated for a removed interface would survive an incremental build.
  rm -rf "${build}"
  jobs="$(nproc 2>/dev/null || echo 2)"
  (
    export AMENT_PREFIX_PATH="${VENV}"
    export CMAKE_PREFIX_PATH="${VENV}"
    export PATH="${VENV}/bin:${PATH}"
    cmake -S "${source}" -B "${build}" \
      -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_INSTALL_PREFIX="${VENV}" \
      -DCMAKE_PREFIX_PATH="${VENV}" \
      -DPython3_EXECUTABLE="${VPY}" \
      -DPython3_FIND_VIRTUALENV=ONLY \
      -DBUILD_TESTING=OFF \
      > "${ROOT}/build/${stamp}-configure.log" 2>&1 \
      || { cat "${ROOT}/build/${stamp}-configure.log" >&2; exit 1; }
    cmake --build "${build}" --parallel "${jobs}" \
      > "${ROOT}/build/${stamp}-build.log" 2>&1 \
      || { tail -n 80 "${ROOT}/build/${stamp}-build.log" >&2; exit 1; }
    cmake --install "${build}" > "${ROOT}/build/${stamp}-install.log" 2>&1 \
      || { cat "${ROOT}/build/${stamp}-install.log" >&2; exit 1; }
  )
  # Remove what an earlier build installed and this one did not (renamed interfaces);
  # done after the new install so the package never disappears from .venv meanwhile.
  if [[ -f "${old_manifest}" ]]; then
    while IFS= read -r installed; do
      if [[ "${installed}" == "${VENV}/"* ]] && \
        ! grep -qxF -- "${installed}" "${build}/install_manifest.txt"; then
        rm -f "${installed}"
      fi
    done < "${old_manifest}"
    rm -f "${old_manifest}"
  fi
  "${VPY}" -c "${check}" || die "${name} was built but does not import"
  write_stamp "${stamp}" "${hash}"
}

# tf2_msgs (TFMessage, for /tf_static) has no PyPI wheel: build its one message from
# scripts/vendor/tf2_msgs unless the environment already has the real package.
if [[ -f "${STAMPS}/tf2_msgs" ]] || \
    ! "${VPY}" -c 'import tf2_msgs.msg' >/dev/null 2>&1; then
  build_interfaces tf2_msgs "${ROOT}/scripts/vendor/tf2_msgs" tf2_msgs \
    'from tf2_msgs.msg import TFMessage'
fi
build_interfaces sensor_placement_interfaces "${IFACE_SRC}" interfaces \
  'from sensor_placement_interfaces.srv import ComputePlacement'

# 5. This package, editable: code changes need no reinstall. Editable wheels carry no data
# files, so the ament index marker is copied and package.xml, config/ and launch/ are linked
# into <prefix>/share/sensor_placement_ros, as `colcon build --symlink-install` would do.
pkg_hash="$(hash_files "${ROOT}/setup.py" "${ROOT}/setup.cfg")-${req_hash}"
if ! stamp_matches package "${pkg_hash}"; then
  log 'installing sensor_placement_ros (editable)'
  "${VPY}" -m pip install --disable-pip-version-check --quiet --no-deps \
    --no-build-isolation --use-pep517 -e "${ROOT}"
  write_stamp package "${pkg_hash}"
fi
mkdir -p "${VENV}/share/ament_index/resource_index/packages" \
  "${VENV}/share/sensor_placement_ros"
cp -f "${ROOT}/resource/sensor_placement_ros" \
  "${VENV}/share/ament_index/resource_index/packages/sensor_placement_ros"
for entry in package.xml config launch; do
  if [[ -e "${ROOT}/${entry}" ]]; then
    ln -sfn "${ROOT}/${entry}" "${VENV}/share/sensor_placement_ros/${entry}"
  else
    rm -f "${VENV}/share/sensor_placement_ros/${entry}"
  fi
done

log "ready: ${VPY} (Python ${PYVER})"
