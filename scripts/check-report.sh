#!/usr/bin/env bash
# Renders a tcpcal HTML report in headless Chromium (Debian's `chromium` package) and fails
# unless it renders: Chromium exits 0, the dumped DOM is non-empty and complete (has </body>),
# the page loaded nothing from the network, and (with a second argument) the screenshot is a
# non-empty PNG.
#
#   scripts/check-report.sh REPORT.html [SCREENSHOT.png]
#
# Environment: CHROMIUM (default: chromium on PATH), REPORT_WINDOW_SIZE (screenshot size,
# default 1200,3300). Exit status: 0 rendered, 1 a check failed, 2 bad arguments or no Chromium.
set -euo pipefail

if [[ $# -lt 1 || $# -gt 2 ]]; then
  echo "usage: $0 REPORT.html [SCREENSHOT.png]" >&2
  exit 2
fi
report=$1
screenshot=${2:-}
chromium=${CHROMIUM:-$(command -v chromium || true)}
window=${REPORT_WINDOW_SIZE:-1200,3300}
if [[ -z "$chromium" || ! -x "$chromium" ]]; then
  echo "check-report: chromium not found (apt-get install -y chromium, or set CHROMIUM)" >&2
  exit 2
fi
if [[ ! -s "$report" ]]; then
  echo "check-report: $report: missing or empty" >&2
  exit 2
fi
report_url="file://$(realpath "$report")"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Flags: no sandbox (containers), no GPU, and nothing that phones home, so a report that needs
# the network cannot render by accident; --enable-logging=stderr makes console errors visible.
flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run
  --disable-background-networking --disable-component-update --disable-sync
  --disable-extensions --hide-scrollbars --enable-logging=stderr --v=0
  --user-data-dir="$work/profile")

fail() {
  echo "check-report: $report: $*" >&2
  exit 1
}

# One run dumps the DOM after parsing and layout and, when asked, takes the screenshot.
extra=()
if [[ -n "$screenshot" ]]; then
  out=$(realpath -m "$screenshot")
  rm -f "$out"
  extra=(--window-size="$window" --screenshot="$out")
fi
# No D-Bus in containers and CI: say so rather than let Chromium retry the connection.
if ! DBUS_SESSION_BUS_ADDRESS=disabled: "$chromium" "${flags[@]}" "${extra[@]}" --dump-dom \
  "$report_url" >"$work/dom.html" 2>"$work/chromium.log"; then
  cat "$work/chromium.log" >&2
  fail "chromium exited with an error"
fi
[[ -s "$work/dom.html" ]] || { cat "$work/chromium.log" >&2; fail "empty DOM"; }
grep -q "</body>" "$work/dom.html" || fail "the DOM has no </body>: the page did not load"
# Console messages (script errors, failed resource loads) appear as CONSOLE lines.
if grep -E "CONSOLE|Failed to load resource|net::ERR_" "$work/chromium.log" >"$work/console.txt"; then
  cat "$work/console.txt" >&2
  fail "the page logged errors"
fi
# A self-contained report references nothing outside itself.
if grep -Eo "(src|href)=\"(https?:)?//[^\"]*" "$work/dom.html" | head -5 >"$work/remote.txt" &&
  [[ -s "$work/remote.txt" ]]; then
  cat "$work/remote.txt" >&2
  fail "the report references remote resources"
fi
if [[ -n "$screenshot" ]]; then
  [[ -s "$out" ]] || fail "no screenshot written to $out"
  [[ "$(head -c 8 "$out" | od -An -tx1 | tr -d ' \n')" == "89504e470d0a1a0a" ]] ||
    fail "$out is not a PNG"
fi
echo "check-report: $report renders ($(wc -c <"$work/dom.html") bytes of DOM)"
