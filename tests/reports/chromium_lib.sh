# Sourced by the headless-Chromium page checks: finds chromium (or exits 77, skipped), gives every
# run a fresh profile, and proves first that the console check can fail: a page with a script error
# must be caught. Needs $artifacts (created here, emptied first).
#   run_chromium PAGE (--dump-dom | --screenshot=PATH) STDERR_FILE
#   console_messages STDERR_FILE
chromium_bin=$(command -v chromium || true)
if [ -z "$chromium_bin" ]; then
  echo "SKIP: chromium is not installed (Debian package 'chromium')"
  exit 77
fi

rm -rf "$artifacts"
mkdir -p "$artifacts"
profiles=$(mktemp -d)
trap 'rm -rf "$profiles"' EXIT

run_chromium() {
  local profile
  profile=$(mktemp -d -p "$profiles")
  timeout 90 "$chromium_bin" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --user-data-dir="$profile" \
    --enable-logging=stderr --v=0 --window-size=1280,2000 "$2" "file://$1" 2>"$3"
}

console_messages() { grep -E ':CONSOLE[:(]' "$1" || true; }

control="$artifacts/control.html"
printf '<!DOCTYPE html><html><head><link rel="icon" href="data:,"></head><body><script>not_defined();</script></body></html>' >"$control"
run_chromium "$control" --dump-dom "$artifacts/control.err" >/dev/null
if [ -z "$(console_messages "$artifacts/control.err")" ]; then
  echo "FAIL: the console check did not see the control page's script error"
  exit 1
fi
rm -f "$control" "$artifacts/control.err"

# Adds to $failures for each link of PAGE to the network or to a file that does not exist (relative
# to the page), and when PAGE is not self-contained (scripts, remote sources, imported styles or fonts).
check_self_contained() {
  local page=$1 dir href
  dir=$(dirname "$page")
  for href in $(grep -o 'href="[^"]*"' "$page" | sed 's/^href="//; s/"$//' | grep -v '^data:'); do
    case "$href" in
      http:* | https:* | //*) echo "FAIL: $page links the network: $href"; failures=$((failures + 1)) ;;
      *) [ -e "$dir/$href" ] || { echo "FAIL: $page links a missing file: $href"; failures=$((failures + 1)); } ;;
    esac
  done
  if grep -qiE '<script|src="https?:|@import|@font-face' "$page"; then
    echo "FAIL: $page is not self-contained"
    failures=$((failures + 1))
  fi
}
