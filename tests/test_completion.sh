#!/bin/sh
# The bash completion (completions/tribodyn) driven as bash drives it: the
# script sourced in a bash without start-up files, COMP_WORDS, COMP_CWORD,
# COMP_LINE and COMP_POINT set for a command line, the function that
# `complete -p tribodyn` names called, COMPREPLY checked against what the
# command-line contract (DESIGN.md) and the presets on disk say it must hold.
#   TD_BINARY      the tribodyn binary
#   TD_SOURCE_DIR  the source tree (completions/tribodyn)
set -eu
: "${TD_BINARY:?}" "${TD_SOURCE_DIR:?}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
mkdir -p "$tmp/bin" "$tmp/home/.config/tribodyn/presets" "$tmp/work/outdir"
ln -s "$TD_BINARY" "$tmp/bin/tribodyn"
# a user's own preset (the XDG directory) and one in the current directory
: >"$tmp/home/.config/tribodyn/presets/rattle-mine.ini"
: >"$tmp/work/local-case.ini"
: >"$tmp/work/outfile.csv"

cd "$tmp/work"
env -i PATH="$tmp/bin:/usr/bin:/bin" HOME="$tmp/home" TRIBODYN_CACHE_DIR="$tmp/cache" \
    bash --norc --noprofile -s "$TD_SOURCE_DIR/completions/tribodyn" <<'EOF'
set -u
. "$1"
fails=0

spec=$(complete -p tribodyn)
echo "$spec"
case $spec in
*"-F "*) fn=${spec#*-F }; fn=${fn%% *} ;;
*) echo "FAIL: complete -p tribodyn names no function"; exit 1 ;;
esac

# Sets COMP_* for a command line (the cursor at its end), splitting it as
# readline does with the default COMP_WORDBREAKS (blanks, and = as a word
# of its own), and calls the completion function.
comp()
{
    COMP_LINE=$1
    COMP_POINT=${#COMP_LINE}
    COMP_WORDS=()
    local w rest
    for w in $COMP_LINE; do
        while [[ $w == *=* ]]; do
            [[ -n ${w%%=*} ]] && COMP_WORDS+=("${w%%=*}")
            COMP_WORDS+=("=")
            w=${w#*=}
        done
        [[ -n $w ]] && COMP_WORDS+=("$w")
    done
    [[ $COMP_LINE == *" " ]] && COMP_WORDS+=("")
    COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
    COMPREPLY=()
    "$fn" tribodyn "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD - 1]:-}"
    printf '%-45s -> %s\n' "'$COMP_LINE'" "$(printf '%s ' "${COMPREPLY[@]}")"
}

# the replies are exactly these words (in any order)
exactly()
{
    local want got
    want=$(printf '%s\n' "$@" | sort)
    got=$(printf '%s\n' "${COMPREPLY[@]}" | sort)
    if [[ $want != "$got" ]]; then
        echo "FAIL: '$COMP_LINE': expected exactly [$(echo $want)], got [$(echo $got)]"
        fails=$((fails + 1))
    fi
}

# the replies hold these words
has()
{
    local w r found
    for w in "$@"; do
        found=0
        for r in "${COMPREPLY[@]}"; do [[ $r == "$w" ]] && found=1; done
        if ((!found)); then
            echo "FAIL: '$COMP_LINE': expected '$w' among [${COMPREPLY[*]}]"
            fails=$((fails + 1))
        fi
    done
}

# the replies hold none of these words
lacks()
{
    local w r
    for w in "$@"; do
        for r in "${COMPREPLY[@]}"; do
            if [[ $r == "$w" ]]; then
                echo "FAIL: '$COMP_LINE': '$w' should not be offered"
                fails=$((fails + 1))
            fi
        done
    done
}

# the cases of the issue
comp "tribodyn r";                         exactly run
comp "tribodyn run --mo";                  exactly --model
comp "tribodyn run --model ";              has conventional stiffness normal tangential enhanced all; lacks --csv
comp "tribodyn run --preset ra";           has rattle rattle-mine; lacks table1
comp "tribodyn run --set solver.per";      exactly solver.periods=
comp "tribodyn figures --format ";         exactly png svg pdf
comp "tribodyn run --csv out";             exactly outdir outfile.csv
comp "tribodyn figures --out out";         exactly outdir

# the commands, and help COMMAND
comp "tribodyn ";                          has run ehl film figures sweep map tui bench help; lacks complete
comp "tribodyn help fi";                   exactly film figures
# options: those of the command only
comp "tribodyn sweep --dir";               exactly --direction
comp "tribodyn map --x-";                  exactly --x-from --x-to --x-steps
comp "tribodyn ehl --";                    has --at --newtonian --nodes --csv --json --preset --set --help; lacks --model
comp "tribodyn run --json --c";            exactly --csv
# presets from the whole search path, the current directory included
comp "tribodyn film --preset ";            has table1 rattle rattle-mine kahraman-singh local-case
# the values of enumerations, for the command that takes them
comp "tribodyn sweep --direction ";        exactly up down both
comp "tribodyn sweep --continuation ";     exactly on off
comp "tribodyn map --continuation ";       exactly up down both off
comp "tribodyn sweep --model ";            exactly conventional stiffness normal tangential enhanced
comp "tribodyn run --film-stiffness ";     exactly on off
comp "tribodyn sweep --compare ";          exactly conventional
comp "tribodyn ehl --at ";                 has approach pitch recession
comp "tribodyn tui --images ";             exactly off sixel kitty
comp "tribodyn figures --group ";          exactly paper beyond all
comp "tribodyn run --model=enh";           exactly enhanced
# keys of --set, then the values of an enumerated key after the =
comp "tribodyn run --set operating.torq";  exactly operating.torque_pinion_nm=
comp "tribodyn run --set solver.integrator=ar"; exactly arkode
comp "tribodyn run --set model.film_stiffness="; exactly on off
# --param, --x and --y: numeric keys and the derived ratios, no switches
comp "tribodyn sweep --param omega";       exactly omega_e
comp "tribodyn sweep --param model.";      has model.mesh_damping_ratio; lacks model.film_stiffness model.mesh_stiffness
comp "tribodyn map --y operating.sp";      exactly operating.speed_pinion_rpm
# a number has no words; a flag's next word is an option
comp "tribodyn run --periods ";            exactly
comp "tribodyn run --no-cache --pe";       exactly --periods

if ((fails)); then
    echo "$fails check(s) failed"
    exit 1
fi
echo "all completion checks passed"
EOF
