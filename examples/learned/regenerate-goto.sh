#!/usr/bin/env bash
# The goto section of examples/learned/regenerate.sh (issue 10): record goto demonstrations on
# the TRAINING worlds of examples/worlds/manifest.json, abstract them, and learn the
# hierarchical goto (examples/learned/goto.trp) from them with `trp learn --target goto`.
#
# The basic TRPs goto delegates to are the hand-written orient and wander of examples/nav,
# copied to examples/learned/basic/ (until learned basic TRPs replace them).
# Run from the repository root: examples/learned/regenerate-goto.sh [path/to/trp]
set -euo pipefail
TRP=${1:-target/release/trp}
OUT=examples/learned
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

mkdir -p "$OUT/basic"
cp examples/nav/orient.trp examples/nav/wander.trp "$OUT/basic/"

# 4 demonstrations in each of the 5 training worlds made for goto: 20 in all.
for w in corridor_l rooms_doors cluttered traps people_hall; do
    "$TRP" record --world "examples/worlds/$w.yaml" --demo goto --episodes 4 --seed 1 \
        -o "$work/$w" >/dev/null
    for f in "$work/$w"/episode-*.jsonl; do
        "$TRP" abstract "$f" -o "${f%.jsonl}.hl.jsonl"
    done
done

"$TRP" learn "$OUT/goto.trp" --target goto --examples "$work"/*/*.hl.jsonl -o "$work/goto.trp"
mv "$work/goto.trp" "$OUT/goto.trp"
"$TRP" check "$OUT/goto.trp"
