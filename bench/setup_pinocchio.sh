#!/usr/bin/env bash
# Installs Pinocchio's PyPI wheel (package `pin`, which ships the C++ headers and shared
# libraries) and the header-only packages its headers need (Eigen and urdfdom_headers, the
# versions the wheel was built against) into a project-local prefix, for the optional
# side-by-side benchmark in bench/. Not part of the main setup: nothing else depends on it.
#
# Usage: bench/setup_pinocchio.sh [target-dir]   (default: <repo>/.deps/pin)
# Result: <target-dir>/cmeel.prefix/{include,lib}; bench/CMakeLists.txt finds it there.
set -euo pipefail

repo_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${1:-${repo_dir}/.deps/pin}"
prefix="${target}/cmeel.prefix"
stamp="${target}/.wbe-pinocchio-stamp"

# Every package pinned (the set pip resolved for pin 4.1.0 in December 2026), so the headers and
# libraries never drift apart between machines.
# libpinocchio 4.1.0 declares cmeel-eigen>=3.4.1 and cmeel-urdfdom-headers only as build extras,
# but its public headers include <Eigen/Core> and <urdf_model/model.h>.
packages=(
  pin==4.1.0 libpinocchio==4.1.0 coal==3.0.3 libcoal==3.0.3 eigenpy==3.13.0
  cmeel==0.62.0 cmeel-boost==1.90.0 cmeel-urdfdom==6.0.0 cmeel-console-bridge==1.0.2.3
  cmeel-tinyxml2==11.0.0 cmeel-assimp==6.0.5 cmeel-octomap==1.10.0 cmeel-qhull==8.0.2.1
  cmeel-zlib==1.3.2
  cmeel-eigen==3.4.1 cmeel-urdfdom-headers==3.0.0
)
wanted="${packages[*]}"

if [[ -f "${stamp}" && "$(cat "${stamp}")" == "${wanted}" ]]; then
  echo "Pinocchio already installed in ${target}"
else
  echo "Installing ${packages[0]} and its C++ dependencies into ${target}"
  rm -rf "${target}"
  # Exactly this set (--no-deps): only the C++ side is used, so numpy, which cmeel-boost's
  # Python part declares, is left out, and nothing floats to a newer version.
  python3 -m pip install --disable-pip-version-check --no-input --quiet --no-deps \
    --target "${target}" "${packages[@]}"
  fresh_install=1
fi

for needed in include/pinocchio/algorithm/rnea.hpp include/boost/version.hpp \
              include/urdfdom_headers/urdf_model/model.h include/eigen3/Eigen/Core \
              lib/libpinocchio_default.so lib/libpinocchio_parsers.so; do
  if [[ ! -e "${prefix}/${needed}" ]]; then
    echo "error: ${prefix}/${needed} is missing after installing ${wanted}" >&2
    exit 1
  fi
done
if [[ "${fresh_install:-0}" == 1 ]]; then
  echo "${wanted}" > "${stamp}"
fi
echo "Pinocchio prefix: ${prefix}"
echo "bench/CMakeLists.txt auto-detects it there; elsewhere pass -DWBE_PINOCCHIO_PREFIX=${prefix}"
