# tests/check_temp_files.sh — no test makes scratch files of its own in /tmp: all go through the helpers that remove them, passed or failed.
# The helpers: tests/support/temp_dir.hpp (C++ TempDir: mkdtemp, remove_all in its destructor),
# hc_io_lib.temp_dir() (Python: removed at exit), lib.sh's $TMP (shell: rm -rf on EXIT), and
# tempfile.TemporaryDirectory / NamedTemporaryFile, which remove themselves. Any other line of a
# test (fuzz harnesses excepted) that names /tmp or makes a temporary name (mkdtemp, mkstemp,
# mktemp, tmpnam, tmpfile, temp_directory_path, gettempdir, delete=False) is listed with its
# file:line, exit 1. It reads the sources only, so tests running in parallel cannot make it flake.
# Not seen here: a path from a configuration default (board/host-sim's storage.dir is in /tmp), so
# a test that starts the appliance on a board sets its own storage.dir.
set -u
cd "$(dirname "$0")/.."
pattern='mkdtemp|mkstemp|mktemp|tmpnam|tmpfile[[:space:]]*\(|temp_directory_path|gettempdir|delete[[:space:]]*=[[:space:]]*False|/tmp\b'
# The helpers themselves (and this check and the helper's test) may.
helpers=" tests/support/temp_dir.hpp tests/unit/support/temp_dir_test.cpp tests/integration/hc_io_lib.py tests/integration/lib.sh tests/check_temp_files.sh "
# file|text: a line of that file containing that text names a path in /tmp that nothing creates.
allowed=(
  "tests/unit/io/console_test.cpp|/tmp/x/site.conf"  # the console's save path on an appliance without storage
)
is_allowed() {
  local a
  for a in "${allowed[@]}"; do
    [ "$1" = "${a%%|*}" ] && case "$2" in *"${a#*|}"*) return 0 ;; esac
  done
  return 1
}
bad=0
files=0
while IFS= read -r -d '' file; do
  files=$((files + 1))
  case "$helpers" in *" $file "*) continue ;; esac
  while IFS= read -r hit; do
    is_allowed "$file" "$hit" && continue
    echo "scratch file not made through a self-removing helper: $file:$hit"
    bad=1
  done < <(grep -nE "$pattern" "$file")
done < <(find tests -path tests/fuzz -prune -o -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.py' \
  -o -name '*.sh' -o -name 'CMakeLists.txt' \) -print0 | sort -z)
# The check must be able to fail: planted lines are caught, the helpers' own uses are not.
for probe in 'char t[] = "/tmp/hc_x_XXXXXX";' 'mkdtemp(t)' 'd = tempfile.mkdtemp(prefix="x")' 'TMP=$(mktemp -d)' \
  'fs::temp_directory_path() / "x"' 'tempfile.NamedTemporaryFile(delete=False)' 'out = "/tmp"'; do
  printf '%s\n' "$probe" | grep -qE "$pattern" || { echo "self-test failed: not caught: $probe"; bad=1; }
done
for probe in 'const hc::test::TempDir tmp("hc_x_");' 'with tempfile.TemporaryDirectory(prefix="x") as d:' \
  'tmp = L.temp_dir("hc-x-")' '"$TMP/store"' 'std::string tmpl;'; do
  printf '%s\n' "$probe" | grep -qE "$pattern" && { echo "self-test failed: caught: $probe"; bad=1; }
done
is_allowed tests/unit/io/other_test.cpp 'x = "/tmp/x/site.conf";' && { echo "self-test failed: allowed in another file"; bad=1; }
if [ $bad -eq 0 ]; then echo "test scratch files: ok ($files files checked)"; fi
exit $bad
