#!/usr/bin/env bash
# OpenSceneGraph check: Debian's OSG 3.6 tools read domegen's .osgt files.
#
#   clients/osg_check.sh [--expect N] [--screenshot DIR [--screenshot-limit K]] [--self-test] FILE.osgt...
#
# Per file (in a scratch folder):
#   osgconv IN.osgt x.osgb     (OSG's binary format)  and  osgconv x.osgb rt.osgt (read back)
#   osgconv IN.osgt x.obj      (Wavefront OBJ)
# then lib/osgt_assert.mjs checks that IN is self-consistent (vector counts, row widths,
# finite numbers, indices in range, a colour per vertex, GL_LIGHTING OFF, GL_CULL_FACE ON),
# that what OSG read back has the same vertex/normal/colour/index counts and modes (osgconv
# is lenient: it fills a short vector with zeros and turns an unknown mode name into ZERO, so
# exit codes alone prove little), and that the OBJ has one `v` per vertex and one `f` per
# triangle.
# --screenshot DIR: osgviewer renders each file under Xvfb from the dome centre looking at
#   the zenith (an AnimationPath camera), `xwd` grabs the screen, and the centre pixel must be
#   the zenith vertex's stored (sRGB-encoded) colour x 255 (+-3): OSG shows stored values without sRGB
#   encoding (see src/export/osgt.rs). Saved as DIR/osgviewer-<name>.png. --screenshot-limit K: only
#   for the first K files.
# --self-test: corrupted copies of the first file (a wrong vertex count, a misspelt
#   GL_LIGHTING, an index out of range) must FAIL the same check.
# --expect N: fail unless exactly N files were given.
set -uo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
expect="" shots="" shot_limit=1000000 shots_taken=0 selftest=0 files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --expect) expect="$2"; shift 2 ;;
    --screenshot) shots="$2"; shift 2 ;;
    --screenshot-limit) shot_limit="$2"; shift 2 ;;
    --self-test) selftest=1; shift ;;
    -*) echo "osg_check.sh: unknown flag $1" >&2; exit 2 ;;
    *) files+=("$1"); shift ;;
  esac
done
if ! command -v osgconv >/dev/null; then
  echo "FAIL osg_check: osgconv not found (apt-get install openscenegraph)"; exit 1
fi
scratch="$(mktemp -d /tmp/domegen-osg.XXXXXX)"
trap 'rm -rf "$scratch"' EXIT

# check_one FILE [quiet] → 0 if all checks pass
check_one() {
  local f="$1" quiet="${2:-}" w
  w="$scratch/$(basename "$f" .osgt)-$RANDOM"
  mkdir -p "$w"
  if ! timeout 120 osgconv "$f" "$w/x.osgb" >"$w/conv1.log" 2>&1; then
    [ -z "$quiet" ] && { echo "FAIL $f: osgconv to .osgb failed:"; sed 's/^/       /' "$w/conv1.log" | tail -5; }
    return 1
  fi
  if ! timeout 120 osgconv "$w/x.osgb" "$w/rt.osgt" >"$w/conv2.log" 2>&1; then
    [ -z "$quiet" ] && { echo "FAIL $f: osgconv .osgb back to .osgt failed"; sed 's/^/       /' "$w/conv2.log" | tail -5; }
    return 1
  fi
  if ! timeout 120 osgconv "$f" "$w/x.obj" >"$w/conv3.log" 2>&1; then
    [ -z "$quiet" ] && { echo "FAIL $f: osgconv to .obj failed"; sed 's/^/       /' "$w/conv3.log" | tail -5; }
    return 1
  fi
  local res rc
  res="$(node "$HERE/lib/osgt_assert.mjs" "$f" "$w/rt.osgt" "$w/x.obj")"; rc=$?
  if [ -z "$quiet" ]; then
    if [ $rc -eq 0 ]; then echo "ok   $f $res"; else echo "FAIL $f $res"; fi
  fi
  [ $rc -eq 0 ] || return 1
  if [ -n "$shots" ] && [ "$shots_taken" -lt "$shot_limit" ]; then shots_taken=$((shots_taken + 1)); screenshot "$f" "$res" || return 1; fi
  return 0
}

screenshot() {
  local f="$1" res="$2" name path q exp got
  if ! command -v xvfb-run >/dev/null || ! command -v xwd >/dev/null || ! command -v osgviewer >/dev/null; then
    echo "FAIL $f: --screenshot needs xvfb-run (xvfb), xwd (x11-apps) and osgviewer (openscenegraph)"; return 1
  fi
  name="$(basename "$f" .osgt)"
  mkdir -p "$shots"
  # Camera at the origin looking at the zenith: OSG cameras look along local -Z.
  if [ "$(echo "$res" | node -e 'process.stdout.write(JSON.parse(require("fs").readFileSync(0)).up)')" = Y ]; then
    q="0.70710678 0 0 0.70710678"   # +90 deg about X: -Z -> +Y
  else
    q="1 0 0 0"                     # 180 deg about X: -Z -> +Z
  fi
  printf '0 0 0 0 %s\n1000 0 0 0 %s\n' "$q" "$q" > "$scratch/$name.path"
  # Grab the screen every 0.5 s until the centre pixel is the same twice and neither black
  # (window not mapped yet) nor OSG's clear colour (51 51 102: nothing drawn yet); 15 s max.
  timeout 90 xvfb-run -a -s "-screen 0 257x257x24" bash -c '
    osgviewer -p "$1" --window 0 0 257 257 "$2" >"$3.log" 2>&1 & pid=$!
    prev=""
    for i in $(seq 30); do
      sleep 0.5
      xwd -root -silent > "$3.xwd" || continue
      px="$(node "$4" "$3.xwd" "$3.tmp.png" 128,128 | cut -d" " -f2-)"
      if [ -n "$prev" ] && [ "$px" = "$prev" ] && [ "$px" != "0 0 0" ] && [ "$px" != "51 51 102" ]; then break; fi
      prev="$px"
    done
    kill $pid 2>/dev/null; wait $pid 2>/dev/null; true' _ "$scratch/$name.path" "$f" "$scratch/$name" "$HERE/lib/xwd_to_png.mjs"
  if [ ! -s "$scratch/$name.xwd" ]; then echo "FAIL $f: no screenshot from osgviewer under Xvfb"; return 1; fi
  got="$(node "$HERE/lib/xwd_to_png.mjs" "$scratch/$name.xwd" "$shots/osgviewer-$name.png" 128,128 | cut -d' ' -f2-)"
  exp="$(echo "$res" | node -e 'const r=JSON.parse(require("fs").readFileSync(0)); process.stdout.write(r.zenith_linear.map(c=>Math.round(c*255)).join(" "))')"
  if node -e 'const [g,e]=process.argv.slice(1).map(s=>s.split(" ").map(Number)); process.exit(g.every((v,k)=>Math.abs(v-e[k])<=3)?0:1)' "$got" "$exp"; then
    echo "ok   $f osgviewer centre pixel $got = linear zenith x 255 ($exp, +-3): no sRGB encoding; $shots/osgviewer-$name.png"
  else
    echo "FAIL $f osgviewer centre pixel $got, expected linear zenith x 255 = $exp (+-3)"; return 1
  fi
}

failed=0
for f in "${files[@]}"; do check_one "$f" || failed=$((failed + 1)); done
echo "osg_check: ${#files[@]} file(s), $failed failed${expect:+, expected $expect}"
if [ -n "$expect" ] && [ "${#files[@]}" -ne "$expect" ]; then echo "FAIL osg_check: ${#files[@]} files but --expect $expect"; failed=$((failed + 1)); fi
if [ "${#files[@]}" -eq 0 ]; then echo "FAIL osg_check: no files"; failed=$((failed + 1)); fi

if [ $selftest -eq 1 ] && [ "${#files[@]}" -gt 0 ]; then
  src="${files[0]}"; shots_saved="$shots"; shots=""
  n=0
  # 1: the VertexArray claims two more vertices than it has
  awk 'BEGIN{d=0} /VertexArray TRUE/{v=1} v && !d && /vector [0-9]+ \{/{match($0,/[0-9]+/); n=substr($0,RSTART,RLENGTH)+2; sub(/vector [0-9]+/,"vector " n); d=1} {print}' "$src" > "$scratch/bad-count.osgt"
  # 2: a misspelt mode (OSG silently reads it as ZERO)
  sed 's/GL_LIGHTING OFF/GL_LIGHTNING OFF/' "$src" > "$scratch/bad-mode.osgt"
  # 3: the first index points past the last vertex
  awk 'BEGIN{d=0} /osg::DrawElementsUInt/{e=1} e && !d && /vector [0-9]+ \{/{print; getline; sub(/^ *[0-9]+/,"            99999999"); d=1} {print}' "$src" > "$scratch/bad-index.osgt"
  for b in bad-count bad-mode bad-index; do
    if cmp -s "$src" "$scratch/$b.osgt"; then echo "FAIL self-test $b: corruption did not change the file"; failed=$((failed + 1)); continue; fi
    if check_one "$scratch/$b.osgt" quiet; then
      echo "FAIL self-test: corrupted copy ($b) of $(basename "$src") PASSED the check"; failed=$((failed + 1))
    else
      echo "ok   self-test: corrupted copy ($b) of $(basename "$src") is rejected"
    fi
  done
  shots="$shots_saved"
fi
if [ $failed -eq 0 ]; then echo "osg_check: passed"; exit 0; else echo "osg_check: FAILED"; exit 1; fi
