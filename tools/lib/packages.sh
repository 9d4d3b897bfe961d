# Debian 12 packages qrecover needs, and an idempotent installer.
# Sourced by tools/test, tools/demo, tools/vm-run and tools/qrecover-bench.

# Build and unit tests.
QRECOVER_BUILD_PACKAGES=(
  cmake g++ make pkg-config git clang-format
  libeigen3-dev libsystemd-dev libtomlplusplus-dev nlohmann-json3-dev libfuse3-dev
  cyclonedds-dev cyclonedds-tools libgtest-dev libgmock-dev
  tmux python3-matplotlib
  libbenchmark-dev
)
# The fuzz targets (tools/fuzz): libFuzzer comes with clang's compiler-rt.
QRECOVER_FUZZ_PACKAGES=(clang-14 libclang-rt-14-dev)
# tools/qrecover-bench: cyclictest (the kernel's own wake-up latency) and the load generator;
# ddsperf (cyclonedds-tools) and Google Benchmark (libbenchmark-dev) come with the build packages,
# so that tools/test builds qrecover-gbench.
QRECOVER_BENCH_PACKAGES=(rt-tests stress-ng)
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
