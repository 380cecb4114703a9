# Sourced by the CLI test scripts after they have read their arguments: a scratch folder that is
# removed on exit, and fail(), which prints why and ends the test.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() {
  echo "FAIL: $*"
  exit 1
}
# qemu_bench FIRMWARE: writes $work/qemu.yaml, the QEMU bench (fixtures/benches/qemu.yaml) running
# FIRMWARE; skips the test (77) without the image or without QEMU. Needs $src.
qemu_bench() {
  [ -f "$1" ] || {
    echo "skipped: no QEMU firmware image at $1"
    exit 77
  }
  command -v qemu-system-arm >/dev/null || {
    echo "skipped: qemu-system-arm not installed"
    exit 77
  }
  sed "s|^  firmware: .*|  firmware: $1|" "$src/fixtures/benches/qemu.yaml" >"$work/qemu.yaml"
}
