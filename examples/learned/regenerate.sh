#!/usr/bin/env bash
# Regenerate examples/learned/ from scratch: record demonstrations with the simulator's
# teachers on the TRAINING worlds of examples/worlds/manifest.json, abstract them into
# high-level traces, and learn each program from its bias in examples/learned/bias/ with
# `trp learn`. Every step is seeded, so a rerun writes byte-identical files.
#
#   examples/learned/regenerate.sh [SECTION...]     # sections: front_zone wander
#       front_zone_daring wander_daring orient leave_trap follow goto goto_guided (default: all,
#       in that order)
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

# record SKILL WORLD EPISODES SEED [NAME [FLAG...]]: raw traces in $WORK/raw-NAME-WORLD, then
# each abstracted to $WORK/hl/NAME-WORLD-K.jsonl (the file names the learned docs list); NAME
# is SKILL unless given, and the FLAGs go to `trp record` (e.g. `--guide route`).
record() {
    local skill=$1 world=$2 episodes=$3 seed=$4
    local name=${5:-$skill}
    shift $(($# < 5 ? $# : 5))
    local raw="$WORK/raw-$name-$world"
    "$TRP" record --world "examples/worlds/$world.yaml" --demo "$skill" \
        --episodes "$episodes" --seed "$seed" "$@" -o "$raw" >/dev/null 2>&1
    mkdir -p "$WORK/hl"
    local k=0
    for trace in "$raw"/episode-*.jsonl; do
        "$TRP" abstract "$trace" -o "$WORK/hl/$name-$world-$k.jsonl" >/dev/null 2>&1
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

# ---- wander and front_zone: the wander teacher on every training world made for wander ------
# wander_demos STYLE: the STYLE teacher, two episodes on each world, recorded once per run
# with `--label front_zone` into $WORK/STYLE/wander-WORLD-K.jsonl: labelled snapshots, i.e.
# the high-level records `trp abstract` makes of each tick (state and action) with the
# ground-truth `label` of the style's front zone. front_zone learns from the labels, wander
# from the same records as a high-level trace.
WANDER_WORLDS=(corridor_l rooms_doors cluttered traps people_hall)
wander_demos() {
    local style=$1
    [ -d "$WORK/$style" ] && return 0
    mkdir -p "$WORK/$style"
    for world in "${WANDER_WORLDS[@]}"; do
        local raw="$WORK/raw-$style-$world"
        "$TRP" record --world "examples/worlds/$world.yaml" --demo wander --style "$style" \
            --label front_zone --episodes 2 --seed 1 -o "$raw" >/dev/null 2>&1
        local k=0
        for snaps in "$raw"/front_zone-*.jsonl; do
            mv "$snaps" "$WORK/$style/wander-$world-$k.jsonl"
            k=$((k + 1))
        done
        rm -rf "$raw"
    done
}

# learn_front_zone STYLE OUT: front_zone of bias/OUT from the STYLE teacher's labelled snapshots.
learn_front_zone() {
    local style=$1 out=$2
    wander_demos "$style"
    "$TRP" learn "examples/learned/bias/$out" --target front_zone \
        --examples "$WORK/$style"/wander-*.jsonl -o "$OUT/$out"
}

# learn_wander STYLE BIAS ZONE: wander of bias/BIAS over the learned concept $OUT/ZONE (which
# must exist: run its section first), put beside a copy of the bias so its `use` finds it.
learn_wander() {
    local style=$1 bias=$2 zone=$3
    if [ ! -f "$OUT/$zone" ]; then
        echo "regenerate.sh: $OUT/$zone is missing: run its section (${zone%.trp}) first" >&2
        exit 2
    fi
    wander_demos "$style"
    local dir="$WORK/program-$style"
    mkdir -p "$dir"
    cp "examples/learned/bias/$bias" "$dir/$bias"
    cp "$OUT/$zone" "$dir/$zone"
    "$TRP" learn "$dir/$bias" --target wander \
        --examples "$WORK/$style"/wander-*.jsonl -o "$OUT/$bias"
}

section_front_zone() { learn_front_zone cautious front_zone.trp; }
section_wander() { learn_wander cautious wander.trp front_zone.trp; }
section_front_zone_daring() { learn_front_zone daring front_zone_daring.trp; }
section_wander_daring() { learn_wander daring wander_daring.trp front_zone_daring.trp; }

# ---- orient: the orient teacher on every training world made for orient --------------------
section_orient() {
    for world in corridor_l rooms_doors cluttered people_hall; do
        record orient "$world" 5 1
    done
    learn orient.trp orient.trp orient
}

# ---- leave_trap: the leave_trap teacher in the dead ends of the training world ---------------
section_leave_trap() {
    record leave_trap traps 30 1
    learn leave_trap.trp leave_trap.trp leave_trap
}

# ---- follow: the follow teacher behind the leader on the training worlds ------------------
# (leader_loop's first 10 m are straight; leader_turns turns both ways within them)
# Each world from the teacher's own start (1.2 m behind the leader's first point, facing it)
# and turned 35 deg off it either way, so the demonstrations hold large bearings too.
section_follow() {
    local world start k
    mkdir -p "$WORK/hl"
    for world in leader_loop:1.8,2.5 leader_turns:1.3,8.5; do
        start=${world#*:}
        world=${world%%:*}
        k=0
        for theta in 0 35 -35; do
            "$TRP" record --world "examples/worlds/$world.yaml" --demo follow --episodes 2 \
                --seed 1 --start "$start,$theta" -o "$WORK/raw-follow-$world-$k" >/dev/null 2>&1
            for trace in "$WORK/raw-follow-$world-$k"/episode-*.jsonl; do
                "$TRP" abstract "$trace" -o "$WORK/hl/follow-$world-$k.jsonl" >/dev/null 2>&1
                k=$((k + 1))
            done
        done
    done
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

# ---- goto_guided: goto with route guidance (the robot has the building's map) -------------
# The goto teacher recorded with `--guide route`: the State's goal is the waypoint the route
# guidance gives (where the teacher steers), so the learned hierarchy learns to steer for it.
# It delegates to face (examples/nav: turn to the goal, wherever the walls are) and to the
# learned daring wander (which keeps the robot off what the map did not show), copied to basic/.
section_goto_guided() {
    if [ ! -f "$OUT/wander_daring.trp" ] || [ ! -f "$OUT/front_zone_daring.trp" ]; then
        echo "regenerate.sh: $OUT/wander_daring.trp is missing: run its sections (front_zone_daring wander_daring) first" >&2
        exit 2
    fi
    mkdir -p "$OUT/basic"
    cp examples/nav/face.trp "$OUT/basic/face.trp"
    cp "$OUT/wander_daring.trp" "$OUT/basic/wander_daring.trp"
    cp "$OUT/front_zone_daring.trp" "$OUT/basic/front_zone_daring.trp"
    for world in corridor_l rooms_doors cluttered traps people_hall; do
        record goto "$world" 4 1 goto_guided --guide route
    done
    local src="examples/learned/goto_guided.trp"
    if [ "$OUT" != "$ROOT/examples/learned" ]; then
        cp "$src" "$OUT/goto_guided.trp"
        src="$OUT/goto_guided.trp"
    fi
    "$TRP" learn "$src" --target goto --examples "$WORK"/hl/goto_guided-*.jsonl \
        -o "$WORK/goto_guided.trp"
    mv "$WORK/goto_guided.trp" "$OUT/goto_guided.trp"
    "$TRP" check "$OUT/goto_guided.trp" >/dev/null
}

ALL=(front_zone wander front_zone_daring wander_daring orient leave_trap follow goto goto_guided)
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
