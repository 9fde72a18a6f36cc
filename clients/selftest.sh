#!/usr/bin/env bash
# The checks must be able to fail. Builds deliberately broken .glb files with the mock
# generator (dev/mock_domegen.mjs, written to the CLI contract) and requires each client
# check to reject them, and to accept a good one:
#   validator: u8 COLOR_0 VEC3 without 4-byte stride (MESH_PRIMITIVE_ACCESSOR_UNALIGNED); a
#              wrong --expect count
#   three / browser / Blender: triangles facing outward; texture AND COLOR_0 (sky shown as
#              texture x COLOR_0); north on +Z (sun on the wrong side; three and Blender)
#   clients/selftest.sh [BPY_PYTHON]     (BPY_PYTHON: a Python with bpy; skipped if none)
set -uo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
PY="${1:-python3}"
T="$(mktemp -d /tmp/domegen-selftest.XXXXXX)"
trap 'rm -rf "$T"' EXIT
M="node $HERE/dev/mock_domegen.mjs"
mkdir -p "$T/good" "$T/unaligned" "$T/flip" "$T/texcol" "$T/north"
$M --sun 60,90 "$T/good/good.glb" && $M --sun 60,90 --texture 64x16 "$T/good/good_tex.glb" &&
$M --color-format unorm8 --pack-tight "$T/unaligned/unaligned.glb" &&
$M --bad-flip-winding "$T/flip/flip.glb" &&
$M --texture 64x16 --bad-texture-and-color "$T/texcol/texcol.glb" &&
$M --sun 60,0 --bad-north-plus-z "$T/north/north.glb" || { echo "FAIL selftest: mock generator"; exit 1; }

pass=0 fail=0
must() { # must pass|fail LABEL CMD...
  local want="$1" label="$2"; shift 2
  "$@" >"$T/log" 2>&1; local rc=$?
  if { [ "$want" = pass ] && [ $rc = 0 ]; } || { [ "$want" = fail ] && [ $rc != 0 ] && [ $rc != 77 ]; }; then
    echo "ok   selftest: $label ($([ $rc = 0 ] && echo passed || echo "rejected, rc $rc"))"; pass=$((pass + 1))
  else
    echo "FAIL selftest: $label: expected the check to $want, rc $rc"; sed 's/^/       /' "$T/log" | tail -8; fail=$((fail + 1))
  fi
}
must pass "validator accepts good files"            node "$HERE/validate.mjs" --expect 2 "$T/good"
must fail "validator rejects a wrong --expect"      node "$HERE/validate.mjs" --expect 3 "$T/good"
must fail "validator rejects unaligned u8 COLOR_0"  node "$HERE/validate.mjs" --no-negative "$T/unaligned"
must pass "three accepts good files"                node "$HERE/three_check.mjs" --expect 2 "$T/good"
for b in flip texcol north; do must fail "three rejects $b" node "$HERE/three_check.mjs" "$T/$b"; done
must pass "browser accepts good files"              node "$HERE/browser_test.mjs" --shots "$T/shots" "$T/good/good.glb" "$T/good/good_tex.glb"
for b in flip texcol; do must fail "browser rejects $b" node "$HERE/browser_test.mjs" --shots "$T/shots" "$T/$b/$b.glb"; done
if "$PY" -c 'import bpy' >/dev/null 2>&1; then
  must pass "Blender accepts good files"            "$PY" "$HERE/blender_check.py" --expect 2 "$T/good"
  for b in flip texcol north; do must fail "Blender rejects $b" "$PY" "$HERE/blender_check.py" "$T/$b"; done
else
  echo "SKIPPED: Blender self-test ($PY cannot import bpy)"
fi
echo "selftest: $pass passed, $fail failed"
[ $fail = 0 ]
