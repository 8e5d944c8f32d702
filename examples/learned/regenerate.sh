#!/usr/bin/env bash
# Regenerate examples/learned/ from scratch: record demonstrations with the simulator's
# teachers on the TRAINING worlds of examples/worlds/manifest.json, abstract them into
# high-level traces, and learn each program from its bias in examples/learned/bias/ with
# `trp learn`. Every step is seeded, so a rerun writes byte-identical files.
#
#   examples/learned/regenerate.sh [SECTION...]     # sections: wander orient leave_trap follow (default: all)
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

# ---- orient: the orient teacher on every training world made for orient --------------------
section_orient() {
    for world in corridor_l rooms_doors cluttered people_hall; do
        record orient "$world" 5 1
    done
    learn orient.trp orient.trp orient
}

# ---- leave_trap: the leave_trap teacher in the dead ends of the training world ---------------
section_leave_trap() {
    record leave_trap traps 12 1
    learn leave_trap.trp leave_trap.trp leave_trap
}

# ---- follow: the follow teacher behind the leader on the training world -------------------
section_follow() {
    record follow leader_loop 8 1
    learn follow.trp follow.trp follow
}

SECTIONS=(wander orient leave_trap follow)
if [ $# -gt 0 ]; then
    SECTIONS=("$@")
fi
for s in "${SECTIONS[@]}"; do
    if ! declare -F "section_$s" >/dev/null; then
        echo "regenerate.sh: no section \`$s\` (have: wander orient leave_trap follow)" >&2
        exit 2
    fi
    echo "== $s" >&2
    "section_$s"
done
