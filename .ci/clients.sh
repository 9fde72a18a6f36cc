#!/usr/bin/env bash
# Real-client checks of domegen's output (issues 6 and 8): Khronos glTF-Validator, three.js
# under Node (GLTFLoader; HDRLoader/EXRLoader for the environment maps), three.js in headless
# Chromium, Blender (PyPI bpy) and OpenSceneGraph.
#
#   bash .ci/clients.sh install            install what the checks need (clean Debian machine)
#   bash .ci/clients.sh run [DOMEGEN]      generate the grid of outputs and run every check
#   bash .ci/clients.sh [DOMEGEN]          both
#
# DOMEGEN defaults to target/release/domegen. Outputs go to out/clients/ (the .glb grid,
# validator reports, per-file screenshots); out/browser-zenith.png and out/browser-horizon.png
# are the browser screenshots of the default dome. Exits non-zero if any client check fails.
# Blender: when bpy cannot be installed or imported the step prints "SKIPPED: Blender checks";
# that is a failure when CI=true or DOMEGEN_REQUIRE_BLENDER=1 (bpy installs there), and only
# a loud skip otherwise. OSG: the .osgt files come from `domegen --osgt`.
set -uo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
CLIENTS="$ROOT/clients"
OUT="$ROOT/out/clients"
BPY_VERSION="5.0.1"
BPY_VENV="${DOMEGEN_BPY_VENV:-${XDG_CACHE_HOME:-$HOME/.cache}/domegen/bpy-$BPY_VERSION-venv}"
if [ "${CI:-}" = "true" ] || [ "${DOMEGEN_REQUIRE_BLENDER:-0}" = "1" ]; then REQUIRE_BLENDER=1; else REQUIRE_BLENDER=0; fi

banner() { printf '\n==== %s\n' "$*"; }
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$(now)" 'BEGIN{printf "%.1f", b-a}'; }

find_python311() {
  local c
  for c in python3.11 /usr/bin/python3.11 python3; do
    if command -v "$c" >/dev/null 2>&1 && "$c" -c 'import sys, venv, ensurepip; assert sys.version_info[:2] == (3, 11)' 2>/dev/null; then
      command -v "$c"; return 0
    fi
  done
  return 1
}

do_install() {
  local t0 rc=0 py
  banner "install: Debian packages (chromium, openscenegraph, xvfb, x11-apps)"
  t0=$(now)
  export DEBIAN_FRONTEND=noninteractive
  if ! apt-get update -qq; then echo "FAIL install: apt-get update"; rc=1; fi
  # chromium: the browser test; openscenegraph: osgconv/osgviewer; xvfb + x11-apps (xwd):
  # the osgviewer screenshot.
  if ! apt-get install -y -qq chromium openscenegraph xvfb x11-apps >/tmp/domegen-apt.log 2>&1; then
    tail -20 /tmp/domegen-apt.log; echo "FAIL install: apt-get install"; rc=1
  fi
  echo "apt: $(secs "$t0") s; $(/usr/bin/chromium --version 2>/dev/null | head -1); osgconv $(command -v osgconv || echo missing)"

  banner "install: npm ci (clients/package-lock.json: gltf-validator, three, playwright-core)"
  t0=$(now)
  if ! (cd "$CLIENTS" && npm ci --no-audit --no-fund --loglevel=error); then echo "FAIL install: npm ci"; rc=1; fi
  echo "npm: $(secs "$t0") s"

  banner "install: bpy==$BPY_VERSION (Blender as a Python module) in $BPY_VENV"
  t0=$(now)
  if [ -x "$BPY_VENV/bin/python" ] && "$BPY_VENV/bin/python" -c "import bpy, sys; sys.exit(bpy.app.version_string != '$BPY_VERSION')" >/dev/null 2>&1; then
    echo "bpy $BPY_VERSION already installed"
  elif ! py="$(find_python311)"; then
    echo "WARNING install: no Python 3.11 with venv: Blender checks will be SKIPPED"
    [ $REQUIRE_BLENDER = 1 ] && rc=1
  else
    rm -rf "$BPY_VENV"
    if "$py" -m venv "$BPY_VENV" && "$BPY_VENV/bin/python" -m pip install -q --disable-pip-version-check "bpy==$BPY_VERSION"; then
      echo "bpy installed with $py"
    else
      echo "WARNING install: pip install bpy==$BPY_VERSION failed: Blender checks will be SKIPPED"
      [ $REQUIRE_BLENDER = 1 ] && rc=1
    fi
  fi
  echo "bpy: $(secs "$t0") s"
  return $rc
}

# ---------------------------------------------------------------------------------------- run
declare -A RESULT TIME
record() { RESULT[$1]="$2"; TIME[$1]="$3"; }

do_run() {
  local D="${1:-$ROOT/target/release/domegen}" t0 rc n
  case "$D" in /*) ;; *) D="$ROOT/$D" ;; esac
  if [ ! -x "$D" ]; then echo "FAIL clients: domegen binary not found at $D (build it first: cargo build --release)"; return 1; fi
  export PATH="$CLIENTS/node_modules/.bin:$PATH"
  if [ ! -d "$CLIENTS/node_modules/three" ]; then echo "FAIL clients: $CLIENTS/node_modules missing (run: bash .ci/clients.sh install)"; return 1; fi

  banner "generate the grid of outputs with $D"
  t0=$(now)
  rm -rf "$OUT"
  mkdir -p "$OUT/glb" "$OUT/osgt" "$OUT/env"
  local has_osgt=0
  if "$D" --help 2>&1 | grep -q -- --osgt; then has_osgt=1; fi
  local gen_fail=0 count=0 osgt_count=0 env_count=0 GEN_OSGT=1
  # gen NAME ARGS... : one domegen run; untextured runs also write NAME.osgt when supported
  # (and GEN_OSGT=1)
  gen() {
    local name="$1"; shift
    local extra=()
    if [ $has_osgt = 1 ] && [ $GEN_OSGT = 1 ] && [[ " $* " != *" --texture "* ]]; then extra=(--osgt "$OUT/osgt/$name.osgt"); fi
    if "$D" "$@" "${extra[@]}" "$OUT/glb/$name.glb" >"$OUT/glb/$name.log" 2>&1 && [ -s "$OUT/glb/$name.glb" ]; then
      count=$((count + 1)); [ ${#extra[@]} -gt 0 ] && osgt_count=$((osgt_count + 1))
      echo "$*" >"$OUT/glb/$name.args"   # the checks read --sun, --sun-light, --sun-disc here
    else
      echo "FAIL generate $name: domegen $* ${extra[*]}"; sed 's/^/       /' "$OUT/glb/$name.log" | tail -5; gen_fail=1
    fi
  }
  gen default                                          # every default: 64 segments, sun 45,180, T 3, float
  # Suns (zenith, mid, low, on the horizon, and east/north for Blender's frame check) x the
  # ends of the turbidity domain, 64 segments, float COLOR_0.
  local sun T
  for sun in 0,0 45,180 80,90 90,270 60,90 60,0; do
    for T in 1.7 10; do gen "sun${sun/,/-}_T${T}" --sun "$sun" --turbidity "$T"; done
  done
  # Tessellations (smallest, default, past the u16 index limit: 65537 vertices) x every
  # colour encoding, and the texture.
  local tess fmt
  for tess in "3 1" "64 16" "512 128"; do
    set -- $tess
    for fmt in float unorm16 unorm8; do gen "seg$1-$2_${fmt}" --segments "$1" --rings "$2" --color-format "$fmt"; done
    gen "seg$1-$2_tex256x64" --segments "$1" --rings "$2" --texture 256x64
  done
  # The texture with each sun (the seam, the horizon, the sun's glow in the texels).
  for sun in 0,0 45,180 80,90 90,270; do gen "sun${sun/,/-}_T3_tex256x64" --sun "$sun" --texture 256x64; done
  # Domain corners together.
  gen "seg512-128_T10_sun90-270_unorm16" --segments 512 --rings 128 --turbidity 10 --sun 90,270 --color-format unorm16
  gen "seg3-1_T1.7_sun0-0_tex256x64" --segments 3 --rings 1 --turbidity 1.7 --sun 0,0 --texture 256x64
  # Issue 8. HDR domes (--tonemap none: emissive texture x KHR_materials_emissive_strength): two
  # suns x exposure 0 / -2 x texture 256x64 / 512x128, a hazy low sun, and -6 EV (unsaturated on
  # screen, for the browser).
  gen "hdr_sun45-180_ev0_tex512x128" --tonemap none --texture 512x128
  gen "hdr_sun45-180_ev-2_tex256x64" --tonemap none --exposure -2 --texture 256x64
  gen "hdr_sun60-90_ev0_tex256x64" --sun 60,90 --tonemap none --texture 256x64
  gen "hdr_sun60-90_ev-2_tex512x128" --sun 60,90 --tonemap none --exposure -2 --texture 512x128
  gen "hdr_sun80-90_T10_ev-2_tex256x64" --sun 80,90 --turbidity 10 --tonemap none --exposure -2 --texture 256x64
  gen "hdr_sun45-180_ev-6_tex256x64" --tonemap none --exposure -6 --texture 256x64
  # LDR tone maps with an exposure, vertex colours (+ .osgt) and textures.
  gen "ldr_reinhard_ev1" --tonemap reinhard --exposure 1
  gen "ldr_aces_ev-1_sun80-90_T10" --tonemap aces --exposure -1 --sun 80,90 --turbidity 10
  gen "ldr_reinhard_ev-2_tex256x64" --tonemap reinhard --exposure -2 --texture 256x64
  gen "ldr_aces_ev2_sun60-90_tex256x64" --tonemap aces --exposure 2 --sun 60,90 --texture 256x64
  # Issues 13-15: the sun as a KHR_lights_punctual light (a day sun, a low one, the zenith; none
  # is written on the horizon), the solar disc on vertex colours (sun_disc node, + .osgt) and in
  # a texture, both together, and the other sky models (a day sun and a twilight sun each).
  gen "sunlight_sun60-90" --sun-light --sun 60,90
  gen "sunlight_sun80-200_T6" --sun-light --sun 80,200 --turbidity 6
  gen "sunlight_sun0-0" --sun-light --sun 0,0
  gen "sunlight_sun90-270" --sun-light --sun 90,270
  gen "sundisc_sun60-90" --sun-disc --sun 60,90
  gen "sundisc_sun45-180_tex256x64" --sun-disc --texture 256x64
  gen "sundisc_sun70-135_tex512x128" --sun-disc --sun 70,135 --texture 512x128
  gen "sunboth_sun50-300" --sun-light --sun-disc --sun 50,300
  gen "sunboth_sun60-90_tex256x64" --sun-light --sun-disc --sun 60,90 --texture 256x64
  gen "hw_sun45-180" --model hosek-wilkie
  gen "hw_sun70-90_T6_rho0.3_light_disc" --model hosek-wilkie --sun 70,90 --turbidity 6 --ground-albedo 0.3 --sun-light --sun-disc
  gen "hw_sun60-90_tex256x64" --model hosek-wilkie --sun 60,90 --texture 256x64
  gen "phys_sun45-180" --model physical
  gen "phys_sun60-90_light_disc" --model physical --sun 60,90 --sun-light --sun-disc
  gen "phys_sun96-270_ev12" --model physical --sun 96,270 --exposure 12
  gen "phys_sun96-270_ev12_light_disc_tex256x64" --model physical --sun 96,270 --exposure 12 --sun-light --sun-disc --texture 256x64
  # Environment maps (each run also writes its .glb): .hdr and .exr, widths 256 and 1024, ground
  # albedo 0 / 0.2 / 1, suns north / east / low and hazy; one pair differs only in exposure (and
  # tone map, which the map must ignore). NAME.EXT.args records the arguments for env_check.
  # genv NAME EXT ARGS...
  genv() {
    local name="$1" ext="$2"; shift 2
    local before=$count
    gen "$name" --env "$OUT/env/$name.$ext" "$@"
    if [ $count -gt $before ] && [ -s "$OUT/env/$name.$ext" ]; then
      echo "$*" >"$OUT/env/$name.$ext.args"; env_count=$((env_count + 1))
    else
      echo "FAIL generate $name: no environment map $OUT/env/$name.$ext"; gen_fail=1
    fi
  }
  GEN_OSGT=0
  genv "env_hdr_w256_sun60-0" hdr --env-width 256 --sun 60,0
  genv "env_hdr_w1024_sun60-90_rho0.2" hdr --env-width 1024 --sun 60,90 --ground-albedo 0.2
  genv "env_hdr_w256_sun80-90_T10_rho1" hdr --env-width 256 --sun 80,90 --turbidity 10 --ground-albedo 1
  genv "env_exr_w256_sun60-90_rho0.2" exr --env-width 256 --sun 60,90 --ground-albedo 0.2
  genv "env_exr_w256_sun60-90_rho0.2_ev-2_aces" exr --env-width 256 --sun 60,90 --ground-albedo 0.2 --exposure -2 --tonemap aces
  genv "env_exr_w1024_sun60-0" exr --env-width 1024 --sun 60,0
  GEN_OSGT=1
  local gen_time; gen_time=$(secs "$t0")
  echo "generated $count .glb files ($osgt_count .osgt, $env_count environment maps) in $gen_time s"
  record generate "$([ $gen_fail = 0 ] && echo PASS || echo FAIL) ($count .glb, $env_count .hdr/.exr)" "$gen_time"

  banner "self-test: every check must reject deliberately broken files (clients/selftest.sh)"
  t0=$(now)
  local st_python="$BPY_VENV/bin/python"
  [ -x "$st_python" ] || st_python="$(find_python311 || echo python3)"
  bash "$CLIENTS/selftest.sh" "$st_python"; rc=$?
  record selftest "$([ $rc = 0 ] && echo PASS || echo FAIL) (mock files: unaligned COLOR_0, outward faces, texture x COLOR_0, north on +Z, HDR strength/unlit/specular, env north/flip/ground/units)" "$(secs "$t0")"

  banner "Khronos glTF-Validator"
  t0=$(now)
  node "$CLIENTS/validate.mjs" --expect "$count" --reports "$OUT/validator" "$OUT/glb"; rc=$?
  record validator "$([ $rc = 0 ] && echo PASS || echo FAIL) ($count files, 0 errors and 0 warnings required; negative tests)" "$(secs "$t0")"

  banner "three.js GLTFLoader under Node"
  t0=$(now)
  node "$CLIENTS/three_check.mjs" --expect "$count" "$OUT/glb"; rc=$?
  record three "$([ $rc = 0 ] && echo PASS || echo FAIL) ($count files)" "$(secs "$t0")"

  banner "three.js HDRLoader / EXRLoader under Node (environment maps)"
  t0=$(now)
  node "$CLIENTS/env_check.mjs" --expect "$env_count" --samples "$OUT/env/samples" "$OUT/env"; rc=$?
  record env "$([ $rc = 0 ] && echo PASS || echo FAIL) ($env_count maps vs the reference in kcd/m2)" "$(secs "$t0")"

  banner "headless Chromium + three.js (screenshots: out/browser-zenith.png, out/browser-horizon.png)"
  t0=$(now)
  # The issue-6 grid, plus two HDR domes (one unsaturated, one clipped) and two tone maps; the
  # environment runs' .glb files are ordinary domes already covered.
  local others=()
  while IFS= read -r f; do others+=("$f"); done < <(ls "$OUT"/glb/*.glb | grep -v -E '/(default|hdr_[^/]*|ldr_[^/]*|env_[^/]*|sunlight_[^/]*|hw_sun45-180|phys_sun45-180)\.glb$')
  others+=("$OUT/glb/hdr_sun45-180_ev-6_tex256x64.glb" "$OUT/glb/hdr_sun60-90_ev0_tex256x64.glb" "$OUT/glb/ldr_reinhard_ev1.glb" "$OUT/glb/ldr_aces_ev2_sun60-90_tex256x64.glb")
  node "$CLIENTS/browser_test.mjs" --timeout 480 --shots "$ROOT/out" "$OUT/glb/default.glb" "${others[@]}" >"$OUT/browser.log" 2>&1; rc=$?
  cat "$OUT/browser.log"
  mkdir -p "$OUT/browser"; mv "$ROOT"/out/browser-*-*.png "$OUT/browser/" 2>/dev/null
  n=$(grep -c '^SKIPPED' "$OUT/browser.log")
  record browser "$([ $rc = 0 ] && echo PASS || echo FAIL) ($(( ${#others[@]} + 1 - n )) of $count files pixel-checked, $n too coarse for SwiftShader skipped)" "$(secs "$t0")"

  banner "Blender (bpy $BPY_VERSION, its glTF importer)"
  t0=$(now)
  local bpy_python="$BPY_VENV/bin/python"
  [ -x "$bpy_python" ] || bpy_python="$(find_python311 || echo python3)"
  "$bpy_python" "$CLIENTS/blender_check.py" --expect "$count" --env "$OUT/env" --samples "$OUT/env/samples" --env-expect "$env_count" --render "$OUT/glb"; rc=$?
  if [ $rc = 77 ]; then
    if [ $REQUIRE_BLENDER = 1 ]; then
      echo "FAIL: Blender checks were SKIPPED, but CI=true / DOMEGEN_REQUIRE_BLENDER=1 requires them"
      record blender "FAIL (SKIPPED: bpy not available, required here)" "$(secs "$t0")"
    else
      record blender "SKIPPED (bpy not available; set up with: bash .ci/clients.sh install)" "$(secs "$t0")"
    fi
  else
    record blender "$([ $rc = 0 ] && echo PASS || echo FAIL) ($count files, $env_count environment maps, 1 Cycles render)" "$(secs "$t0")"
  fi

  banner "Blender Sky Texture vs domegen's environment maps (clients/blender_sky.py)"
  t0=$(now)
  # (a) HOSEK_WILKIE: sun elevations 60, 20, 5 deg x T 3, 6 (azimuth 135, albedo 0.3), relative
  # luminance over the upper hemisphere within 5 %: asserted. (b) MULTIPLE_SCATTERING against
  # --model physical (300 DU, altitude 0, ground albedo 0.3 = Blender's fixed one) at elevations
  # 60, 20, 5, 0, -4, T 3 and T 1.18 (Blender's densities matched to domegen's optical depths at
  # 560 nm: --match T,300; T 1.18 is Blender's default aerosol density 1). Asserted: Blender's
  # render equals tests/reference/blender_sky_model.py (our reading of its source) within 0.2 %.
  # Information only: domegen vs Blender. The issue's bar (10 %, max Δxy 0.01) is met in none of
  # the 10 cases, by design: Blender's multiple scattering is a fit that ignores the densities
  # (up to 37 % at T 3), its 64-step marching and tables (up to 73 % at 0 deg), Henyey-Greenstein
  # vs Cornette-Shanks (11-25 %), its 4-wavelength colour (Δxy 0.007-0.02); see clients/README.md
  # and tests/reference/blender_decomposition.py.
  mkdir -p "$OUT/sky"
  local sky_fail=0 sky_n=0 sky_info=0 el T th sky_rc
  "$bpy_python" -c 'import bpy' >/dev/null 2>&1; sky_rc=$?
  if [ $sky_rc != 0 ]; then
    echo "SKIPPED: Blender sky comparison (bpy not available)"
  else
    for el in 60 20 5; do
      for T in 3 6; do
        th=$(awk -v e="$el" 'BEGIN{print 90 - e}')
        if ! "$D" --model hosek-wilkie --sun "$th,135" --turbidity "$T" --ground-albedo 0.3 --env "$OUT/sky/hw_el${el}_T$T.exr" --env-width 256 "$OUT/sky/hw_el${el}_T$T.glb" >"$OUT/sky/hw_el${el}_T$T.log" 2>&1; then
          echo "FAIL generate hw_el${el}_T$T"; sky_fail=1; continue
        fi
        "$bpy_python" "$CLIENTS/blender_sky.py" "$OUT/sky/hw_el${el}_T$T.exr" --sky-type HOSEK_WILKIE --sun-elevation-deg "$el" --sun-azimuth-deg 135 \
          --turbidity "$T" --ground-albedo 0.3 --tolerance 0.05 --keep "$OUT/sky/blender" >"$OUT/sky/hw_el${el}_T$T.txt" 2>&1 || sky_fail=1
        grep -E '^(HOSEK|PASS|FAIL)' "$OUT/sky/hw_el${el}_T$T.txt" | sed 's/; per channel.*//'
        sky_n=$((sky_n + 1))
      done
    done
    local sky_rep=0
    for T in 3 1.18; do
      for el in 60 20 5 0 -4; do
        th=$(awk -v e="$el" 'BEGIN{print 90 - e}')
        local n="phys_T${T}_el$el"
        if ! "$D" --model physical --sun "$th,135" --turbidity "$T" --ozone 300 --altitude 0 --ground-albedo 0.3 --env "$OUT/sky/$n.exr" --env-width 256 "$OUT/sky/$n.glb" >"$OUT/sky/$n.log" 2>&1; then
          echo "FAIL generate $n"; sky_fail=1; continue
        fi
        "$bpy_python" "$CLIENTS/blender_sky.py" "$OUT/sky/$n.exr" --sky-type MULTIPLE_SCATTERING --sun-elevation-deg "$el" --sun-azimuth-deg 135 \
          --altitude 0 --match "$T,300" --replica --replica-tolerance 0.002 --tolerance 0.10 --chroma-tolerance 0.01 --info --keep "$OUT/sky/blender" >"$OUT/sky/$n.txt" 2>&1 || sky_fail=1
        grep -E '^(MULTIPLE|INFO|FAIL|PASS)' "$OUT/sky/$n.txt" | sed 's/; per channel.*//'
        grep -q '^INFO' "$OUT/sky/$n.txt" && sky_info=$((sky_info + 1))
        grep -q "^PASS: Blender's render vs" "$OUT/sky/$n.txt" && sky_rep=$((sky_rep + 1))
      done
    done
  fi
  if [ $sky_rc != 0 ]; then
    if [ $REQUIRE_BLENDER = 1 ]; then record blender_sky "FAIL (SKIPPED: bpy not available, required here)" "$(secs "$t0")"
    else record blender_sky "SKIPPED (bpy not available; set up with: bash .ci/clients.sh install)" "$(secs "$t0")"; fi
  else
    record blender_sky "$([ $sky_fail = 0 ] && echo PASS || echo FAIL) (HOSEK_WILKIE $sky_n cases within 5 %; MULTIPLE_SCATTERING: $sky_rep/10 renders equal to the numpy re-implementation within 0.2 %, $sky_info cases vs domegen measured, information only: the 10 %/0.01 bar is not met by design, see clients/README.md)" "$(secs "$t0")"
  fi

  banner "OpenSceneGraph (osgconv, osgviewer under Xvfb)"
  t0=$(now)
  local shot_args=()
  if command -v xvfb-run >/dev/null && command -v xwd >/dev/null; then shot_args=(--screenshot "$OUT/osg" --screenshot-limit 6); fi
  if [ $has_osgt = 1 ]; then
    bash "$CLIENTS/osg_check.sh" --expect "$osgt_count" --self-test "${shot_args[@]}" "$OUT"/osgt/*.osgt; rc=$?
    record osg "$([ $rc = 0 ] && echo PASS || echo FAIL) ($osgt_count .osgt from domegen --osgt)" "$(secs "$t0")"
  else
    echo "FAIL: OSG check: '$D --help' lists no --osgt flag (domegen writes the .osgt files itself)"
    record osg "FAIL (domegen has no --osgt)" "$(secs "$t0")"
  fi

  banner "animated day (issue 17): validator, three.js AnimationMixer, Chromium, Blender (out/clients/animate/)"
  t0=$(now)
  # The Golden day of the README with --sun-light, morph targets as float and as snorm16, each
  # with the frame folder of the same run (the reference), and a one-keyframe file (a plain dome).
  local A="$OUT/animate" an_fail=0 an_parts=() an_enc an_rc
  local an_python="$BPY_VENV/bin/python"
  [ -x "$an_python" ] || an_python="$(find_python311 || echo python3)"
  local golden=(timelapse --lat 39.742476 --lon -105.1786 --elevation 1830 --date 2003-10-17 --utc-offset -07:00 --segments 64 --sun-light --no-progress)
  rm -rf "$A"; mkdir -p "$A"
  for an_enc in float snorm16; do
    mkdir -p "$A/$an_enc"
    if ! "$D" "${golden[@]}" --start 06:00 --end 19:00 --step 30m --out-dir "$A/$an_enc/frames" --animate "$A/$an_enc/day.glb" --animate-encoding "$an_enc" >"$A/$an_enc/log" 2>&1; then
      echo "FAIL generate animate $an_enc"; sed 's/^/       /' "$A/$an_enc/log" | tail -5; an_fail=1; an_parts+=(generate)
    fi
    grep '^wrote' "$A/$an_enc/log"
  done
  mkdir -p "$A/one"
  if ! "$D" "${golden[@]}" --start 12:00 --end 12:00 --step 30m --out-dir "$A/one/frames" --animate "$A/one/day.glb" >"$A/one/log" 2>&1; then
    echo "FAIL generate animate one"; sed 's/^/       /' "$A/one/log" | tail -5; an_fail=1; an_parts+=(generate)
  fi
  local an_jobs=(--frames "$A/float/frames" "$A/float/day.glb" --frames "$A/snorm16/frames" "$A/snorm16/day.glb" --frames "$A/one/frames" "$A/one/day.glb")
  node "$CLIENTS/validate.mjs" --expect 3 --reports "$A/validator" "$A/float/day.glb" "$A/snorm16/day.glb" "$A/one/day.glb" || { an_fail=1; an_parts+=(validator); }
  node "$CLIENTS/animate_check.mjs" "${an_jobs[@]}" || { an_fail=1; an_parts+=(three); }
  # The two known client failures on COLOR_0-only morph targets are named in the summary.
  node "$CLIENTS/browser_animate.mjs" --shots "$A/browser" "${an_jobs[@]:0:6}" >"$A/browser.log" 2>&1; an_rc=$?
  cat "$A/browser.log"
  if [ $an_rc != 0 ]; then
    an_fail=1
    if grep -q '^ *KNOWN three' "$A/browser.log"; then an_parts+=("browser: three's WebGLRenderer cannot compile COLOR_0-only morphs"); else an_parts+=(browser); fi
  fi
  "$an_python" "$CLIENTS/blender_animate.py" "${an_jobs[@]}" >"$A/blender.log" 2>&1; an_rc=$?
  cat "$A/blender.log"
  local an_blender="Blender"
  if [ $an_rc = 77 ]; then
    if [ $REQUIRE_BLENDER = 1 ]; then an_fail=1; an_parts+=("blender SKIPPED but required"); else an_blender="Blender SKIPPED"; fi
  elif [ $an_rc != 0 ]; then
    an_fail=1
    if grep -q '^ *KNOWN Blender' "$A/blender.log"; then an_parts+=("blender: its importer raises on weights without shape keys"); else an_parts+=(blender); fi
  fi
  local an_why; an_why=$(printf '%s; ' "${an_parts[@]}"); an_why=${an_why%; }
  record animate "$([ $an_fail = 0 ] && echo PASS || echo "FAIL ($an_why)") (float + snorm16 days of 22 keyframes with frames, 1 keyframe: validator, three AnimationMixer vs frames, Chromium pixels, $an_blender)" "$(secs "$t0")"

  banner "summary"
  local k fail=0
  for k in generate selftest validator three env browser blender blender_sky osg animate; do
    printf '%-11s %-6ss  %s\n' "$k" "${TIME[$k]:-?}" "${RESULT[$k]:-NOT RUN}"
    case "${RESULT[$k]:-FAIL}" in PASS*|SKIPPED*) ;; *) fail=1 ;; esac
  done
  local passed=0 failed=0 skipped=0
  for k in generate selftest validator three env browser blender blender_sky osg animate; do
    case "${RESULT[$k]:-FAIL}" in PASS*) passed=$((passed + 1)) ;; SKIPPED*) skipped=$((skipped + 1)) ;; *) failed=$((failed + 1)) ;; esac
  done
  echo "clients: $passed passed, $failed failed, $skipped skipped"
  return $fail
}

case "${1:-}" in
  install) do_install ;;
  run) shift; do_run "$@" ;;
  *) do_install || echo "WARNING: install step reported problems (see above)"; do_run "$@" ;;
esac
