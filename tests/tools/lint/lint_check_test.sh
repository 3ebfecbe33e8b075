#!/usr/bin/env bash
# lint_check_test.sh KIND SOURCE_DIR WORK_DIR: one check of tools/test on a bad and a good
# scratch file in WORK_DIR (never in the source tree). KIND: format, tidy or license.
set -uo pipefail
kind=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }

# expect STATUS PATTERN CMD...: CMD exits STATUS and, for a failure, prints PATTERN.
expect() {
  local want=$1 pattern=$2; shift 2
  local out rc
  out=$("$@" 2>&1); rc=$?
  echo "$ $* -> $rc"; echo "$out" | tail -5
  [ "$rc" -eq "$want" ] || fail "exit $rc, expected $want"
  if [ -n "$pattern" ]; then echo "$out" | grep -qE -- "$pattern" || fail "output lacks /$pattern/"; fi
}

case "$kind" in
  format)
    printf 'int  twice( int x ){return 2*x;}\n' >"$work/bad.cpp"
    expect 1 'bad\.cpp:1:.*clang-format-violations' "$src/tools/format" --check "$work/bad.cpp"
    cp "$work/bad.cpp" "$work/good.cpp"
    expect 0 '' "$src/tools/format" --apply "$work/good.cpp"
    [ "$(cat "$work/good.cpp")" = "int twice(int x) { return 2 * x; }" ] || fail "--apply wrote: $(cat "$work/good.cpp")"
    expect 0 '' "$src/tools/format" --check "$work/good.cpp"
    ;;
  tidy)
    # strcmp's result tested as a bool means "different", the classic inverted test.
    printf '#include <string.h>\nint differ(const char* a, const char* b) {\n  if (strcmp(a, b)) return 1;\n  return 0;\n}\n' >"$work/bad.cpp"
    printf '#include <string.h>\nint differ(const char* a, const char* b) {\n  if (strcmp(a, b) != 0) return 1;\n  return 0;\n}\n' >"$work/good.cpp"
    printf '[\n' >"$work/compile_commands.json"
    # As CMake writes it: one key a line, "directory", "command", "file" (tools/tidy reads that).
    for f in bad good; do
      printf '{\n  "directory": "%s",\n  "command": "c++ -std=gnu++14 -c %s.cpp",\n  "file": "%s/%s.cpp"\n}%s\n' \
        "$work" "$f" "$work" "$f" "$([ $f = bad ] && echo ,)" >>"$work/compile_commands.json"
    done
    printf ']\n' >>"$work/compile_commands.json"
    # --no-cache: clang-tidy itself runs (a replayed result would prove only the cache).
    expect 1 'bad\.cpp:3:.*\[bugprone-suspicious-string-compare' "$src/tools/tidy" --no-cache -p "$work" "$work/bad.cpp"
    expect 0 '' "$src/tools/tidy" --no-cache -p "$work" "$work/good.cpp"
    # The cache: a second run replays the finding without clang-tidy, and still fails.
    export QUAD_TIDY_CACHE="$work/cache"
    expect 1 'bad\.cpp:3:.*\[bugprone-suspicious-string-compare' "$src/tools/tidy" -p "$work" "$work/bad.cpp"
    expect 1 '1 findings in 1 files \(1 replayed from the cache\)' "$src/tools/tidy" -p "$work" "$work/bad.cpp"
    ;;
  license)
    printf 'int twice(int x) { return 2 * x; }\n' >"$work/bad.cpp"
    printf '#!/bin/sh\necho hi\n' >"$work/bad.sh"
    expect 1 'bad\.cpp: line 1' "$src/tools/license-headers" --check "$work/bad.cpp"
    expect 1 'bad\.sh: line 2' "$src/tools/license-headers" --check "$work/bad.sh"
    expect 0 '' "$src/tools/license-headers" --apply "$work/bad.cpp" "$work/bad.sh"
    [ "$(head -n 1 "$work/bad.cpp")" = "// SPDX-License-Identifier: BSD-3-Clause" ] || fail "C++ line: $(head -n 1 "$work/bad.cpp")"
    [ "$(sed -n 2p "$work/bad.sh")" = "# SPDX-License-Identifier: BSD-3-Clause" ] || fail "shell line 2: $(sed -n 2p "$work/bad.sh")"
    [ "$(head -n 1 "$work/bad.sh")" = "#!/bin/sh" ] || fail "the shebang moved"
    expect 0 '' "$src/tools/license-headers" --check "$work/bad.cpp" "$work/bad.sh"
    ;;
  *) fail "unknown kind $kind" ;;
esac
echo "PASS: $kind"
