#!/usr/bin/env bash
# Regenerate examples/learned/ from scratch: record demonstrations with the simulator's
# teachers on the TRAINING worlds of examples/worlds/manifest.json, abstract them into
# high-level traces, and learn each program from its bias in examples/learned/bias/ with
# `trp learn`. Every step is seeded, so a rerun writes byte-identical files.
#
#   examples/learned/regenerate.sh [SECTION...]     # sections: wander follow goto (default: all)
#
# Environment: TRP (the trp binary; default target/release/trp, built if missing),
# OUT (where the learned programs go; default examples/learned). Traces are written to a
# temporary folder and removed afterwards.
#
# Each program is one section (a shell function `section_NAME` and its line in SECTIONS);
# add a program by adding a section.
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$ROOT"
if [ -z "${TRP:-}" ]; then
    TRP="$ROOT/target/release/trp"
    [ -x "$TRP" ] || cargo build --release -q -p trp
fi
OUT="${OUT:-$ROOT/examples/learned}"
mkdir -p "$OUT"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

# record SKILL WORLD EPISODES SEED: raw traces in $WORK/raw-SKILL-WORLD, then each abstracted
# to $WORK/hl/SKILL-WORLD-K.jsonl (the file names the learned docs list).
record() {
    local skill=$1 world=$2 episodes=$3 seed=$4
    local raw="$WORK/raw-$skill-$world"
    "$TRP" record --world "examples/worlds/$world.yaml" --demo "$skill" \
        --episodes "$episodes" --seed "$seed" -o "$raw" >/dev/null 2>&1
    mkdir -p "$WORK/hl"
    local k=0
    for trace in "$raw"/episode-*.jsonl; do
        "$TRP" abstract "$trace" -o "$WORK/hl/$skill-$world-$k.jsonl" >/dev/null 2>&1
        k=$((k + 1))
    done
}

# learn BIAS OUT TARGET: learn TARGET of examples/learned/bias/BIAS from every high-level
# trace recorded for it; the summary table goes to stderr.
learn() {
    local bias=$1 out=$2 target=$3
    "$TRP" learn "examples/learned/bias/$bias" --target "$target" \
        --examples "$WORK"/hl/"$target"-*.jsonl -o "$OUT/$out"
}

# ---- wander: the cautious teacher on every training world made for wander ----------------
section_wander() {
    for world in corridor_l rooms_doors cluttered traps people_hall; do
        record wander "$world" 2 1
    done
    learn wander.trp wander.trp wander
}

# ---- follow: the follow teacher behind the leader on the training world -------------------
section_follow() {
    record follow leader_loop 4 1
    learn follow.trp follow.trp follow
}

# ---- goto: the goto teacher on every training world made for goto (issue 10) -------------
# The hierarchy delegates to basic TRPs: the hand-written ones of examples/nav, copied to
# basic/ (until learned basic TRPs replace them). Its bias is the `learn goto` block of
# examples/learned/goto.trp itself: learning rewrites the TRP's rules and its `grammar`
# block and keeps the rest, so the file is its own input.
section_goto() {
    mkdir -p "$OUT/basic"
    for trp in orient wander; do
        cp "examples/nav/$trp.trp" "$OUT/basic/$trp.trp"
    done
    for world in corridor_l rooms_doors cluttered traps people_hall; do
        record goto "$world" 4 1
    done
    local src="examples/learned/goto.trp"
    if [ "$OUT" != "$ROOT/examples/learned" ]; then
        cp "$src" "$OUT/goto.trp"
        src="$OUT/goto.trp"
    fi
    "$TRP" learn "$src" --target goto --examples "$WORK"/hl/goto-*.jsonl -o "$WORK/goto.trp"
    mv "$WORK/goto.trp" "$OUT/goto.trp"
    "$TRP" check "$OUT/goto.trp" >/dev/null
}

ALL=(wander follow goto)
SECTIONS=("${ALL[@]}")
if [ $# -gt 0 ]; then
    SECTIONS=("$@")
fi
for s in "${SECTIONS[@]}"; do
    if ! declare -F "section_$s" >/dev/null; then
        echo "regenerate.sh: no section \`$s\` (have: ${ALL[*]})" >&2
        exit 2
    fi
    echo "== $s" >&2
    "section_$s"
done
