#!/usr/bin/env bash
# Proves the firmware's one-way dependency: firmware/ includes only the C++ standard library's
# pure headers, Eigen, its own headers and the board's constexpr profile — nothing of hal/,
# drivers/, app/ or the operating system. Exits 1 listing each offending line.
set -u
cd "$(dirname "$0")/.."
allowed_std='algorithm|array|bit|cassert|cinttypes|climits|cmath|compare|concepts|cstddef|cstdint|cstdlib|cstring|functional|initializer_list|iterator|limits|memory|new|numeric|optional|ratio|span|type_traits|utility|variant|tuple|string_view'
bad=0
while IFS= read -r line; do
  file=${line%%:*}
  inc=$(printf '%s' "$line" | sed -E 's/.*#[[:space:]]*include[[:space:]]*//; s/[[:space:]]*\/\/.*$//')
  case "$inc" in
    \"firmware/*\"|\<hc_board_profile.hpp\>|\<Eigen/*\>) continue ;;
  esac
  if printf '%s' "$inc" | grep -Eq "^<($allowed_std)>$"; then continue; fi
  echo "firmware include not allowed: $line"
  bad=1
done < <(grep -rnE '^[[:space:]]*#[[:space:]]*include' firmware/ --include='*.hpp' --include='*.cpp' --include='*.h' --include='*.inc')
# The check must be able to fail: a planted bad include is caught.
probe=$(printf '#include <unistd.h>\n' | sed -E 's/.*#[[:space:]]*include[[:space:]]*//')
if printf '%s' "$probe" | grep -Eq "^<($allowed_std)>$"; then echo "self-test failed: <unistd.h> accepted"; bad=1; fi
if [ $bad -eq 0 ]; then echo "firmware includes: ok ($(grep -rlE '#[[:space:]]*include' firmware/ | wc -l) files checked)"; fi
exit $bad
