#!/usr/bin/env bash
# ci/gen_config_doc.sh HEADCOUNT [--check] — (re)writes docs/config.md from `headcount keys --markdown`;
# with --check, fails when docs/config.md is out of date instead.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:?usage: gen_config_doc.sh HEADCOUNT [--check]}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
{
  cat docs/config.head.md
  "$bin" keys --markdown
} > "$out"
if [ "${2:-}" = "--check" ]; then
  diff -u docs/config.md "$out" >/dev/null || { echo "docs/config.md is out of date: run ci/gen_config_doc.sh $bin"; diff -u docs/config.md "$out" | head -20; exit 1; }
  echo "docs/config.md: up to date"
else
  cp "$out" docs/config.md
fi
