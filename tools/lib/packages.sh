# Debian 12 packages qrecover needs, and an idempotent installer.
# Sourced by tools/test, tools/demo, tools/vm-run and tools/qrecover-bench.

# Build and unit tests.
QRECOVER_BUILD_PACKAGES=(
  cmake g++ make pkg-config git clang-format
  libeigen3-dev libsystemd-dev libtomlplusplus-dev nlohmann-json3-dev libfuse3-dev
  cyclonedds-dev cyclonedds-tools libgtest-dev libgmock-dev
  tmux python3-matplotlib
  libbenchmark-dev libpng-dev libcli11-dev
)
# The fuzz targets (tools/fuzz): libFuzzer comes with clang's compiler-rt.
QRECOVER_FUZZ_PACKAGES=(clang-14 libclang-rt-14-dev)
# tools/qrecover-bench: cyclictest (the kernel's own wake-up latency) and the load generator;
# ddsperf (cyclonedds-tools) and Google Benchmark (libbenchmark-dev) come with the build packages,
# so that tools/test builds qrecover-gbench.
QRECOVER_BENCH_PACKAGES=(rt-tests stress-ng)
# The campaign test on a real Slurm (tests/montecarlo/slurm-campaign-test: munged, slurmctld,
# slurmd, sbatch on this machine).
QRECOVER_CAMPAIGN_PACKAGES=(slurm-wlm munge)
# tools/package: dpkg-shlibdeps (dpkg-dev) and file, which CPack's Depends computation runs.
QRECOVER_PACKAGING_PACKAGES=(dpkg-dev file)
# The arm64 cross build (tools/package --arch arm64, tools/test): the cross compiler, the arm64
# -dev packages through multiarch (Eigen, nlohmann-json and CLI11, header-only packages of
# architecture "all", and idlc stay the host's, above) and
# qemu-user for its tests (libpng: the cross tree configures the whole project, qrecover-reach
# too, though it builds only the packaged programs and the arm64 tests). Needs the arm64
# architecture first: ensure_architecture arm64.
QRECOVER_ARM64_PACKAGES=(
  crossbuild-essential-arm64 qemu-user-static
  libsystemd-dev:arm64 libtomlplusplus-dev:arm64 libfuse3-dev:arm64 cyclonedds-dev:arm64
  libgtest-dev:arm64 libgmock-dev:arm64 libpng-dev:arm64
)
# The test VM (tools/vm-run) and what runs inside it.
QRECOVER_VM_PACKAGES=(
  qemu-system-x86 busybox-static cpio kmod systemd
  can-utils iproute2 util-linux
)

# ensure_packages PKG...: installs the missing ones with apt-get (needs root).
ensure_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "qrecover: installing ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then
    echo "qrecover: missing packages and not root: apt-get install ${missing[*]}" >&2
    return 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >/dev/null || return 1
  apt-get install -y -q --no-install-recommends "${missing[@]}" >/dev/null || return 1
}

# ensure_architecture ARCH: lets dpkg install ARCH's packages beside the host's (multiarch); the
# next ensure_packages that misses one of them runs apt-get update and fetches ARCH's lists.
ensure_architecture() {
  dpkg --print-foreign-architectures | grep -qx "$1" && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "qrecover: the $1 architecture is not enabled and not root: dpkg --add-architecture $1" >&2
    return 1
  fi
  echo "qrecover: enabling the $1 architecture (dpkg --add-architecture $1)" >&2
  dpkg --add-architecture "$1"
}
