#!/usr/bin/env bash
# Behaviour check for refactors: runs a fixed set of commands (every subcommand, both
# engines, Parquet, TYDEX, .tir, --report, merge, and the Python calls) and records every
# output, with run-time fields masked, so that two builds can be compared byte for byte.
#
#   scripts/golden.sh record DIR [BRISTLE] [PYTHON]   # run everything, outputs into DIR
#   scripts/golden.sh compare DIR_A DIR_B             # identical, or the files that differ
#
# BRISTLE defaults to target/release/bristle, PYTHON to python3 (an interpreter where the
# package of this checkout is installed: `pip install ./python`; the Python calls are
# skipped, and said so, where it cannot import bristle). Run `record` on the build before a
# change and on the build after it, on the same machine, then `compare`.
#
# Masked: run times and rates (the HTML report's "run time" and "throughput" rows, stderr's
# "in 0.23 s", the sidecars' run_time_s, gpu_kernel_s and points_per_second). Parquet files are compared
# through their contents and metadata (with pyarrow, where PYTHON has it). Everything else,
# stderr included, must be equal.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

mask() {
  # Run-time fields: seconds printed by the run, the report's run-time row.
  sed -E \
    -e 's/ in [0-9.]+(e-?[0-9]+)? s/ in <T> s/g' \
    -e 's/"(run_time_s|gpu_kernel_s|points_per_second)"[[:space:]]*:[[:space:]]*[0-9.eE+-]+/"\1":<T>/g' \
    -e 's/\\"(run_time_s|gpu_kernel_s|points_per_second)\\":[0-9.eE+-]+/\\"\1\\":<T>/g' \
    -e 's#(<td>(run time|throughput|GPU kernel time)</td><td>)[^<]*#\1<T>#g' \
    -e 's/[0-9]+(\.[0-9]+)? (points|cases)\/s/<R> \2\/s/g'
}

record() {
  local out=$1 bin=${2:-$root/target/release/bristle} py=${3:-python3}
  [ -x "$bin" ] || { echo "golden: no binary $bin (cargo build --release)"; exit 2; }
  bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
  rm -rf "$out"
  mkdir -p "$out"
  out=$(cd "$out" && pwd)
  local work
  work=$(mktemp -d)
  trap 'rm -rf "$work"' RETURN
  cd "$work"
  # Inputs.
  "$bin" params >default.toml
  sed -e 's/^shape = .*/shape = "ellipse"/' default.toml >ellipse.toml
  sed -e 's/^chi = .*/chi = 0.0/' default.toml >chi0.toml
  printf 's,sigma\n0,0\n0.1,0.05\n0.3,0.05\n0.5,-0.02\n' >sigma.csv
  printf 's,sx,sy,phi\n0,0,0,0\n0.05,0.02,-0.05,1\n0.2,0.02,-0.05,1\n' >hist.csv
  printf 't,V_r\n0,10\n1,20\n' >vr.csv
  local n=0
  run() {
    # run NAME CMD...: stdout to NAME.out, stderr to NAME.err, exit status to NAME.rc.
    local name=$1
    shift
    n=$((n + 1))
    set +e
    "$@" >"$out/$name.out" 2>"$out/$name.err"
    echo $? >"$out/$name.rc"
    set -e
  }
  local B=$bin
  run solve-json "$B" solve --sx 0.05 --sy -0.05 --engine cpu
  run solve-table "$B" solve --sx 0.05 --sy -0.05 --format table --engine cpu
  run solve-spin "$B" solve --params ellipse.toml --sx 0 --sy -0.02 --phi 3.0 --engine cpu
  run solve-tol "$B" solve --sx 0.1 --sy 0.05 --phi 0.5 --tol 1e-6 --engine cpu
  run solve-noest "$B" solve --sx 0.1 --sy 0.05 --no-estimate --sliding-model algebraic --engine cpu
  run solve-gpu "$B" solve --sx 0.05 --sy -0.05 --phi 0.3 --engine gpu
  run solve-gpu64 "$B" solve --sx 0.05 --sy -0.05 --phi 0.3 --engine gpu --gpu-precision f64
  run solve-bad "$B" solve --sx 0.05 --sy -0.05 --tol 2
  run solve-bad-model "$B" solve --sx 0.05 --sy -0.05 --sliding-model nope
  run field "$B" field --params ellipse.toml --sx 0 --sy -0.02 --phi 3.0 --out field.csv --svg field.svg --engine cpu
  run surface-cpu "$B" surface --sx -0.3:0.3:7 --sy -0.3:0.3:5 --phi 0.21 --out s.csv --plots plots --engine cpu
  run surface-gpu "$B" surface --sx -0.3:0.3:7 --sy -0.3:0.3:5 --phi 0.21 --out sg.csv --engine gpu
  run surface-angles "$B" surface --kappa=-0.2:0.2:5 --alpha-deg=-8:8:5 --gamma-deg 0:30:3 --out k.csv --engine cpu
  run surface-parquet "$B" surface --sx -0.2:0.2:5 --sy -0.1:0.1:3 --out s.parquet --engine cpu
  run surface-tydex "$B" surface --kappa -0.3:0.3:7 --alpha-deg -12:12:5 --tydex tire.tdx --out t.csv --engine cpu
  run surface-report "$B" surface --sx -0.2:0.2:5 --sy -0.2:0.2:5 --out r.csv --report surface.html --engine cpu
  run shard1 "$B" surface --sx -0.3:0.3:9 --sy -0.25:0.25:7 --phi 0.5 --shard 1/3 --out s1.csv --engine cpu
  run shard2 "$B" surface --sx -0.3:0.3:9 --sy -0.25:0.25:7 --phi 0.5 --shard 2/3 --out s2.csv --engine cpu
  run shard3 "$B" surface --sx -0.3:0.3:9 --sy -0.25:0.25:7 --phi 0.5 --shard 3/3 --out s3.csv --engine cpu
  run merge "$B" merge merged.csv s3.csv s1.csv s2.csv
  run tr-all "$B" transient --params chi0.toml --model all --sx -0.21 --distance 0.3 --out step.csv --svg step.svg --engine cpu
  run tr-sine "$B" transient --model nonlinear --sy 0.05 --input sine --wavelength 0.5 --distance 1 --out sine.csv
  run tr-table "$B" transient --model semi-nonlinear --sx 1 --input table --table sigma.csv --distance 0.5 --out t.csv
  run tr-sweep "$B" transient --params chi0.toml --model full-patch --sx 0.05 --input sine --wavelength 0.2:1:3 --out sweep.csv --engine cpu
  run tr-sweep-gpu "$B" transient --params chi0.toml --model full-patch --sx 0.05 --input sine --wavelength 0.2:1:3 --out sweepg.csv --engine gpu
  run tr-batch "$B" transient --params chi0.toml --model full-patch --sy 1 --values 0.02:0.1:3 --distance 0.2 --out batch.csv --engine cpu
  run tr-batch-gpu "$B" transient --params chi0.toml --model full-patch --sy 1 --values 0.02:0.1:3 --distance 0.2 --out batchg.csv --engine gpu
  run tr-combined "$B" transient --model all --sx 0.03 --sy -0.05 --distance 0.2 --out comb.csv --svg comb.svg --engine cpu
  run tr-speed "$B" transient --model linear --sy 0.05 --speed 20 --distance 0.3 --out speed.csv
  run tr-speedtab "$B" transient --model linear --sy 1 --input table --table sigma.csv --table-time --speed-table vr.csv --distance 0.3 --out speedt.csv
  run tr-report "$B" transient --model linear --sx 0.05 --distance 0.3 --out rep.csv --report transient.html
  run gen "$B" transient --model general --sx 0.05 --sy -0.03 --phi 1.5 --distance 0.1 --cells 40 --out g.csv --snapshots 0.05,0.1 --svg g.svg --engine cpu
  run gen-hist "$B" transient --model general --history hist.csv --distance 0.1 --cells 40 --out h.csv --from-steady --engine cpu
  run gen-report "$B" transient --model general --sy -0.1 --phi 2 --distance 0.06 --cells 30 --out gr.csv --report general.html --engine cpu
  run gen-gpu "$B" transient --model general --sx 0.05 --sy -0.03 --phi 1.5 --distance 0.1 --cells 40 --out gg.csv --engine gpu
  run gen-batch "$B" transient --model general --sy 1 --values 0.02:0.1:3 --phi 1 --distance 0.06 --cells 30 --out gb.csv --engine cpu
  run tr-bad "$B" transient --model general --sx 0.05 --cells 3 --out bad.csv
  run tr-bad-input "$B" transient --model linear --sx 0.05 --input nope --out bad.csv
  run char-json "$B" characterize
  run char-table "$B" characterize --format table --svg fit.svg
  run char-tir "$B" characterize --tir tire.tir
  run char-tir52 "$B" characterize --tir tire52.tir --mf 5.2
  run mf-eval "$B" mf-eval --tir tire.tir --kappa -0.2:0.2:5 --alpha-deg 0:10:3 --gamma-deg 0
  run mf-eval52 "$B" mf-eval --tir tire52.tir --kappa -0.2:0.2:5 --alpha-deg 0:10:3
  run params "$B" params
  run help "$B" --help
  run help-transient "$B" transient --help
  run help-surface "$B" surface --help
  # Python.
  if "$py" -c 'import bristle' 2>/dev/null; then
    run python "$py" - <<'EOF'
import numpy as np, bristle
np.set_printoptions(precision=17, threshold=1 << 30)
def show(name, d):
    print("==", name)
    if isinstance(d, dict):
        for k in sorted(d):
            v = d[k]
            print(k, repr(v.tolist() if hasattr(v, "tolist") else v))
    else:
        print(repr(d))
tire = bristle.Tire(shape="ellipse", mu0=0.9)
show("tire", tire.params())
sx, sy = np.meshgrid(np.linspace(-0.3, 0.3, 5), np.linspace(-0.3, 0.3, 4))
show("solve", bristle.solve(tire, sx, sy, phi=1.0, engine="cpu"))
show("solve-scalar", bristle.solve(tire, 0.1, 0.05, engine="cpu", estimate=False))
show("surface", bristle.surface(tire, sx="-0.3:0.3:5", alpha_deg="-10:10:3", engine="cpu"))
show("field", bristle.field(tire, 0.1, 0.05, 0.5, nx=7, ny=5))
axes = bristle._axes("-0.3:0.3:5", None, "0:1:2", None, "-10:10:3", None)
opts = bristle._options("cpu", "f32", None, None, None, None, True, "exact")
show("surface-rows", bristle._bristle.surface(tire, axes, 7, 19, opts))
print("== surface-parquet", bristle._bristle.surface_parquet(tire, axes, 3, 11, "py.parquet", opts))
try:
    show("transient-combined",
         bristle.transient(tire, "semi-nonlinear", sx=0.05, sy=-0.03, distance=0.1))
except Exception as e:
    print("error", type(e).__name__, e)
show("transient", bristle.transient(tire, "nonlinear", sy=0.05, distance=0.2))
show("general", bristle.transient(tire, "general", sy=bristle.Sine(0.05, 0.5), phi=1.0,
                                  snapshots=[0.05], distance=0.06, cells=30))
show("characteristics", bristle.characteristics(tire))
for bad in [dict(tol=2), dict(engine="nope"), dict(panels=0), dict(sliding_model="x")]:
    try:
        bristle.solve(tire, 0.1, 0.05, **bad)
    except Exception as e:
        print("error", type(e).__name__, e)
EOF
  else
    echo "golden: $py cannot import bristle: the Python calls are skipped" | tee "$out/python.skipped"
  fi
  # The files the commands wrote.
  find . -type f | sort | while read -r f; do
    local dst="$out/files/${f#./}"
    mkdir -p "$(dirname "$dst")"
    cp "$f" "$dst"
  done
  cd "$out"
  # Parquet: its rows, schema and metadata as text (the metadata holds the run time).
  if "$py" -c 'import pyarrow' 2>/dev/null; then
    find . -name '*.parquet' | while read -r f; do
      "$py" -c 'import sys, pyarrow.parquet as pq
t = pq.read_table(sys.argv[1])
print(t.schema.remove_metadata())
print({k.decode(): v.decode() for k, v in (t.schema.metadata or {}).items()})
for k, v in t.to_pydict().items():
    print(k, repr(v))' "$f" >"$f.txt" && rm "$f"
    done
  fi
  # Mask the run-time fields in every text output.
  find . -type f \( -name '*.err' -o -name '*.out' -o -name '*.html' -o -name '*.json' -o -name '*.svg' -o -name '*.txt' \) |
    while read -r f; do mask <"$f" >"$f.m" && mv "$f.m" "$f"; done
  echo "golden: $n commands recorded in $out"
}

compare() {
  local a=$1 b=$2
  if diff -r -q "$a" "$b"; then
    echo "golden: identical ($(find "$a" -type f | wc -l) files)"
  else
    echo "golden: outputs differ (diff -r $a $b)"
    exit 1
  fi
}

case "${1:-}" in
record) shift; record "$@" ;;
compare) shift; compare "$@" ;;
*) sed -n '2,16p' "$0"; exit 2 ;;
esac
