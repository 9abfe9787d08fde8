#!/usr/bin/env bash
# Usage: scripts/check_minimal_build.sh [ROOT]   (as root; not run by CI)
#
# Checks that wbe's core library configures, builds and installs with only Eigen and urdfdom:
# a clean Debian 12 root (debootstrap --variant=minbase, default /work/pkgroot) gets exactly
# build-essential cmake ninja-build pkg-config libeigen3-dev liburdfdom-dev, the source tree
# (git-tracked files, as they are in the work tree) is copied into it, and in it we run
#   cmake -S . -B build -G Ninja -DWBE_BUILD_SIM=OFF -DWBE_BUILD_SERVICE=OFF
#         -DWBE_BUILD_TESTS=OFF -DWBE_BUILD_BENCHMARKS=OFF
#   cmake --build build -j2 && cmake --install build --prefix /tmp/p
# and then build tests/install/consumer (the consumer project) against /tmp/p and run it on
# iCubGenova04 when the models are in .deps (they are copied in; else the run is skipped).
# The root is made once and reused; delete it to start over. See docs/setup.md.
#
# Environment: WBE_CHECK_CA_DIR (default /usr/local/share/ca-certificates) holds extra CA
# certificates copied into the root (a TLS-intercepting proxy needs them);
# WBE_CHECK_MIRROR (default http://deb.debian.org/debian).
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
root="${1:-/work/pkgroot}"
mirror="${WBE_CHECK_MIRROR:-http://deb.debian.org/debian}"
ca_dir="${WBE_CHECK_CA_DIR:-/usr/local/share/ca-certificates}"
packages=(build-essential cmake ninja-build pkg-config libeigen3-dev liburdfdom-dev)

if [[ $(id -u) -ne 0 ]]; then
  echo "check_minimal_build.sh: must run as root (debootstrap, chroot)" >&2
  exit 2
fi
command -v debootstrap >/dev/null || {
  echo "check_minimal_build.sh: needs debootstrap (apt-get install debootstrap)" >&2
  exit 2
}

in_root() { chroot "${root}" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
  LANG=C.UTF-8 DEBIAN_FRONTEND=noninteractive "$@"; }

# 1. The clean root, once.
if [[ ! -e "${root}/.wbe-minbase-done" ]]; then
  debootstrap --variant=minbase bookworm "${root}" "${mirror}"
  touch "${root}/.wbe-minbase-done"
fi
cp /etc/resolv.conf "${root}/etc/resolv.conf"
if compgen -G "${ca_dir}/*.crt" >/dev/null; then
  mkdir -p "${root}/usr/local/share/ca-certificates"
  cp "${ca_dir}"/*.crt "${root}/usr/local/share/ca-certificates/"
fi
mountpoint -q "${root}/proc" || mount -t proc proc "${root}/proc"
trap 'umount "${root}/proc" 2>/dev/null || true' EXIT

# 2. Exactly the packages the core library needs (and their own dependencies).
if [[ ! -e "${root}/.wbe-packages-done" ]]; then
  in_root apt-get update
  in_root apt-get install -y --no-install-recommends ca-certificates
  in_root update-ca-certificates
  in_root apt-get install -y --no-install-recommends "${packages[@]}"
  touch "${root}/.wbe-packages-done"
fi
for absent in libbullet-dev libyaml-cpp-dev cyclonedds-dev libcli11-dev nlohmann-json3-dev \
              libgtest-dev libbenchmark-dev; do
  if in_root dpkg-query -W -f='${Status}' "${absent}" 2>/dev/null | grep -q "ok installed"; then
    echo "check_minimal_build.sh: ${absent} is installed in ${root}: not a minimal root" >&2
    exit 1
  fi
done

# 3. The source tree (tracked files as they are in the work tree, no build/, no .deps).
rm -rf "${root}/src/wbe" "${root}/tmp/p" "${root}/tmp/consumer"
mkdir -p "${root}/src/wbe"
(cd "${src}" && git ls-files -z --cached --others --exclude-standard |
   xargs -0 -I{} sh -c 'test -e "{}" && printf "%s\0" "{}"' |
   tar --null -T - -cf -) | tar -C "${root}/src/wbe" -xf -
urdf_rel=share/iCub/robots/iCubGenova04/model.urdf
model_arg=""
if [[ -f "${src}/.deps/icub-models/${urdf_rel}" ]]; then
  mkdir -p "${root}/src/models/iCubGenova04"
  cp "${src}/.deps/icub-models/${urdf_rel}" "${root}/src/models/iCubGenova04/model.urdf"
  model_arg=/src/models/iCubGenova04/model.urdf
fi

# 4. Configure, build, install the library; build the consumer against the install and run it.
set -x
in_root sh -ec "cd /src/wbe
  cmake -S . -B build -G Ninja -DWBE_BUILD_SIM=OFF -DWBE_BUILD_SERVICE=OFF \
        -DWBE_BUILD_TESTS=OFF -DWBE_BUILD_BENCHMARKS=OFF
  cmake --build build -j2
  cmake --install build --prefix /tmp/p
  cmake -S tests/install/consumer -B /tmp/consumer -G Ninja -DCMAKE_PREFIX_PATH=/tmp/p
  cmake --build /tmp/consumer
  if [ -n '${model_arg}' ]; then /tmp/consumer/wbe_consumer '${model_arg}'; \
  else echo 'no iCubGenova04 model in .deps: consumer built, not run'; fi"
set +x
echo "check_minimal_build.sh: OK (${root}: ${packages[*]})"
