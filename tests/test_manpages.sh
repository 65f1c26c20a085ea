#!/bin/sh
# The man pages and the guide keep to the program, as test_guide does for the
# preset keys: for every command,
#   - man/tribodyn-CMD.1 exists, and its OPTIONS section documents every
#     option that `tribodyn CMD --help` lists and no other (no stale one);
#   - every --word the help text prints appears in the page;
#   - docs/guide.md names every option of the help in the command's section
#     (### CMD) or in Common options;
#   - the option parser accepts every option of the page and of the help
#     (tribodyn CMD --help --OPT, or --OPT=1 for one that takes a value);
# tribodyn(1) documents tribodyn's own options (--help, --version) and only
# options some command has; every page renders without a groff warning.
# The check is then run on copies with one option deleted and one stale
# option added, which it must refuse: a check that cannot fail checks nothing.
#   TD_BINARY      the tribodyn binary
#   TD_SOURCE_DIR  the source tree (man/, docs/guide.md)
#   GROFF          groff, for the rendering check (empty: not checked)
set -u
: "${TD_BINARY:?}" "${TD_SOURCE_DIR:?}"
bin=$TD_BINARY
man=$TD_SOURCE_DIR/man
guide=$TD_SOURCE_DIR/docs/guide.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
export TRIBODYN_CACHE_DIR="$tmp/cache"
quiet=0

say()
{
    [ "$quiet" = 1 ] || printf '%s\n' "$*" >&2
}

# the options a page documents: the --words of the lines that open an entry
# (the line after .TP) in its OPTIONS section, roff's \- read as -
page_options()
{
    awk '/^\.SH /{ins = ($0 ~ /^\.SH OPTIONS/)} ins && prev == ".TP" {print} {prev = $0}' "$1" |
        grep -o '\\-\\-[a-z0-9]*\(\\-[a-z0-9]*\)*' | sed 's/\\-/-/g' | sort -u
}

# every --word in a page's text
page_words()
{
    grep -o '\\-\\-[a-z0-9]*\(\\-[a-z0-9]*\)*' "$1" | sed 's/\\-/-/g' | sort -u
}

# the options of CMD's --help (tribodyn complete reads them out of it), and
# every --word of the help text
help_options()
{
    "$bin" complete options "$1" | sort -u
}
help_words()
{
    "$bin" "$1" --help | grep -o -- '--[a-z][a-z0-9-]*' | sed 's/-*$//' | sort -u
}

# the guide's text for CMD: its ### section and Common options
guide_text()
{
    awk -v sec="### $1" '
        /^## / {ins = ($0 == "## Common options")}
        /^### / {ins = ($0 == sec)}
        ins' "$2"
}

accepted()
{
    "$bin" "$1" --help "$2" >/dev/null 2>&1 || "$bin" "$1" --help "$2=1" >/dev/null 2>&1
}

# check_command CMD PAGE GUIDE: 0 if they agree, else the number of problems
check_command()
{
    cmd=$1 page=$2 g=$3 bad=0
    if [ ! -f "$page" ]; then
        say "FAIL: $cmd: no man page $page"
        return 1
    fi
    help_options "$cmd" >"$tmp/help"
    page_options "$page" >"$tmp/page"
    if [ ! -s "$tmp/help" ]; then
        say "FAIL: $cmd: tribodyn complete options $cmd found no option in --help"
        bad=$((bad + 1))
    fi
    for o in $(comm -23 "$tmp/help" "$tmp/page"); do
        say "FAIL: $cmd: $o is in tribodyn $cmd --help but not in the OPTIONS of $page"
        bad=$((bad + 1))
    done
    for o in $(comm -13 "$tmp/help" "$tmp/page"); do
        say "FAIL: $cmd: $o is documented in $page but tribodyn $cmd --help does not list it"
        bad=$((bad + 1))
    done
    page_words "$page" >"$tmp/words"
    for o in $(help_words "$cmd" | comm -23 - "$tmp/words"); do
        say "FAIL: $cmd: the help text names $o, the page $page does not"
        bad=$((bad + 1))
    done
    guide_text "$cmd" "$g" >"$tmp/guide"
    for o in $(cat "$tmp/help"); do
        if ! grep -q -- "$o\([^a-z0-9-]\|\$\)" "$tmp/guide"; then
            say "FAIL: $cmd: $o is not in docs/guide.md (### $cmd or Common options)"
            bad=$((bad + 1))
        fi
    done
    for o in $(sort -u "$tmp/help" "$tmp/page"); do
        if ! accepted "$cmd" "$o"; then
            say "FAIL: $cmd: tribodyn $cmd does not accept $o"
            bad=$((bad + 1))
        fi
    done
    return $bad
}

fails=0
commands=$("$bin" complete commands | grep -v '^help$')
if [ -z "$commands" ]; then
    echo "FAIL: tribodyn complete commands lists no command" >&2
    exit 1
fi
for cmd in $commands; do
    check_command "$cmd" "$man/tribodyn-$cmd.1" "$guide"
    n=$?
    fails=$((fails + n))
    [ "$n" = 0 ] && echo "ok: $cmd: $(help_options "$cmd" | wc -l) options in --help, tribodyn-$cmd.1 and the guide"
done

# tribodyn(1): tribodyn's own options, and none that no command has
"$bin" complete options | sort -u >"$tmp/top"
page_options "$man/tribodyn.1" >"$tmp/toppage"
for o in $(comm -23 "$tmp/top" "$tmp/toppage"); do
    echo "FAIL: tribodyn(1) does not document $o (tribodyn --help)" >&2
    fails=$((fails + 1))
done
for cmd in $commands; do help_options "$cmd"; done | cat - "$tmp/top" | sort -u >"$tmp/all"
for o in $(comm -23 "$tmp/toppage" "$tmp/all"); do
    echo "FAIL: tribodyn(1) documents $o, which no command's --help lists" >&2
    fails=$((fails + 1))
done
[ -s "$tmp/toppage" ] && echo "ok: tribodyn.1: $(wc -l <"$tmp/toppage") options, each of tribodyn or of a command"

# tribodyn(1)'s ENVIRONMENT names every variable the program reads
vars=$(cat "$TD_SOURCE_DIR"/app/*.c "$TD_SOURCE_DIR"/core/*.c "$TD_SOURCE_DIR"/render/*.c |
    grep -o 'getenv("[A-Za-z_][A-Za-z0-9_]*")' | sed 's/getenv("\(.*\)")/\1/' | sort -u)
awk '/^\.SH /{ins = ($0 ~ /^\.SH ENVIRONMENT/)} ins' "$man/tribodyn.1" >"$tmp/env"
for v in $vars; do
    if ! grep -q "\(^\|[ \"]\)$v\([ \",]\|\$\)" "$tmp/env"; then
        echo "FAIL: tribodyn(1) ENVIRONMENT does not name $v, which the program reads (getenv)" >&2
        fails=$((fails + 1))
    fi
done
[ -n "$vars" ] && echo "ok: tribodyn.1 names the $(echo "$vars" | wc -l) environment variables the program reads"

# every page names the version the program reports (CMakeLists.txt's
# project VERSION, through tribodyn --version), in its .TH line
version=$("$bin" --version | sed -n 's/^tribodyn //p')
for p in "$man"/*.1; do
    if ! grep -q "^\.TH [^ ]* 1 [^ ]* \"tribodyn $version\" " "$p"; then
        echo "FAIL: $p: its .TH line does not name tribodyn $version (tribodyn --version): $(grep '^\.TH' "$p")" >&2
        fails=$((fails + 1))
    fi
done
echo "ok: every page is of tribodyn $version"

# every page renders, without a warning
if [ -n "${GROFF:-}" ] && [ -x "$GROFF" ]; then
    for p in "$man"/*.1; do
        out=$("$GROFF" -man -Tutf8 -ww -z "$p" 2>&1)
        if [ -n "$out" ]; then
            echo "FAIL: $p: groff says: $out" >&2
            fails=$((fails + 1))
        fi
    done
    set -- "$man"/*.1
    echo "ok: $# pages render without a groff warning"
else
    echo "note: groff not found: the rendering is not checked (scripts/setup-deps installs groff-base)"
fi

# the check refuses a page that lacks an option, one with a stale option,
# and a guide that lacks one
quiet=1
sed '/^\.BI \\-\\-periods " N"$/d' "$man/tribodyn-run.1" >"$tmp/missing.1"
if grep -q 'periods " N"' "$tmp/missing.1" || check_command run "$tmp/missing.1" "$guide"; then
    echo "FAIL: self-test: a page without --periods passed" >&2
    fails=$((fails + 1))
fi
sed 's/^\.B \\-\\-json$/.B \\-\\-json\n.TP\n.B \\-\\-stale/' "$man/tribodyn-run.1" >"$tmp/stale.1"
if ! grep -q 'stale' "$tmp/stale.1" || check_command run "$tmp/stale.1" "$guide"; then
    echo "FAIL: self-test: a page with a stale --stale passed" >&2
    fails=$((fails + 1))
fi
sed 's/--poincare-csv/--p-csv/g' "$guide" >"$tmp/guide.md"
if check_command sweep "$man/tribodyn-sweep.1" "$tmp/guide.md"; then
    echo "FAIL: self-test: a guide without --poincare-csv passed" >&2
    fails=$((fails + 1))
fi
quiet=0
echo "ok: self-test: a missing option, a stale option and a guide without an option are refused"

if [ "$fails" != 0 ]; then
    echo "$fails problem(s)" >&2
    exit 1
fi
echo "the man pages, the guide and --help agree"
