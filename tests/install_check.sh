#!/usr/bin/env bash
# The package as a new user installs it: fresh virtual environments outside the checkout.
#
#   1. pip install CHECKOUT          the base install (host library and CLI, no numpy):
#      ringclimb --version works, ringclimb doctor finds the compiled parts in the package, and
#      ringclimb sim says in one line that it needs the [sim] extra (exit 2)
#   2. pip install 'CHECKOUT[sim]'   ringclimb sim straight_tube --height 300 passes
#
# Usage: tests/install_check.sh [CHECKOUT]  (.ci/run runs it; about 2-3 minutes, most of it pip
# and the firmware build; packages come from PyPI or pip's cache).  Prints
# "install_check: N passed, 0 failed" at the end and exits non-zero on any failure.
set -uo pipefail
checkout=$(cd "${1:-$(dirname "$0")/..}" && pwd)
python=${PYTHON:-python3}
work=$(mktemp -d /tmp/ringclimb-install.XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$work"  # outside the checkout: nothing can be imported from it
unset LD_PRELOAD ASAN_OPTIONS UBSAN_OPTIONS RINGCLIMB_FW RINGCLIMB_CORE RINGCLIMB_PLANT_LIB
passed=0
failed=0

check() {  # check NAME COMMAND...: run, count
  local name=$1
  shift
  if "$@" > "$work/out.txt" 2>&1; then
    passed=$((passed + 1))
    echo "ok    $name"
  else
    failed=$((failed + 1))
    echo "FAIL  $name"
    tail -n 30 "$work/out.txt" | sed 's/^/      /'
  fi
}

install() {  # install VENV SPEC
  "$python" -m venv "$1" && "$1/bin/python" -m pip install --quiet --upgrade pip &&
    "$1/bin/python" -m pip install --quiet "$2"
}

base_sim_needs_extra() {
  local out rc
  out=$("$work/base/bin/ringclimb" sim straight_tube --height 300 --out "$work/base-sim" 2>&1)
  rc=$?
  echo "$out"
  [ "$rc" -eq 2 ] && [ "$out" = "ringclimb sim needs the [sim] extra (numpy is not installed): pip install 'ringclimb[sim]'" ]
}

base_has_no_numpy() {
  ! "$work/base/bin/python" -c "import numpy" 2>/dev/null
}

doctor_finds_the_package_parts() {
  local out
  out=$("$work/base/bin/ringclimb" doctor)
  echo "$out"
  grep -q "^ok      ringfw: $work/base/lib/python3[0-9.]*/site-packages/ringclimb/bin/ringfw" <<< "$out"
}

sim_passes() {
  "$work/sim/bin/ringclimb" sim straight_tube --height 300 --out "$work/sim-out" &&
    grep -q '"result": "pass"' "$work/sim-out/report.json"
}

check "pip install $checkout" install "$work/base" "$checkout"
check "ringclimb --version" "$work/base/bin/ringclimb" --version
check "the base install has no numpy" base_has_no_numpy
check "ringclimb sim names the [sim] extra (exit 2, one line)" base_sim_needs_extra
check "ringclimb doctor finds the compiled parts in the package" doctor_finds_the_package_parts
check "pip install '$checkout[sim]'" install "$work/sim" "$checkout[sim]"
check "ringclimb sim straight_tube --height 300 passes" sim_passes
echo "install_check: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
