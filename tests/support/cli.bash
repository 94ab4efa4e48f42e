# The preamble of every end-to-end script in tests/cli/, sourced as
#   source "$(dirname "$0")/../support/cli.bash" "$@"
# CTest runs each script with the nerp executable as its only argument (tests/CMakeLists.txt).
# Defines: nerp (that executable), root (the repository), here (tests/cli), tmp (a scratch
# folder, removed when the script exits), fail MESSAGE (prints FAIL: MESSAGE, exits 1).
set -u
nerp="$1"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
here="$root/tests/cli"
tmp=$(mktemp -d)
trap '[[ -n "${KEEP_TMP:-}" ]] || rm -rf "$tmp"' EXIT
fail() {
  echo "FAIL: $*"
  exit 1
}
