#!/bin/sh
# Every public header of libtribodyn compiles on its own: a one-line file
# that includes it, with -I core only, as C11 and as C++17, warnings as
# errors. A header that leans on an include its user happens to have made
# first, uses a C-only construct, or lacks its extern "C" guards (a C++
# caller would link against mangled names: checked by the symbol a one-line
# C++ file references) fails here.
#   CC, CXX     the compilers (default cc, c++)
#   TD_CORE_DIR the directory of the headers (core/)
#   the headers, as arguments (full paths: TD_PUBLIC_HEADERS)
set -u
: "${TD_CORE_DIR:?}"
cc=${CC:-cc}
cxx=${CXX:-c++}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
if [ $# = 0 ]; then
    echo "FAIL: no headers given" >&2
    exit 1
fi
fails=0
for h in "$@"; do
    name=$(basename "$h")
    printf '#include "%s"\n' "$name" >"$tmp/one.c"
    cp "$tmp/one.c" "$tmp/one.cpp"
    if ! out=$("$cc" -std=c11 -Wall -Wextra -Werror -pedantic -fsyntax-only -I "$TD_CORE_DIR" "$tmp/one.c" 2>&1); then
        echo "FAIL: $name does not compile on its own as C11:" >&2
        echo "$out" >&2
        fails=$((fails + 1))
    fi
    if ! out=$("$cxx" -std=c++17 -Wall -Wextra -Werror -pedantic -fsyntax-only -I "$TD_CORE_DIR" "$tmp/one.cpp" 2>&1); then
        echo "FAIL: $name does not compile on its own as C++17:" >&2
        echo "$out" >&2
        fails=$((fails + 1))
    fi
    # C linkage: the header's first function, called from C++, must be an
    # unmangled symbol in the object file
    fn=$(grep -o '^[a-z_ ]*[ *]\(td_[a-z0-9_]*\)(' "$h" | head -1 | sed 's/.*[ *]\(td_[a-z0-9_]*\)($/\1/')
    if [ -n "$fn" ]; then
        printf '#include "%s"\nvoid *td_test_ref(void);\nvoid *td_test_ref(void) { return (void *)&%s; }\n' \
            "$name" "$fn" >"$tmp/ref.cpp"
        if ! "$cxx" -std=c++17 -c -I "$TD_CORE_DIR" "$tmp/ref.cpp" -o "$tmp/ref.o" 2>"$tmp/err"; then
            echo "FAIL: $name: taking &$fn from C++ does not compile: $(cat "$tmp/err")" >&2
            fails=$((fails + 1))
        elif ! nm -u "$tmp/ref.o" | grep -qw "$fn"; then
            echo "FAIL: $name: $fn has C++ linkage (no extern \"C\" guard): $(nm -u "$tmp/ref.o" | grep "$fn")" >&2
            fails=$((fails + 1))
        fi
    fi
    [ "$fails" = 0 ] && echo "ok: $name (C11, C++17${fn:+, C linkage of $fn})"
done
if [ "$fails" != 0 ]; then
    echo "$fails problem(s)" >&2
    exit 1
fi
echo "all $# public headers compile on their own as C11 and C++17"
