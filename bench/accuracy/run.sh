#!/usr/bin/env bash
# The accuracy study of issue 11: `mbk synth` + `mbk pipeline` over tasks x pixel-noise levels x
# seeds, then summarise.py writes the tables of docs/accuracy.md from the accuracy.json files.
#   bench/accuracy/run.sh [MBK] [OUT.md]
# MBK defaults to build/release/bin/mbk; OUT.md to docs/accuracy.md. Environment overrides:
# TASKS ("walk lean bend squat lift"), NOISES ("1 2 4"), SEEDS ("1 2 3"), DURATION (6 s),
# MASKS (1: mbk synth renders the silhouette masks and the pipeline fits the body to them; 0:
# no masks, the weight is the population prior).
# The default conditions are the issue's: 2 px noise, 10 % occlusion, 2 % outliers (mbk synth's
# defaults); only the noise is varied here.
set -euo pipefail
cd "$(dirname "$0")/../.."
mbk=${1:-build/release/bin/mbk}
out_md=${2:-docs/accuracy.md}
tasks=${TASKS:-walk lean bend squat lift}
noises=${NOISES:-1 2 4}
seeds=${SEEDS:-1 2 3}
duration=${DURATION:-6}
masks_flag=""
[ "${MASKS:-1}" = 0 ] && masks_flag="--no-masks"
work=$(mktemp -d "${TMPDIR:-/tmp}/mbk-accuracy.XXXXXX")
trap 'rm -rf "$work"' EXIT
for t in $tasks; do
  for n in $noises; do
    for s in $seeds; do
      d="$work/${t}_n${n}_s${s}"
      "$mbk" synth --out "$d" --task "$t" --noise-px "$n" --seed "$s" --duration "$duration" $masks_flag >/dev/null 2>&1
      "$mbk" pipeline "$d" >/dev/null 2>"$d.log" || { echo "pipeline failed on $d:"; cat "$d.log"; exit 1; }
      echo "$t noise=$n seed=$s: $(grep -o '"knee_angle_r": [0-9.]*' "$d/accuracy.json" | head -1)"
    done
  done
done
/usr/bin/python3 bench/accuracy/summarise.py "$work" "$out_md" "$duration" "$("$mbk" --version)"
echo "wrote $out_md"
