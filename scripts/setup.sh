#!/usr/bin/env bash
# One-time setup for wbe on Debian 12 (bookworm). Safe to run again: it does nothing that is
# already done.
#
#   1. Debian packages (compiler, CMake, Ninja, Eigen, urdfdom, Bullet, Cyclone DDS, GoogleTest,
#      Google Benchmark, yaml-cpp, nlohmann-json, CLI11, Python) through apt-get. Needs root:
#      run as root, or as a user who can sudo.
#   2. The official iCub robot models, icub-models==3.2.0 from PyPI, into the project-local
#      prefix .deps/icub-models (pip --target: the system Python is not touched).
#   3. The Python DDS client package, cyclonedds==11.0.1 from PyPI, into .deps/python.
#   4. The independent MCAP/rosbag2 readers and writers for the tests (mcap, mcap-ros2-support,
#      rosbags and what they need, pinned) from PyPI, into .deps/python-mcap.
#
# Environment: WBE_SKIP_APT=1 skips step 1; PYTHON selects the interpreter for step 2.
# See docs/setup.md.
set -euo pipefail

readonly ICUB_MODELS_VERSION="3.2.0"
readonly ROOT_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
readonly DEPS_DIR="${ROOT_DIR}/.deps"
readonly ICUB_DIR="${DEPS_DIR}/icub-models"

readonly APT_PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev liburdfdom-dev libtinyxml-dev libbullet-dev
  cyclonedds-dev cyclonedds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libsimdjson-dev libzstd-dev liblz4-dev zlib1g-dev libssl-dev openssl
  clang-14 libclang-rt-14-dev libfuzzer-14-dev valgrind
  python3 python3-pip python3-venv python3-matplotlib python3-yaml
)

log() { printf 'setup: %s\n' "$*"; }
die() {
  printf 'setup: error: %s\n' "$*" >&2
  exit 1
}

# --- 1. Debian packages -------------------------------------------------------------------
missing_packages() {
  local pkg status
  for pkg in "${APT_PACKAGES[@]}"; do
    status="$(dpkg-query -W -f='${db:Status-Status}' "${pkg}" 2>/dev/null || true)"
    if [[ "${status}" != "installed" ]]; then
      printf '%s\n' "${pkg}"
    fi
  done
}

install_apt_packages() {
  if [[ "${WBE_SKIP_APT:-0}" == "1" ]]; then
    log "WBE_SKIP_APT=1: not checking Debian packages"
    return
  fi
  command -v dpkg-query >/dev/null || die "dpkg-query not found: this script is for Debian 12"
  if [[ -r /etc/os-release ]]; then
    # shellcheck disable=SC1091
    local id version
    id="$(. /etc/os-release && printf '%s' "${ID:-}")"
    version="$(. /etc/os-release && printf '%s' "${VERSION_ID:-}")"
    if [[ "${id}" != "debian" || "${version}" != "12" ]]; then
      log "warning: written for Debian 12, this is ${id} ${version}; trying anyway"
    fi
  fi

  local missing
  mapfile -t missing < <(missing_packages)
  if ((${#missing[@]} == 0)); then
    log "Debian packages: all ${#APT_PACKAGES[@]} installed"
    return
  fi
  log "Debian packages to install (${#missing[@]}): ${missing[*]}"

  local -a as_root=()
  if ((EUID != 0)); then
    command -v sudo >/dev/null ||
      die "not root and sudo is not installed: run this script as root (e.g. su -c $0)"
    as_root=(sudo)
  fi
  local -a apt_opts=(-y -qq -o Dpkg::Use-Pty=0)
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq ||
    die "apt-get update failed (network? /etc/apt/sources.list?)"
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install "${apt_opts[@]}" --no-install-recommends "${missing[@]}" ||
    die "apt-get install failed for: ${missing[*]}"

  mapfile -t missing < <(missing_packages)
  ((${#missing[@]} == 0)) || die "still not installed after apt-get: ${missing[*]}"
  log "Debian packages: installed"
}

# --- pip into a private prefix (steps 2 and 3) ----------------------------------------------
# pip_install_into DEST SPEC CHECK [PIP_ARG...]: installs SPEC (no dependencies: each package
# here needs only itself) into DEST. It goes into DEST.partial first and is moved into place only
# after `CHECK DEST.partial` passes, so an interrupted download never leaves a half-filled
# prefix that looks installed. --target also bypasses PEP 668's "externally managed" refusal of
# Debian's pip (23.0.1): nothing goes into the system Python. Under sudo the prefix is left to
# the user who asked for it.
pip_install_into() {
  local dest="$1" spec="$2" check="$3"
  shift 3
  local python="${PYTHON:-python3}"
  command -v "${python}" >/dev/null || die "${python} not found (python3 is installed in step 1)"
  "${python}" -m pip --version >/dev/null 2>&1 ||
    die "'${python} -m pip' does not work: install python3-pip"
  mkdir -p "${DEPS_DIR}"
  local scratch="${dest}.partial"
  rm -rf "${scratch}"
  PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INPUT=1 "${python}" -m pip install \
    --quiet --no-cache-dir --no-compile --no-deps --root-user-action=ignore \
    "$@" --target "${scratch}" "${spec}" ||
    die "pip could not install ${spec} (network? PyPI?)"
  "${check}" "${scratch}"
  rm -rf "${dest}"
  mv "${scratch}" "${dest}"
  if ((EUID == 0)) && [[ -n "${SUDO_UID:-}" && -n "${SUDO_GID:-}" ]]; then
    chown -R "${SUDO_UID}:${SUDO_GID}" "${DEPS_DIR}"
  fi
}

# --- 2. iCub models from PyPI -------------------------------------------------------------
icub_models_present() {
  [[ -d "${ICUB_DIR}/icub_models-${ICUB_MODELS_VERSION}.dist-info" &&
    -f "${ICUB_DIR}/share/iCub/robots/iCubGenova04/model.urdf" ]]
}

check_icub_models_scratch() {
  [[ -f "$1/share/iCub/robots/iCubGenova04/model.urdf" ]] ||
    die "icub-models ${ICUB_MODELS_VERSION} installed, but $1/share/iCub/robots/iCubGenova04/model.urdf is missing"
}

install_icub_models() {
  if icub_models_present; then
    log "icub-models ${ICUB_MODELS_VERSION}: present in ${ICUB_DIR}"
    return
  fi
  log "icub-models ${ICUB_MODELS_VERSION}: installing into ${ICUB_DIR} (about 56 MB)"
  pip_install_into "${ICUB_DIR}" "icub-models==${ICUB_MODELS_VERSION}" check_icub_models_scratch
  icub_models_present || die "icub-models ${ICUB_MODELS_VERSION}: not found in ${ICUB_DIR} after install"
  log "icub-models ${ICUB_MODELS_VERSION}: installed, robots in ${ICUB_DIR}/share/iCub/robots"
}

# --- 3. The Python DDS client (docs/examples, tests/dds) from PyPI ---------------------------
# cyclonedds==11.0.1 (its wheel carries its own Cyclone library, which interoperates with
# Debian's 0.10.2) into .deps/python; tests/dds puts that on PYTHONPATH.
readonly CYCLONEDDS_PY_VERSION="11.0.1"
readonly PYDDS_DIR="${DEPS_DIR}/python"

cyclonedds_py_present() {
  [[ -d "${PYDDS_DIR}/cyclonedds-${CYCLONEDDS_PY_VERSION}.dist-info" &&
    -f "${PYDDS_DIR}/cyclonedds/__init__.py" ]]
}

check_cyclonedds_scratch() {
  PYTHONPATH="$1" "${PYTHON:-python3}" -c "import cyclonedds.domain" ||
    die "cyclonedds ${CYCLONEDDS_PY_VERSION} installed into $1 but does not import"
}

install_cyclonedds_py() {
  if cyclonedds_py_present; then
    log "cyclonedds ${CYCLONEDDS_PY_VERSION} (Python): present in ${PYDDS_DIR}"
    return
  fi
  log "cyclonedds ${CYCLONEDDS_PY_VERSION} (Python): installing into ${PYDDS_DIR}"
  # --only-binary: the wheel carries its own Cyclone library; never build from source. No
  # dependencies: its one, rich-click, serves the package's own command-line tool only.
  pip_install_into "${PYDDS_DIR}" "cyclonedds==${CYCLONEDDS_PY_VERSION}" check_cyclonedds_scratch \
    --only-binary=:all:
  cyclonedds_py_present || die "cyclonedds ${CYCLONEDDS_PY_VERSION}: not found in ${PYDDS_DIR} after install"
  log "cyclonedds ${CYCLONEDDS_PY_VERSION} (Python): installed in ${PYDDS_DIR}"
}

# --- 4. MCAP and rosbag2 readers/writers for the tests (tests/mcap) from PyPI -----------------
# Pinned, with their dependencies pinned too, into their own prefix .deps/python-mcap (so that
# replacing it never touches the DDS client's .deps/python); wheels only.
readonly PYMCAP_DIR="${DEPS_DIR}/python-mcap"
readonly PYMCAP_SPECS=(
  mcap==1.6.0 mcap-ros2-support==0.6.0 rosbags==0.11.9
  lz4==4.4.5 zstandard==0.26.0 backports-zstd==1.9.0 numpy==2.4.6 ruamel.yaml==0.19.1
  apsw==3.55.0.0 typing-extensions==4.16.0
)

pymcap_present() {
  [[ -d "${PYMCAP_DIR}/mcap-1.6.0.dist-info" && -d "${PYMCAP_DIR}/rosbags-0.11.9.dist-info" &&
    -d "${PYMCAP_DIR}/mcap_ros2_support-0.6.0.dist-info" ]]
}

check_pymcap_scratch() {
  PYTHONPATH="$1" "${PYTHON:-python3}" -c \
    "import mcap.reader, mcap_ros2.decoder, mcap_ros2.writer, rosbags.rosbag2, rosbags.typesys" ||
    die "mcap/rosbags installed into $1 but do not import"
}

install_pymcap() {
  if pymcap_present; then
    log "mcap, mcap-ros2-support, rosbags (Python): present in ${PYMCAP_DIR}"
    return
  fi
  log "mcap, mcap-ros2-support, rosbags (Python): installing into ${PYMCAP_DIR}"
  # The first spec is pip_install_into's; the rest follow as arguments. --no-deps holds: every
  # dependency is in the list.
  pip_install_into "${PYMCAP_DIR}" "${PYMCAP_SPECS[0]}" check_pymcap_scratch --only-binary=:all: \
    "${PYMCAP_SPECS[@]:1}"
  pymcap_present || die "mcap/rosbags: not found in ${PYMCAP_DIR} after install"
  log "mcap, mcap-ros2-support, rosbags (Python): installed in ${PYMCAP_DIR}"
}

install_apt_packages
install_icub_models
install_cyclonedds_py
install_pymcap
log "done"
