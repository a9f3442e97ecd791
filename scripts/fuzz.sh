#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`, clang) and runs each one for SECONDS (default 150),
# one target at a time on one core, seeded with the files of ../shared/data (copied into the
# build folder, never into the repository). Crashing inputs land in build/fuzz/run/findings/<t>/;
# each one found is fixed and kept as a regression test in tests/formats/test_fuzz_regressions.cpp.
#   scripts/fuzz.sh [SECONDS [TARGET...]]     TARGET: npy npz trc storage openpose
# Needs `scripts/install-deps.sh --fuzz` (clang, libclang-rt-14-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-150}
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then targets=(npy npz trc storage openpose); fi
shared=${MBK_SHARED_DATA:-../shared/data}

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "${MBK_FUZZ_JOBS:-2}"

run=build/fuzz/run
for t in "${targets[@]}"; do
  corpus=$run/corpus/$t seeds=$run/seeds/$t findings=$run/findings/$t
  mkdir -p "$corpus" "$seeds" "$findings"
  max_len=65536 dict=""
  if [[ -d $shared ]]; then
    # Seeds keep their path in their name (several shared files share a base name).
    seed_files() { find "$shared" "$@" | while read -r f; do cp -f "$f" "$seeds/$(echo "${f#"$shared"/}" | tr / _)"; done; }
    case $t in
      npy) seed_files -name '*.npy'; max_len=4096 ;;
      npz)
        max_len=16384
        # No .npz in the shared data: pack its .npy files the two ways NumPy does.
        /usr/bin/python3 - "$seeds" "$shared" <<'PY' || echo "fuzz.sh: numpy missing, npz starts unseeded"
import glob, os, sys
import numpy as np
out, shared = sys.argv[1], sys.argv[2]
arrays = {os.path.basename(os.path.dirname(p)) + "_" + os.path.basename(p)[:-4]: np.load(p)
          for p in sorted(glob.glob(os.path.join(shared, "**", "*.npy"), recursive=True))[:4]}
np.savez(os.path.join(out, "stored.npz"), **arrays)
np.savez_compressed(os.path.join(out, "deflated.npz"), **arrays)
PY
        ;;
      trc) seed_files -name '*.trc' -size -200k; max_len=32768 dict=fuzz/trc.dict ;;
      storage) seed_files \( -name '*.mot' -o -name '*.sto' \) -size -200k; max_len=32768 dict=fuzz/storage.dict ;;
      openpose) seed_files -path '*pose*' -name '*.000[0-4].json'; max_len=8192 dict=fuzz/json.dict ;;
      *) echo "fuzz.sh: unknown target $t" >&2; exit 2 ;;
    esac
  fi
  echo "=== fuzz_$t: $seconds s, seeds $(ls "$seeds" | wc -l) ==="
  args=(-max_total_time="$seconds" -max_len="$max_len" -artifact_prefix="$findings/" -print_final_stats=1 -timeout=10
        -rss_limit_mb=2048)
  [[ -n $dict ]] && args+=(-dict="$dict")
  build/fuzz/fuzz/fuzz_"$t" "${args[@]}" "$corpus" "$seeds" 2>&1 | grep -E "stat::number_of_executed_units|stat::peak_rss|Done|ERROR|finding|SUMMARY|artifact" || true
  echo "findings: $(ls "$findings" | wc -l) in $findings"
done
