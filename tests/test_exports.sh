#!/bin/sh
# libtribodyn.so exports exactly the public API:
# - the dynamic symbols it defines (nm -D --defined-only, but for its version
#   node) are the functions the public headers declare: a declared function
#   that is not exported, and any other exported symbol, fail;
# - core/libtribodyn.map lists the same functions (no stale entry);
# - a public header includes only public headers (the installed
#   include/tribodyn/ is complete on its own).
# Usage: test_exports.sh NM LIBRARY MAP HEADER...   (tests/CMakeLists.txt)
set -u
fail() { echo "FAIL: $*" >&2; exit 1; }
[ $# -ge 4 ] || fail "usage: test_exports.sh NM LIBRARY MAP HEADER..."
NM=$1 LIB=$2 MAP=$3
shift 3
[ -f "$LIB" ] || fail "$LIB is missing"
[ -f "$MAP" ] || fail "$MAP is missing"
T=$(mktemp -d /tmp/td-test-exports.XXXXXX) || exit 1
trap 'rm -rf "$T"' EXIT

# The names of the functions a header declares, one a line: comments,
# string literals, preprocessor lines (macros, include guards) and the
# #ifdef __cplusplus blocks (extern "C" { and its }) dropped, then every {...} block (struct bodies, the bodies of static inline
# functions), then in each declaration left (text up to a ';' or a block) the
# first td_NAME followed by '(' unless the declaration is static (an inline
# function, compiled into the caller, not exported).
declared() {
    awk '
    BEGIN { incomment = 0; directive = 0; cplusplus = 0 }
    {
        line = $0
        # #ifdef __cplusplus ... #endif holds the extern "C" { and its }: not declarations
        if (line ~ /^[ \t]*#[ \t]*if(def)?[ \t]+(defined[ \t]*\(?[ \t]*)?__cplusplus/) { cplusplus = 1; next }
        if (cplusplus) { if (line ~ /^[ \t]*#[ \t]*endif/) cplusplus = 0; next }
        # a preprocessor line, with its continuations
        if (!incomment && (directive || line ~ /^[ \t]*#/)) { directive = (line ~ /\\$/); next }
        out = ""
        while (line != "") {
            if (incomment) {
                j = index(line, "*/")
                if (!j) { line = ""; break }
                line = substr(line, j + 2); incomment = 0; out = out " "
                continue
            }
            if (!match(line, /\/\*|\/\/|"|\047/)) { out = out line; break }
            out = out substr(line, 1, RSTART - 1); tok = substr(line, RSTART, RLENGTH)
            line = substr(line, RSTART + RLENGTH)
            if (tok == "/*") incomment = 1
            else if (tok == "//") line = ""
            else { # a literal: to its closing quote, escapes skipped
                rest = line; gsub(/\\./, "__", rest)
                j = index(rest, tok); line = (j ? substr(line, j + 1) : ""); out = out " 0 "
            }
        }
        text = text out " "
    }
    END {
        # blocks, innermost first, become the end of a declaration
        while (gsub(/\{[^{}]*\}/, ";", text)) ;
        m = split(text, decl, ";")
        for (k = 1; k <= m; k++) {
            if (decl[k] ~ /(^|[^a-zA-Z0-9_])static[^a-zA-Z0-9_]/) continue
            if (match(decl[k], /td_[a-z0-9_]+[ \t]*\(/)) {
                name = substr(decl[k], RSTART, RLENGTH); sub(/[ \t]*\($/, "", name); print name
            }
        }
    }' "$1"
}

: > "$T/declared"
for h in "$@"; do
    [ -f "$h" ] || fail "public header $h is missing"
    # includes in quotes name headers beside it: each must be public too
    sed -n 's/^[ \t]*#[ \t]*include[ \t]*"\([^"]*\)".*/\1/p' "$h" > "$T/includes"
    while read -r inc; do
        public=no
        for p in "$@"; do [ "${p##*/}" = "$inc" ] && public=yes; done
        [ $public = yes ] || fail "public header ${h##*/} includes $inc, which is not public (not installed)"
    done < "$T/includes"
    declared "$h" >> "$T/declared"
done
sort -u "$T/declared" -o "$T/declared"

# the map's global names (its comments dropped)
sed 's:/\*.*\*/::; /\/\*/,/\*\//d' "$MAP" | sed -n 's/^[ \t]*\(td_[a-z0-9_]*\)[ \t]*;.*/\1/p' | sort -u > "$T/mapped"

# the defined dynamic symbols but the version node (type A); nm shows a
# symbol's version after an @
"$NM" -D --defined-only "$LIB" > "$T/nm" || fail "$NM -D --defined-only $LIB failed"
awk '$2 != "A" { sub(/@.*/, "", $3); print $3 }' "$T/nm" | sort -u > "$T/exported"

nd=$(wc -l < "$T/declared") nm=$(wc -l < "$T/mapped") ne=$(wc -l < "$T/exported")
echo "public headers: $# files, $nd functions declared; $(basename "$MAP"): $nm; $(basename "$LIB") exports $ne"
[ "$nd" -gt 0 ] || fail "no function found in the public headers (the parser is broken)"
grep -qx td_strerror "$T/declared" || fail "td_strerror (td_status.h) not found among the declarations: the parser is broken"

status=0
report() { # report FILE WHAT: each line of FILE, then fail
    if [ -s "$1" ]; then
        echo "FAIL: $2:" >&2
        sed 's/^/  /' "$1" >&2
        status=1
    fi
}
comm -23 "$T/declared" "$T/exported" > "$T/d-e"
comm -13 "$T/declared" "$T/exported" > "$T/e-d"
comm -23 "$T/declared" "$T/mapped" > "$T/d-m"
comm -13 "$T/declared" "$T/mapped" > "$T/m-d"
report "$T/d-e" "declared in a public header but not exported by $(basename "$LIB") (add it to $(basename "$MAP"), or define it)"
report "$T/e-d" "exported by $(basename "$LIB") but declared in no public header (internal: keep it out of $(basename "$MAP"))"
report "$T/d-m" "declared in a public header but not in $(basename "$MAP")"
report "$T/m-d" "in $(basename "$MAP") but declared in no public header"
[ $status -eq 0 ] && echo "ok: the exports, the map and the public headers agree"
exit $status
