#!/usr/bin/env bash
# The checks must be able to fail. Builds deliberately broken .glb files with the mock
# generator (dev/mock_domegen.mjs, written to the CLI contract) and requires each client
# check to reject them, and to accept a good one:
#   validator: u8 COLOR_0 VEC3 without 4-byte stride (MESH_PRIMITIVE_ACCESSOR_UNALIGNED); a
#              wrong --expect count
#   three / browser / Blender: triangles facing outward; texture AND COLOR_0 (sky shown as
#              texture x COLOR_0); north on +Z (sun on the wrong side; three and Blender)
#   HDR domes (--tonemap none): emissive strength x 2 (three, Blender), KHR_materials_unlit kept
#              (three, Blender, validator: MULTIPLE_EXTENSIONS warning), no KHR_materials_specular
#              (three: MeshStandardMaterial; Blender: Specular IOR Level 0.5)
#   environment maps (env_check): north at u = 0, zenith at the bottom, wrong ground, cd/m²
#              instead of kcd/m²; Blender: a good map passes, and its Cycles render check fails
#              when the world is rotated by 90° (--rotate-world-deg, self-test only)
#   clients/selftest.sh [BPY_PYTHON]     (BPY_PYTHON: a Python with bpy; skipped if none)
set -uo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
PY="${1:-python3}"
T="$(mktemp -d /tmp/domegen-selftest.XXXXXX)"
trap 'rm -rf "$T"' EXIT
M="node $HERE/dev/mock_domegen.mjs"
mkdir -p "$T/good" "$T/unaligned" "$T/flip" "$T/texcol" "$T/north" "$T/hdr_good" "$T/env_good"
for b in hdr-strength hdr-unlit hdr-specular env-north-at-0 env-flip env-ground env-cd; do mkdir -p "$T/$b"; done
ENVARGS="--sun 60,90 --env-width 64 --ground-albedo 0.3"
$M --sun 60,90 --tonemap none --texture 64x16 "$T/hdr_good/hdr.glb" && $M --tonemap none --exposure -6 --texture 64x16 "$T/hdr_good/hdr6.glb" &&
for b in hdr-strength hdr-unlit hdr-specular; do $M --sun 60,90 --tonemap none --texture 64x16 --bad-$b "$T/$b/$b.glb" || exit 1; done &&
$M $ENVARGS --env "$T/env_good/env.hdr" "$T/env_good/env.glb" && echo "$ENVARGS" >"$T/env_good/env.hdr.args" &&
for b in env-north-at-0 env-flip env-ground env-cd; do
  $M $ENVARGS --env "$T/$b/$b.hdr" --bad-$b "$T/$b/$b.glb" && echo "$ENVARGS" >"$T/$b/$b.hdr.args" || exit 1
done &&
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
must pass "browser accepts good files (+ HDR)"      node "$HERE/browser_test.mjs" --shots "$T/shots" "$T/good/good.glb" "$T/good/good_tex.glb" "$T/hdr_good/hdr6.glb"
for b in flip texcol; do must fail "browser rejects $b" node "$HERE/browser_test.mjs" --shots "$T/shots" "$T/$b/$b.glb"; done
must pass "validator accepts good HDR domes"        node "$HERE/validate.mjs" --expect 2 "$T/hdr_good"
must fail "validator rejects HDR + unlit"           node "$HERE/validate.mjs" --no-negative "$T/hdr-unlit"
must pass "three accepts good HDR domes"            node "$HERE/three_check.mjs" --expect 2 "$T/hdr_good"
for b in hdr-strength hdr-unlit hdr-specular; do must fail "three rejects $b" node "$HERE/three_check.mjs" "$T/$b"; done
must pass "env_check accepts a good map"            node "$HERE/env_check.mjs" --expect 1 --samples "$T/env_good/samples" "$T/env_good"
for b in env-north-at-0 env-flip env-ground env-cd; do must fail "env_check rejects $b" node "$HERE/env_check.mjs" "$T/$b"; done
if "$PY" -c 'import bpy' >/dev/null 2>&1; then
  must pass "Blender accepts good files"            "$PY" "$HERE/blender_check.py" --expect 2 "$T/good"
  for b in flip texcol north; do must fail "Blender rejects $b" "$PY" "$HERE/blender_check.py" "$T/$b"; done
  must pass "Blender accepts good HDR domes"        "$PY" "$HERE/blender_check.py" --expect 2 "$T/hdr_good"
  for b in hdr-strength hdr-unlit hdr-specular; do must fail "Blender rejects $b" "$PY" "$HERE/blender_check.py" "$T/$b"; done
  must pass "Blender loads a good map (+ render)"   "$PY" "$HERE/blender_check.py" --env "$T/env_good" --samples "$T/env_good/samples" --env-expect 1 --render
  must fail "Blender render check: rotated world"   "$PY" "$HERE/blender_check.py" --env "$T/env_good" --samples "$T/env_good/samples" --render --rotate-world-deg 90
else
  echo "SKIPPED: Blender self-test ($PY cannot import bpy)"
fi
echo "selftest: $pass passed, $fail failed"
[ $fail = 0 ]
