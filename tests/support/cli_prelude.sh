# Sourced by the CLI test scripts after they have read their arguments: a scratch folder that is
# removed on exit, and fail(), which prints why and ends the test.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() {
  echo "FAIL: $*"
  exit 1
}
