#!/usr/bin/env bash
# The device check of docs/PERFORMANCE.md ("Real GPU"): one script for a session that is
# lent a GPU machine. It needs a release binary built here (`cargo build --release`; the device
# machine cannot download crates) carried as target/release/vnm, and writes one archive,
# $OUT/gpu_check.tar.gz, holding:
#   adapter.txt            nvidia-smi and the adapter vnm picked
#   bench/                 `vnm bench --quick` (speed against error, bundled scenes)
#   table_*.json / .log    light-space table builds (`vnm render --stats`): the bare Stanford
#                          bunny at res 128 and the cube at res 60, 1024² light map, 256² image,
#                          GPU search and tracer (auto on a GPU) and the CPU ones for comparison
#   viewer_*.json          the viewer (`vnm view --screenshot`, under xvfb-run when there is no
#                          DISPLAY; the JSON names the adapter it got): a scripted orbit of the
#                          bundled cube in a 1920x1080 window (fps_moving, converge_ms, frame_ms
#                          of the final frames), and the light-change latency of the bunny's
#                          light bake (tau_table_build_ms after the light moves at frame 3)
#   gather_cost_*.log      the smooth lookup and the coverage taps against the paper's gather,
#                          frame by frame in one process (the smooth lookup's cost against the nearest, on a GPU): the
#                          bottle's full LUT at 60³ and its light bake at 120³, when the example
#                          is carried too (target/release/examples/gather_cost)
# Environment: VNM (the binary), GATHER_COST (the example), OUT (the output folder),
# SKIP_BENCH=1 (tables only).
set -uo pipefail
cd "$(dirname "$0")/.."
VNM=${VNM:-target/release/vnm}
OUT=${OUT:-/tmp/gpu-check}
WORK=$(mktemp -d)
mkdir -p "$OUT" "$WORK/bench"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
chmod 700 "$XDG_RUNTIME_DIR"
if [ ! -x "$VNM" ]; then
    echo "gpu_check: $VNM is missing: build it with cargo build --release and carry it" >&2
    exit 2
fi
{
    date -u
    nvidia-smi 2>&1 | head -15
} > "$WORK/adapter.txt"
"$VNM" bake assets/bunny_in_resin/stanford-bunny.obj --res 128 --lut light -o "$WORK/bunny128.vnm" \
    > "$WORK/bake_bunny128.log" 2>&1
"$VNM" bake assets/cube_cavity.glb --res 60 --lut light -o "$WORK/cube60.vnm" \
    > "$WORK/bake_cube60.log" 2>&1
for scene in bunny128 cube60; do
    for where in gpu cpu; do
        timeout 300 "$VNM" render "$WORK/$scene.vnm" --size 256x256 --light-map 1024 \
            --table-search "$where" --table-trace "$where" --stats "$WORK/table_${scene}_$where.json" \
            -o "$WORK/table_${scene}_$where.png" > "$WORK/table_${scene}_$where.log" 2>&1
        echo "$scene $where: rc $?" >> "$WORK/adapter.txt"
    done
done
grep -h "adapter" "$WORK"/table_*.log | head -1 >> "$WORK/adapter.txt"
view() {
    if [ -n "${DISPLAY:-}" ]; then "$VNM" view "$@"; else xvfb-run -a -s "-screen 0 1920x1080x24" "$VNM" view "$@"; fi
}
if [ -n "${DISPLAY:-}" ] || command -v xvfb-run > /dev/null; then
    timeout 180 bash -c "$(declare -f view); VNM=$VNM; view --window-size 1920x1080 \
        --screenshot $WORK/viewer_orbit.png --frames 30 --orbit 3" 2> "$WORK/viewer_orbit.log" \
        | tail -1 > "$WORK/viewer_orbit.json"
    echo "viewer orbit 1920x1080: $(cat "$WORK/viewer_orbit.json")" >> "$WORK/adapter.txt"
    timeout 300 bash -c "$(declare -f view); VNM=$VNM; view $WORK/bunny128.vnm \
        --screenshot $WORK/viewer_light.png --frames 3 --set light.azimuth=230 --set-frame 3" \
        2> "$WORK/viewer_light.log" | tail -1 > "$WORK/viewer_light.json"
    echo "viewer light change: $(cat "$WORK/viewer_light.json")" >> "$WORK/adapter.txt"
else
    echo "viewer: skipped (no DISPLAY and no xvfb-run)" >> "$WORK/adapter.txt"
fi
GATHER_COST=${GATHER_COST:-target/release/examples/gather_cost}
if [ -x "$GATHER_COST" ]; then
    "$VNM" bake assets/bottle_wine.glb --res 120 --lut light -o "$WORK/bottle120.vnm" \
        > "$WORK/bake_bottle120.log" 2>&1
    timeout 120 "$GATHER_COST" assets/bottle_wine.glb 60 256 15 > "$WORK/gather_cost_bottle60.log" 2>&1
    echo "gather_cost bottle60: rc $?" >> "$WORK/adapter.txt"
    timeout 120 "$GATHER_COST" "$WORK/bottle120.vnm" 120 256 15 \
        > "$WORK/gather_cost_bottle120_light.log" 2>&1
    echo "gather_cost bottle120 light: rc $?" >> "$WORK/adapter.txt"
fi
if [ "${SKIP_BENCH:-0}" != 1 ]; then
    timeout 420 "$VNM" bench --quick --out "$WORK/bench" > "$WORK/bench.log" 2>&1
    echo "bench: rc $?" >> "$WORK/adapter.txt"
fi
rm -f "$WORK"/*.vnm
tar -czf "$OUT/gpu_check.tar.gz" -C "$WORK" .
cat "$WORK/adapter.txt"
for f in "$WORK"/table_*.json; do
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[1].rsplit('/',1)[-1], {k: d[k] for k in d if k.startswith('tau_table')})" "$f" 2>/dev/null
done
