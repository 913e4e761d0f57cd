#!/usr/bin/env bash
# The GPU benchmark for a machine with a hardware GPU, in two steps (the device machines
# reach no network: nothing is built or downloaded there).
#
#   scripts/gpu-bench.sh prepare   # here: build the binaries, fetch the Vulkan loaders
#   scripts/gpu-bench.sh run       # there, from the repository root, with .gl and
#                                  # .gpubench carried along
#
# `prepare` builds (release) the command line, the example gpu_workloads and the GPU-vs-CPU
# test binaries (tests/gpu.rs, tests/general_gpu.rs) into .gpubench/, and downloads the
# Vulkan/EGL loader packages into .gl/ (both ignored by git through .git/info/exclude).
# `run` unpacks the loaders, lists the adapters, runs the GPU-vs-CPU tests on the hardware
# adapter (BRISTLE_REQUIRE_GPU=1), times the steady kernel on the four workloads of
# examples/gpu_workloads.rs (lane efficiency, kernel time from timestamps, points/s; f32,
# f32 with the error estimate, then f64 where the adapter has it) and the transient batches (full patch, general; GPU and
# CPU case-steps/s), and prints one table (also written to $OUT/gpu-bench.txt when $OUT is
# set). Meant to finish in under five minutes on an H100.
set -euo pipefail
cd "$(dirname "$0")/.."

case "${1:-}" in
prepare)
  mkdir -p .gpubench
  grep -qx '/.gpubench/' .git/info/exclude 2>/dev/null || echo '/.gpubench/' >>.git/info/exclude
  grep -qx '/.gl/' .git/info/exclude 2>/dev/null || echo '/.gl/' >>.git/info/exclude
  cargo build --release --locked --bin bristle --example gpu_workloads
  cp target/release/bristle target/release/examples/gpu_workloads .gpubench/
  # The test binaries (their names carry a hash: ask cargo).
  for t in gpu general_gpu; do
    exe=$(cargo test --release --locked --no-run --test "$t" --message-format=json 2>/dev/null |
      python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["kind"] == ["test"]:
        print(m["executable"])')
    cp "$exe" ".gpubench/test-$t"
  done
  strip .gpubench/* 2>/dev/null || true
  if ! ls .gl/*.deb >/dev/null 2>&1; then
    mkdir -p .gl /tmp/amd64/partial
    o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
    # shellcheck disable=SC2086
    apt-get $o update -qq
    # shellcheck disable=SC2086
    (cd .gl && apt-get $o download libvulkan1 libegl1 libglvnd0 libopengl0 libgl1 libglx0 libgles2)
  fi
  du -sh .gpubench .gl
  echo "prepared: run 'bash scripts/gpu-bench.sh run' on the device with carry [.gl, .gpubench]"
  ;;
run)
  out=${OUT:-/tmp}/gpu-bench.txt
  for f in .gl/*.deb; do dpkg -x "$f" /; done
  ldconfig
  if [ -f /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json ]; then
    export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  fi
  export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
  # The tests read their data files from the checkout they were built in.
  built_in=$(command -v strings >/dev/null && strings .gpubench/test-gpu | grep -m1 -o '/[^ ]*/tests/data' | sed 's|/tests/data$||' || true)
  if [ -n "$built_in" ] && [ ! -e "$built_in" ]; then
    mkdir -p "$(dirname "$built_in")" && ln -s "$PWD" "$built_in"
  fi
  {
    echo "== adapters"
    nvidia-smi --query-gpu=name,driver_version --format=csv,noheader 2>/dev/null || true
    .gpubench/bristle info
    echo "== GPU vs CPU tests (hardware adapter required)"
    BRISTLE_REQUIRE_GPU=1 timeout 120 .gpubench/test-gpu --test-threads 4 2>&1 | grep -E '^test |test result|points' || echo "tests/gpu.rs: FAILED or timed out"
    BRISTLE_REQUIRE_GPU=1 timeout 90 .gpubench/test-general_gpu 2>&1 | grep -E '^test |test result' || echo "tests/general_gpu.rs: FAILED or timed out"
    echo "== steady kernel, f32, and the transient batches"
    timeout 90 .gpubench/gpu_workloads --repeat 5 --transient
    echo "== steady kernel, f32, with the error estimate's companion dispatches (the default)"
    timeout 60 .gpubench/gpu_workloads --repeat 3 --estimate
    echo "== steady kernel, f64"
    timeout 60 .gpubench/gpu_workloads --f64 --repeat 3 || echo "(no f64 on this adapter)"
  } 2>&1 | grep -v 'XDG_RUNTIME_DIR' | tee "$out"
  ;;
*)
  echo "usage: scripts/gpu-bench.sh prepare | run" >&2
  exit 2
  ;;
esac
