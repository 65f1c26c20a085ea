#!/bin/sh
# End-to-end test of the explorer in a real terminal: tmux runs it, sends
# keys and reads the screen. Every wait is for a state of the screen (a
# text there or gone), polled, never a fixed sleep; TD_TUI_TIMEOUT (60 s)
# bounds each, generous for slow (sanitizer) builds and a loaded machine.
# A wait after a key waits for a text that key brings, not for one that a
# screen drawn before the key arrived would show as well.
set -u

BIN=${TD_BINARY:?TD_BINARY must name the tribodyn binary}
WORK=$(mktemp -d /tmp/tribodyn-tui-test-XXXXXX)
SOCK="tribodyn-test-$$-0"
STARTS=0
export TRIBODYN_CACHE_DIR="$WORK/cache"
TIMEOUT=${TD_TUI_TIMEOUT:-60}
FAILED=0
# Under ThreadSanitizer (the tsan preset) the explorer's reports would go to
# its stderr, which it sends to a log file it unlinks: to files here,
# printed at the end (a report fails the test)
if [ -n "${TSAN_OPTIONS:-}" ]; then
    export TSAN_OPTIONS="$TSAN_OPTIONS:log_path=$WORK/tsan"
fi

cleanup() {
    tmux -L "$SOCK" kill-server 2>/dev/null
    rm -rf "$WORK"
}
# a server per start: a new one on the socket of one shutting down races
trap cleanup EXIT

screen() { tmux -L "$SOCK" capture-pane -p -t tui 2>/dev/null; }

fail() {
    echo "FAIL: $*"
    echo "---- screen ----"
    screen
    echo "----------------"
    FAILED=1
}

# wait_until CMD...: until CMD succeeds, polled; TIMEOUT bounds the wait (a
# ThreadSanitizer report ends every wait: the explorer will not exit 0)
wait_until() {
    i=0
    while [ $i -lt $((TIMEOUT * 20)) ]; do
        "$@" && return 0
        tsan_reported && return 1
        sleep 0.05
        i=$((i + 1))
    done
    return 1
}
tsan_reported() {
    for f in "$WORK"/tsan.*; do
        [ -e "$f" ] && return 0
    done
    return 1
}
on_screen() { screen | grep -F -q -- "$1"; }
off_screen() { ! on_screen "$1"; }
# wait_for TEXT [absent]: until TEXT is on the screen (or, with "absent", gone)
wait_for() {
    if [ "${2:-}" = absent ]; then
        wait_until off_screen "$1"
    else
        wait_until on_screen "$1"
    fi
}
# the status bar shows the regime only when it is wider than 80 columns
wide_status() { screen | grep -E -q -- '\| (no_impact|single_sided|double_sided) \|'; }
narrow_status() { ! wide_status; }

expect() { wait_for "$1" || fail "expected '$1' on the screen ($2)"; }
keys() { tmux -L "$SOCK" send-keys -t tui "$@"; }

# start TERM LANG EXTRA...: a fresh explorer in an 80x24 window, in $WORK
# (EXTRA: environment settings; TUI_ARGS: more options of tribodyn tui).
# The pane outlives the explorer until the next start or the clean-up kills
# its server, so that the test can read what it left; the sleep only bounds
# how long an orphan lingers if the test itself is killed (it was 30 s: a
# loaded or sanitizer run could find the pane gone before reading it)
TUI_ARGS=""
start() {
    term=$1
    lang=$2
    shift 2
    tmux -L "$SOCK" kill-server 2>/dev/null
    STARTS=$((STARTS + 1))
    SOCK="tribodyn-test-$$-$STARTS"
    tmux -L "$SOCK" -f /dev/null new-session -d -s tui -x 80 -y 24 \
        "cd '$WORK' && env TERM=$term LANG=$lang LC_ALL=$lang TRIBODYN_CACHE_DIR='$TRIBODYN_CACHE_DIR' $* \
         '$BIN' tui --set solver.ehl_nodes=241 $TUI_ARGS; echo EXITED-\$?; sleep $((TIMEOUT + 60))"
    expect "ready" "start-up under TERM=$term LANG=$lang"
}

# ---- UTF-8, 256 colours: the full tour ----
start xterm-256color C.UTF-8
expect "period-1" "the paper's case is computed at start"
expect "conventional" "status bar names the model"
expect "teeth_pinion" "the parameter pane"
expect "x = DTE/b" "the displacement view"

keys s
expect "stiffness S:on N:off T:off" "s toggles the film stiffness"

expect "ready" "the stiffness run finishes"
keys n
expect "S:on N:on T:off" "n toggles the normal damping"
keys t
expect "S:on N:on T:on" "t toggles the tangential damping"
expect "enhanced" "all three: the enhanced model"
wait_for "ready"

keys o
expect "overlay: the conventional model" "o overlays the conventional model"
wait_for "ready"
expect "conventional" "the overlay's legend"

for v in 2:v\ =\ dx/dt 3:d 4:v\ =\ dx/dt 5:Poincar 6:p\ \(GPa\) 7:k_o\ \(N/m\) 8:c_no\ \(N\ s/m\) 9:c_to; do
    key=${v%%:*}
    text=${v#*:}
    keys "$key"
    expect "$text" "view $key"
done

keys S
expect "mesh order" "S: the spectrum view"
expect "enhanced: spectrum of the steady DTE" "S: the spectrum of the model on screen, labelled"
keys B
expect "first-harmonic amplitude" "B: the sweep view (computed on demand)"
expect "enhanced model: omega_e sweep, 29 values" "B sweeps the model on screen, labelled"
wait_for "ready"
keys 0
expect "pressure over the contact" "0: the 3-D view through chafa"

keys 1 + + ] a T Y
expect "x = DTE/b" "zoom and pan keep the view"

keys p
expect "wrote figures/" "p renders the view to PNG"
ls "$WORK"/figures/*.png >/dev/null 2>&1 || fail "no PNG in $WORK/figures"

keys '?'
expect "tribodyn explorer: keys" "? opens the help"
expect "toggle the oil film stiffness" "the help lists the bindings"
keys Escape
wait_for "tribodyn explorer: keys" absent || fail "Esc closes the help"

# resize, bigger and smaller: the status bar drawn at the new width ("ready"
# alone was on the screen before the resize too)
tmux -L "$SOCK" resize-window -t tui -x 120 -y 40
wait_until wide_status || fail "after growing the window, the status bar shows the regime"
expect "ready" "after growing the window"
tmux -L "$SOCK" resize-window -t tui -x 80 -y 24
wait_until narrow_status || fail "after shrinking it back, the status bar is cut at 80 columns"
expect "ready" "after shrinking it back"

# edit: invalid (refused, old value kept), then valid
keys / t o r q u e Enter
expect "torque_pinion_nm = 250" "/ finds the key"
keys Enter C-u - 5 Enter
expect "kept 250" "an invalid value is refused with the reason"
keys Enter C-u 3 0 0 Enter
expect "torque_pinion_nm = 300" "a valid value is taken"
expect "[modified]" "the title marks unsaved edits"
wait_for "ready"

# quit with unsaved edits asks; cancel, then quit without saving
keys q
expect "unsaved edits" "quitting asks before edits are lost"
keys c
expect "not quitting" "c cancels the quit"
keys q
expect "unsaved edits" "asks again"
keys n
expect "EXITED-0" "n quits without saving"

# quit without edits: at once
start xterm-256color C.UTF-8
keys q
expect "EXITED-0" "q quits when nothing is unsaved"

# save a preset, then quit cleanly
start xterm-256color C.UTF-8
keys / s p e e d Enter Enter C-u 1 2 0 0 Enter
expect "speed_pinion_rpm = 1200" "edit the speed"
keys w C-u
tmux -L "$SOCK" send-keys -t tui -l "$WORK/saved.ini"
keys Enter
expect "saved $WORK/saved.ini" "w saves the preset"
grep -q "speed_pinion_rpm = 1200" "$WORK/saved.ini" || fail "the saved preset lacks the edit"
keys q
expect "EXITED-0" "no unsaved edits after the save: q quits at once"

# ---- the sweep and the spectrum are of the model on screen ----
# (the tour's cache holds the film tables of the 29 speeds: these sweeps are quick)
start xterm-256color C.UTF-8
expect "period-1" "the paper's case (sweeps and spectra)"
keys s
expect "stiffness S:on N:off T:off" "s switches the film stiffness on"
wait_for "running:" absent
keys B
expect "stiffness model: omega_e sweep, 29 values" "B after s sweeps the stiffness model, labelled"
wait_for "running:" absent || fail "the stiffness sweep ends"
keys t
expect "custom S+T model: omega_e sweep, 29 values" "a switch changed in the sweep view sweeps the new model"
wait_for "running:" absent || fail "the custom sweep ends"
keys t S
expect "stiffness: spectrum of the steady DTE" "S shows the spectrum of the model on screen"
wait_for "running:" absent
keys p
expect "wrote figures/spectrum-stiffness-" "p on the spectrum view writes the model's spectrum"
sp=$(screen | sed -n 's/^wrote \(figures\/spectrum-stiffness-[0-9a-f]*\)\.png.*/\1/p' | head -n 1)
[ -s "$WORK/$sp.png" ] || fail "no figures/spectrum-stiffness-KEY.png ('$sp')"
grep -q "amplitude_stiffness" "$WORK/$sp.csv" 2>/dev/null ||
    fail "$sp.csv lacks the model's column"
keys o
expect "overlay: the conventional model" "o in the spectrum view"
wait_for "running:" absent
expect "•• conventional" "the spectrum's overlay is in the legend (as points)"
keys p
expect "wrote figures/spectrum-stiffness-vs-conventional-" "the PNG has the overlay, and says so"
sp=$(screen | sed -n 's/^wrote \(figures\/spectrum-stiffness-vs-conventional-[0-9a-f]*\)\.png.*/\1/p' | head -n 1)
[ -s "$WORK/$sp.png" ] || fail "no spectrum-stiffness-vs-conventional-KEY.png ('$sp')"
keys q n
expect "EXITED-0" "quits after the sweeps"

# Esc during a film sweep: cold tables at ten times the positions (about
# 0.6 s each at 241 nodes, 29 of them: the sweep is still running when Esc
# comes), in a cache of their own; the previous (conventional) sweep stays,
# marked as such
TUI_ARGS="--set solver.path_positions=2001"
start xterm-256color C.UTF-8 TRIBODYN_CACHE_DIR="$WORK/cache-sweep"
TUI_ARGS=""
keys B
expect "conventional model: omega_e sweep, 100 values" "B sweeps the conventional model at start"
# the operating point is the omega_e that run reports for the same parameters
# (Table 1: 2 pi 1016.67 Hz / 26278.5 rad/s = 0.243)
omega_e=$(TRIBODYN_CACHE_DIR="$WORK/cache-sweep" "$BIN" run --json | sed -n 's/.*"omega_e": *\([-0-9.eE+]*\).*/\1/p')
[ -n "$omega_e" ] || fail "run --json reports no omega_e"
expect "operating point omega_e $(printf '%.3g' "$omega_e") (vertical line)" "the sweep names the operating point it marks"
wait_for "running:" absent || fail "the conventional sweep ends"
keys s
expect "sweep: oil film table" "s in the sweep view: the run, then the sweep of the stiffness model"
keys Escape
expect "sweep cancelled; the previous sweep stays" "Esc cancels the film sweep"
wait_for "running:" absent || fail "the cancelled sweep ends"
expect "previous sweep: conventional model" "the previous sweep stays on the screen, marked"
expect "stiffness sweep cancelled; B sweeps again" "the view says what became of the sweep asked for"
screen | grep -q "stiffness S:on N:off T:off" || fail "the run of the model on screen stays after the cancel"
keys B
expect "sweep: oil film table" "B sweeps again after a cancel"
keys s
expect "conventional model: omega_e sweep, 100 values" "s during the sweep: it is obsolete, the conventional one current again"
wait_for "running:" absent || fail "the obsolete sweep is cancelled"
screen | grep -q "S:off N:off T:off" || fail "the conventional run is on the screen"
keys q
expect "EXITED-0" "quits after the cancelled sweeps"

# ---- a plain terminal: vt100, no UTF-8, no colour ----
start vt100 C NO_COLOR=1
expect "period-1" "vt100 and LANG=C compute and show the result"
keys 4
expect "v = dx/dt" "the phase plane in ASCII"
if screen | LC_ALL=C grep -q '[^ -~]'; then
    fail "non-ASCII characters on a LANG=C screen"
fi
screen | grep -q '+' || fail "the ASCII frame uses +"
keys q
expect "EXITED-0" "quits under vt100"

# ---- an unknown TERM falls back instead of exiting ----
start xterm-nonexistent-kitty C.UTF-8
expect "period-1" "an unknown TERM falls back"
keys q
expect "EXITED-0" "quits after the fallback"

# ---- inline images: the 3-D view as sixel or kitty images, off by default ----
# (scripted, the escape sequences read from the output: tmux shows neither)
ESC=$(printf '\033')
printf '%s\n' wait "key 0" wait "key 1" "key 0" "key ?" "key Esc" "key q" > "$WORK/images.script"
for mode in off sixel kitty; do
    (cd "$WORK" && TERM=xterm-256color "$BIN" tui --images "$mode" --script images.script \
        --set solver.ehl_nodes=241 > "images-$mode.out" 2> "images-$mode.err") ||
        fail "tui --images $mode failed ($(cat "$WORK/images-$mode.err"))"
done
# count MODE PATTERN: occurrences of PATTERN in the output of --images MODE
count() { grep -a -o -- "$2" "$WORK/images-$1.out" | wc -l; }
# sixel: DCS P1;P2;P3 q, then the raster attributes "Pan;Pad;Ph;Pv
sixel_re="${ESC}P[0-9;]*q\"[0-9]*;[0-9]*;[0-9][0-9]*;[0-9][0-9]*"
kitty_re="${ESC}_Ga=T,f=32,s=[0-9][0-9]*,v=[0-9][0-9]*"
kitty_del="${ESC}_Ga=d"
if [ "$(count off "${ESC}P[0-9;]*q")" -ne 0 ] || [ "$(count off "${ESC}_G")" -ne 0 ]; then
    fail "--images off (the default) wrote a sixel or kitty sequence"
fi
# shown on 0, removed on 1, shown on 0, removed under the help, shown after it
n=$(count sixel "$sixel_re")
[ "$n" -eq 3 ] || fail "--images sixel: expected 3 sixel images (view 0, back to it, after the help), got $n"
[ "$(count sixel "${ESC}_G")" -eq 0 ] || fail "--images sixel wrote kitty sequences"
n=$(count kitty "$kitty_re")
[ "$n" -eq 3 ] || fail "--images kitty: expected 3 kitty images, got $n"
n=$(count kitty "$kitty_del")
[ "$n" -eq 2 ] || fail "--images kitty: expected 2 deletions (leaving the view, opening the help), got $n"
if "$BIN" tui --images png > /dev/null 2> "$WORK/images-bad.err"; then
    fail "--images png was accepted"
fi
grep -q "expected off, sixel or kitty" "$WORK/images-bad.err" || fail "--images png: no message naming the modes"

# P on the spectrum view (an entry that names no figure of the set) writes the set
printf '%s\n' wait "key S" "key P" wait "dump whole-set.txt" "key q" > "$WORK/whole-set.script"
(cd "$WORK" && TERM=xterm-256color "$BIN" tui --script whole-set.script --set solver.ehl_nodes=241 \
    > /dev/null 2> "$WORK/whole-set.err") || fail "P on the spectrum view failed ($(cat "$WORK/whole-set.err"))"
grep -q "wrote [0-9]* figures to ./figures" "$WORK/whole-set.txt" 2>/dev/null ||
    fail "P on the spectrum view did not write the figure set"

# ---- faults: a cancelled computation, a killed explorer ----
# a film table from an empty cache at ten times the positions takes seconds
# (the default one a few tenths): time to cancel it, and to kill the explorer
# while it runs
tmux -L "$SOCK" kill-server 2>/dev/null
STARTS=$((STARTS + 1))
SOCK="tribodyn-test-$$-$STARTS"
FAULTS_CACHE="$WORK/cache-faults"
# the pane: the explorer, killed below; then (once the test has read that it
# was killed: the next start clears the screen at once) the explorer again in
# the same terminal; then what the terminal's modes are after it
tmux -L "$SOCK" -f /dev/null new-session -d -s tui -x 80 -y 24 \
    "cd '$WORK' && export TERM=xterm-256color LANG=C.UTF-8 LC_ALL=C.UTF-8 TRIBODYN_CACHE_DIR='$FAULTS_CACHE'; \
     sh -c 'echo \$\$ > \"$WORK/tui.pid\"; exec \"\$0\" tui --set solver.path_positions=2001' '$BIN'; echo KILLED-\$?; \
     while [ ! -e '$WORK/next-start' ]; do sleep 0.05; done; \
     '$BIN' tui --set solver.ehl_nodes=241; echo EXITED-\$?; \
     stty -a | tr ';' '\n' | tr ' ' '\n' | grep -x -e icanon -e -icanon -e echo -e -echo | tr '\n' ' '; \
     echo MODES-END; sleep $((TIMEOUT + 60))"
expect "period-1" "the explorer computes the paper's case (fault tests)"
wait_for "ready"
keys s
expect "running: oil film table" "s starts the film table job"
keys Escape
expect "the previous results stay" "Esc cancels the film table job"
wait_for "running:" absent || fail "the cancelled job ends"
expect "period-1" "the conventional result is still on the screen after the cancel"
expect "x = DTE/b" "the displacement view is still drawn after the cancel"
screen | grep -q "S:off N:off T:off" || fail "after the cancel the toggles show the model on the screen (S:off)"
# kill it in the middle of the film table job. Esc kept the previous
# results, not the previous switches: film_stiffness is still on (the
# parameter pane says so; the status bar shows the switches of the result on
# screen, S:off). s would switch it off and start a conventional run of
# about 10 ms, whose "running:" line stays up only until the input loop's
# next 50 ms poll: a poll of the screen can miss it (it did once on a busy
# machine). r reruns the stiffness model, whose table takes seconds
keys r
expect "running: oil film table" "r starts the film table job again"
kill -KILL "$(cat "$WORK/tui.pid")"
expect "KILLED-137" "the explorer was killed mid-run"
touch "$WORK/next-start"
# the next start in the same terminal works and, once it quits, leaves a
# terminal in line mode with echo (not the raw mode the killed one left)
wait_for "KILLED-137" absent || fail "the next start clears the screen the killed one left"
expect "period-1" "the next start after the kill computes and draws"
expect "teeth_pinion" "the next start draws the parameter pane"
keys 4
expect "v = dx/dt" "the next start takes keys"
keys q
expect "EXITED-0" "the next start quits"
expect "MODES-END" "stty reports the modes"
modes=$(screen | grep -o '.*MODES-END' | tail -n 1)
case " $modes " in
*" icanon "*) ;;
*) fail "after a killed explorer and a clean start/quit the terminal is not in line mode: $modes" ;;
esac
case " $modes " in
*" echo "*) ;;
*) fail "after a killed explorer and a clean start/quit the terminal does not echo: $modes" ;;
esac

# ---- issue 13: numbers: a result that is not physical is said on the message line ----
TUI_ARGS="--set gear.face_width_mm=0.001"
start xterm-256color C.UTF-8
expect "WARNING not physical" "a run whose teeth would deflect by 160 mm is flagged"
keys q
expect "EXITED-0" "quits after the warning"
TUI_ARGS=""

# ---- issue 14: the map view, a regime map around the operating point ----
# (the paper's case: 1000 rpm, 250 N m; the default axes omega_e and f_m run
# from 0.5 to 1.5 times the current values, so cell (i, j) of an nx x ny map
# is at 1000 (0.5 + i / (nx - 1)) rpm and 250 (0.5 + j / (ny - 1)) N m, and
# the current point, odd sizes, is the middle cell)
start xterm-256color C.UTF-8
expect "period-1" "the paper's case (map view)"
keys M
expect "running: map" "M computes the map in the background"
wait_for "running:" absent || fail "the map ends"
expect "conventional: regime map " "the map view's heading names the model"
expect "░ no impact  ▒ 1-sided  █ 2-sided  @ current" "the map's legend, with the current point on the map"
screen | grep -q "│[ 0-9.a-z_]* [░▒█]*@[░▒█]*$" || fail "the current point @ is drawn in a row of the map"
screen | grep -q "current: off the map" && fail "the current point is said to be off the map"
size=$(screen | sed -n 's/.*regime map \([0-9]*\) x \([0-9]*\),.*/\1 \2/p' | head -n 1)
nx=${size% *}
ny=${size#* }
[ -n "$size" ] && [ $((nx % 2)) -eq 1 ] && [ $((ny % 2)) -eq 1 ] || fail "the map's size (odd on both axes): '$size'"
expect "period-1 no impact at omega_e" "the cursor starts on the current point (no impact at the paper's case)"
# two cells right, one up, then Enter: the cell's speed and torque, run
keys Right Right Up
keys Enter
expect "map cell: speed_pinion_rpm = " "Enter on a map cell sets its parameters and reruns"
want_rpm=$(awk -v i=$(((nx - 1) / 2 + 2)) -v n="$nx" 'BEGIN { printf "%.15g", 1000 * (0.5 + i / (n - 1)) }')
want_nm=$(awk -v j=$(((ny - 1) / 2 + 1)) -v n="$ny" 'BEGIN { printf "%.15g", 250 * (0.5 + j / (n - 1)) }')
# near: VALUE TARGET, to 1e-9 relative (the map computes omega_e times rpm per omega_e)
near() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a != "" && d <= 1e-9 * b) }'; }
wait_for "running:" absent || fail "the run of the map cell ends"
# (a long message wraps onto the lines above the status bar: joined here)
screen | tr '\n' ' ' | grep -q "map cell: speed_pinion_rpm = .*, torque_pinion_nm = " ||
    fail "the message line names the cell's values"
# the pane shows the two keys (/ moves its cursor there, no value changes)
keys / s p e e d Enter
expect "[operating] speed_pinion_rpm" "/ in the map view finds the speed"
got_rpm=$(screen | sed -n 's/^ speed_pini[a-z_~]*  *\([0-9.e+-]*\) .*/\1/p' | head -n 1)
got_nm=$(screen | sed -n 's/^ torque_pin[a-z_~]*  *\([0-9.e+-]*\) .*/\1/p' | head -n 1)
near "$got_rpm" "$want_rpm" || fail "the pane's speed after Enter: '$got_rpm', the cell's is $want_rpm rpm"
near "$got_nm" "$want_nm" || fail "the pane's torque after Enter: '$got_nm', the cell's is $want_nm N m"
expect "[modified]" "the cell's values are edits"
expect "ready | conventional" "the status bar shows the run at the cell"
expect "conventional: regime map " "the map stays current: only its two axes changed"
screen | grep -q "│[ 0-9.a-z_]* [░▒█]*@[░▒█]*$" || fail "the current point @ is on the map at the cell"
# m maps another y axis; Esc cancels it, the map on screen stays, marked
keys m
expect "running: map" "m maps omega_e x operating.backlash_um"
keys Escape
expect "map cancelled; the previous map stays" "Esc cancels a running map"
wait_for "running:" absent || fail "the cancelled map ends"
expect "previous map: omega_e x f_m" "the previous map stays, marked as such"
expect "conventional map cancelled; M maps again" "the view says what became of the map asked for"
# x: both axes typed; a name that is no key is refused, the axes kept
keys x C-u
tmux -L "$SOCK" send-keys -t tui -l "omega_e nonsense"
keys Enter
expect "map axes: --param nonsense is not a key" "x refuses an axis that is no key"
keys q n
expect "EXITED-0" "quits after the map"
# scripted: wait waits for the map job too (the map is on the dump)
printf '%s\n' wait "key M" wait "dump map.txt" "key q" > "$WORK/map.script"
(cd "$WORK" && TERM=xterm-256color LANG=C.UTF-8 LC_ALL=C.UTF-8 "$BIN" tui --script map.script \
    --set solver.ehl_nodes=241 > /dev/null 2> "$WORK/map.err") || fail "the scripted map failed ($(cat "$WORK/map.err"))"
grep -q "conventional: regime map " "$WORK/map.txt" 2>/dev/null || fail "after key M and wait, the dump shows no map"
grep -q "@ current" "$WORK/map.txt" 2>/dev/null || fail "the scripted map's legend"

# ---- issue 16: never out of date, what you see is what you save ----
# a failed run: the enhanced model at 99999 N m (the EHL solver diverges);
# the 250 N m result stays on the plot, marked stale, until a run succeeds
start xterm-256color C.UTF-8
keys e
expect "ready | enhanced" "e: the enhanced model at the paper's torque"
keys / t o r q u e Enter Enter C-u 9 9 9 9 9 Enter
expect "stale | enhanced" "a failed run: the status bar says stale, not ready"
expect "its run failed" "a failed run: the plot's line says why it is stale"
expect "plot of torque_pinion_nm 250" "the plot's line names the value it shows"
expect "run of the enhanced model failed" "the failed run's message"
# (view 2 after them: once it shows, j and k were handled)
keys j k 2
expect "v = dx/dt" "j, k, then view 2"
screen | grep -q "run of the enhanced model failed" || fail "j and k wiped the failed run's message"
screen | grep -q "stale | enhanced" || fail "the plot is still stale after j and k"
# p saves the stale plot as shown, and its CSV says whose result it is
keys p
expect "wrote figures/v-t-enhanced-" "p on a stale plot writes it"
fs=$(screen | sed -n 's/^wrote \(figures\/v-t-enhanced-[0-9a-f]*\)\.png.*/\1/p' | head -n 1)
grep -q "^# stale: plot of torque_pinion_nm 250" "$WORK/$fs.csv" 2>/dev/null ||
    fail "the stale plot's CSV does not say it is stale ('$fs')"
keys 1 Enter C-u 2 5 0 Enter
expect "ready | enhanced" "a run at the parameters on screen succeeds: ready again"
wait_for "stale:" absent || fail "the stale line goes once the result is current"
# a long run cancelled: the 200-period result stays, marked
keys / p e r i o d s Enter Enter C-u 1 0 0 0 0 0 Enter
expect "running:" "periods 100000 runs"
keys Escape
expect "cancelled; the previous results stay" "Esc cancels the long run"
expect "stale | enhanced" "a cancelled run: stale"
expect "plot of periods 200" "the plot's line names the 200-period result it shows"
keys Enter C-u 2 0 0 Enter
wait_for "stale:" absent || fail "periods back at 200: the result is of the screen again"
keys q y
expect "save preset as" "q with the edited periods asks"
keys Escape
keys q n
expect "EXITED-0" "quits after the stale checks"

# a cancelled run is cleared by the next result: a cold film table at ten
# times the positions (seconds; Esc comes in time), then r builds it
TUI_ARGS="--set solver.path_positions=2001"
start xterm-256color C.UTF-8 TRIBODYN_CACHE_DIR="$WORK/cache-stale"
TUI_ARGS=""
keys s
expect "running: oil film table" "s starts the cold film table"
keys Escape
expect "cancelled; the previous results stay" "Esc cancels it"
expect "stale | conventional" "the conventional result, stale: the pane says film stiffness on"
expect "its run was cancelled" "the plot's line says the run was cancelled"
keys r
expect "running: oil film table" "r runs the parameters on screen"
expect "ready | stiffness" "the run succeeds"
wait_for "cancelled; the previous results stay" absent || fail "a result clears the cancel's message"
screen | grep -q "stale" && fail "still stale after a successful run"
keys q n
expect "EXITED-0" "quits after the cancel checks"

# p writes the window on screen: T (periods 0-10), + (2.5-7.5), ] (3.75-8.75)
start xterm-256color C.UTF-8
keys 1 T + ]
expect "x = DTE/b" "the displacement view, zoomed and panned"
keys p
expect "wrote figures/x-t-conventional-" "p names the view, the model and a key"
png=$(screen | sed -n 's/^wrote \(figures\/x-t-conventional-[0-9a-f]*\.png\).*/\1/p' | head -n 1)
csv="$WORK/${png%.png}.csv"
[ -s "$WORK/$png" ] || fail "no PNG at '$png'"
range=$(awk -F, '/^#/ || $1 == "t" { next } $1 != "" { if (n++ == 0) lo = $1; hi = $1 } END { print lo, hi }' "$csv" 2>/dev/null)
near_t() { awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a != "" && d <= 0.02) }'; }
near_t "${range% *}" 3.75 && near_t "${range#* }" 8.75 ||
    fail "the CSV beside $png spans t = '$range' mesh periods, the window on screen 3.75 to 8.75"
grep -q "window: mesh periods 3.75 to 8.75" "$csv" 2>/dev/null || fail "the CSV's comment names the window"
# the same view again: asks; n keeps the file, y replaces it
sum=$(cksum < "$WORK/$png")
keys p
expect "$png exists: replace it?" "p onto an existing PNG asks"
keys n
expect "not written; $png unchanged" "n keeps the PNG"
[ "$(cksum < "$WORK/$png")" = "$sum" ] || fail "n changed $png"
keys p
expect "exists: replace it?" "p asks again"
keys y
expect "wrote $png" "y replaces it"
# another view, another name; the whole run another key
keys 4 p
expect "wrote figures/phase-conventional-" "the phase plane's PNG has a name of its own"
# the profile view: the mesh position on screen (, and . move it) in the name
keys 6
expect "p (GPa)" "the profile view"
pos=$(screen | sed -n 's/.*s = [0-9.]* mm (\([0-9]*\) of .*/\1/p' | head -n 1)
keys p
expect "wrote figures/profiles-conventional-at-$pos-" "p on the profile view writes the position on screen"
# the stiffness view from the explorer's film table (no study recomputed)
keys 7
expect "k_o (N/m)" "the stiffness view"
keys p
expect "wrote figures/stiffness-conventional-" "p on the stiffness view"
f7=$(screen | sed -n 's/^wrote \(figures\/stiffness-conventional-[0-9a-f]*\)\.png.*/\1/p' | head -n 1)
grep -q "^s_mm,k_o_n_per_m," "$WORK/$f7.csv" 2>/dev/null || fail "the stiffness PNG's CSV lacks s_mm, k_o ('$f7')"
keys 1 a p
expect "wrote figures/x-t-conventional-" "the whole run: a PNG"
screen | grep -q "wrote $png" && fail "the whole run got the zoomed view's name"
# the model and the overlay on screen: the enhanced model over the conventional
keys e
expect "ready | enhanced" "e: the enhanced model"
keys o
expect "overlay: the conventional model" "o: the conventional overlay"
wait_for "running:" absent || fail "the overlay's run ends"
keys p
expect "wrote figures/x-t-enhanced-" "p names the model on screen"
f1=$(screen | sed -n 's/^wrote \(figures\/x-t-enhanced-[0-9a-f]*\)\.png.*/\1/p' | head -n 1)
grep -q "x_enhanced" "$WORK/$f1.csv" 2>/dev/null && grep -q "x_conventional" "$WORK/$f1.csv" ||
    fail "the PNG's CSV lacks the model or the overlay on screen ('$f1')"
# the classroom modes on screen are in the PNG: d (the difference from the
# conventional run) and u (physical units); delta_x is x_enhanced minus
# x_conventional of the overlay's CSV above (t, x_enhanced, p1_t,
# x_conventional), times b = 20 um in physical units
keys d
expect "difference in x = DTE/b" "d: the difference view"
keys u
expect "units: physical" "u: physical units"
keys p
expect "wrote figures/x-t-enhanced-" "p in the difference view, physical units"
fd=$(screen | sed -n 's/^wrote \(figures\/x-t-enhanced-[0-9a-f]*\)\.png.*/\1/p' | head -n 1)
grep -q "^t,delta_x_enhanced$" "$WORK/$fd.csv" 2>/dev/null || fail "the difference view's CSV lacks delta_x ('$fd')"
grep -q "physical units (um" "$WORK/$fd.csv" 2>/dev/null || fail "the difference view's CSV does not say its units ('$fd')"
awk -F, 'FNR == 1 { f++ } /^#/ || $1 == "t" || $1 == "" { next }
         f == 1 { d[$1] = ($2 - $4) * 20 } f == 2 && ($1 in d) { n++; e = $2 - d[$1]; if (e < 0) e = -e; if (e > 1e-6 * (1 + (d[$1] < 0 ? -d[$1] : d[$1]))) bad++ }
         END { exit !(n > 100 && bad == 0) }' "$WORK/$f1.csv" "$WORK/$fd.csv" ||
    fail "delta_x in um is not 20 um x (x_enhanced - x_conventional) of the overlay's CSV"
keys u
expect "units: dimensionless" "u: back to dimensionless"
keys d
expect "x = DTE/b" "d again: the curves"
keys o o e
expect "conventional model" "e: back to the conventional model, no overlay"
wait_for "running:" absent

# the 3-D view: the image on screen
keys 0
expect "pressure over the contact" "the 3-D view"
wait_for "running:" absent || fail "the 3-D view's image is rendered"
keys p
expect "wrote figures/pressure-3d-conventional-" "p on the 3-D view writes its image"
f0=$(screen | sed -n 's/^wrote \(figures\/pressure-3d-conventional-[0-9a-f]*\.png\).*/\1/p' | head -n 1)
[ -s "$WORK/$f0" ] || fail "no PNG of the 3-D view at '$f0'"
keys 1

# P twice: the second asks before the set is replaced (scripted, in a directory of its own)
mkdir -p "$WORK/set"
printf '%s\n' wait "key P" wait "key P" "dump ask.txt" "key n" "dump no.txt" "key q" > "$WORK/set/set.script"
(cd "$WORK/set" && TERM=xterm-256color "$BIN" tui --script set.script --set solver.ehl_nodes=241 \
    > /dev/null 2> "$WORK/set/err") || fail "P twice failed ($(cat "$WORK/set/err"))"
grep -q "figures/ holds a figure set: replace it?" "$WORK/set/ask.txt" 2>/dev/null ||
    fail "a second P did not ask before replacing the set"
grep -q "not written; figures/ unchanged" "$WORK/set/no.txt" 2>/dev/null || fail "n at the question still wrote"

# w onto an existing file asks; l with unsaved edits asks; l by name; Tab
printf 'keep me\n' > "$WORK/exists.ini"
keys / s p e e d Enter Enter C-u 1 2 0 0 Enter
expect "speed_pinion_rpm = 1200" "an edit before w"
keys w C-u
tmux -L "$SOCK" send-keys -t tui -l "$WORK/exists.ini"
keys Enter
expect "exists.ini exists: replace it?" "w onto an existing file asks"
keys n
expect "not saved; $WORK/exists.ini unchanged" "n keeps the file"
grep -q "keep me" "$WORK/exists.ini" || fail "n replaced the file"
keys l
expect "unsaved edits: load another preset and lose them?" "l with unsaved edits asks"
keys n
expect "not loading; the edits stay" "n keeps the edits"
screen | grep -q "speed_pinion_rpm *1200" || fail "the edit is still in the pane"
keys l y C-u r a Tab
expect "load preset: rattle" "Tab completes a unique preset name"
keys C-u r Tab
expect "2: rattle resonance" "Tab lists the preset names a prefix leaves"
keys C-u r a t t l e Enter
expect "loaded " "l loads a preset by name"
expect "presets/rattle.ini" "the name found the preset as --preset does"
# the sweep's PNG: a name with a key of the parameters
keys B
expect "conventional model: omega_e sweep" "B sweeps the preset loaded"
wait_for "running:" absent || fail "the sweep ends"
keys p
expect "wrote figures/sweep-omega-e-conventional-" "p on the sweep view: a name of its own"
ls "$WORK"/figures/.png-* > /dev/null 2>&1 && fail "the sweep's PNG left its directory behind"
keys q
expect "EXITED-0" "no unsaved edits after the load: q quits at once"

# ---- signals, standard input, a scripted wait ----
# a scripted wait always returns: key 7 asks for the film table while the
# job key 6 started builds it (no cache); that request used to stay pending
# (timeout bounds a hang; it is not a wait for a state)
printf '%s\n' wait "key 6" "key 7" wait "key q" > "$WORK/wait.script"
(cd "$WORK" && TERM=xterm-256color timeout "$TIMEOUT" "$BIN" tui --script wait.script --no-cache \
    --set solver.ehl_nodes=241 > /dev/null 2> "$WORK/wait.err")
rc=$?
[ $rc -eq 0 ] || fail "a scripted wait after a film request made while the film job ran: status $rc (124: it never returned)"

# pane CMD: a fresh 80x24 window running CMD in $WORK, then its status
# (EXITED-N) and whether the terminal is back in line mode with echo
pane() {
    tmux -L "$SOCK" kill-server 2>/dev/null
    STARTS=$((STARTS + 1))
    SOCK="tribodyn-test-$$-$STARTS"
    tmux -L "$SOCK" -f /dev/null new-session -d -s tui -x 80 -y 24 \
        "cd '$WORK' && export TERM=xterm-256color LANG=C.UTF-8 LC_ALL=C.UTF-8 TRIBODYN_CACHE_DIR='$TRIBODYN_CACHE_DIR'; \
         $1; echo EXITED-\$?; \
         stty -a | tr ';' '\n' | tr ' ' '\n' | grep -x -e icanon -e -icanon -e echo -e -echo | tr '\n' ' '; \
         echo MODES-END; sleep $((TIMEOUT + 60))"
}

# keys from /dev/null: a message and status 1 (it used to spin at 100 % CPU)
pane "'$BIN' tui < /dev/null"
expect "EXITED-1" "stdin that is not a terminal: status 1"
expect "and standard input is not" "stdin that is not a terminal: the message says why"

# SIGTERM and SIGHUP restore the terminal and exit 128 + the signal
for sig in TERM:143 HUP:129; do
    rm -f "$WORK/tui.pid"
    pane "sh -c 'echo \$\$ > \"$WORK/tui.pid\"; exec \"\$0\" tui --set solver.ehl_nodes=241' '$BIN'"
    expect "ready" "the explorer runs (SIG${sig%%:*})"
    kill -s "${sig%%:*}" "$(cat "$WORK/tui.pid")"
    expect "EXITED-${sig#*:}" "SIG${sig%%:*}: status ${sig#*:}"
    expect "MODES-END" "SIG${sig%%:*}: the terminal's modes are read"
    screen | grep -q "icanon echo MODES-END" || fail "SIG${sig%%:*} left the terminal out of line mode with echo"
done

# Ctrl-C is q: with unsaved edits it asks; at the question a second Ctrl-C quits
start xterm-256color C.UTF-8
keys / t o r q u e Enter Enter C-u 3 0 0 Enter
expect "torque_pinion_nm = 300" "an edit before Ctrl-C"
keys C-c
expect "unsaved edits" "Ctrl-C with unsaved edits asks"
keys c
expect "not quitting" "c cancels the Ctrl-C quit"
keys C-c
expect "unsaved edits" "Ctrl-C asks again"
keys C-c
expect "EXITED-0" "a second Ctrl-C at the question quits"
# l refuses a FIFO and a device at once, the screen alive, nothing changed
mkfifo "$WORK/load.fifo"
start xterm-256color C.UTF-8
keys l C-u
tmux -L "$SOCK" send-keys -t tui -l "$WORK/load.fifo"
keys Enter
expect "load.fifo is a FIFO" "l refuses a FIFO"
keys l C-u
tmux -L "$SOCK" send-keys -t tui -l "/dev/zero"
keys Enter
expect "it is a device" "l refuses a device"
keys C-c
expect "EXITED-0" "Ctrl-C without unsaved edits quits at once"

# ---- issue 16: 80x24, plots, classroom ----
# the line of the screen holding TEXT (1-based), or nothing
line_of() { screen | grep -n -F -- "$1" | head -n 1 | cut -d: -f1; }
# the screen with its attributes, the colour resets dropped (the tab bar's highlight)
screen_attrs() { tmux -L "$SOCK" capture-pane -e -p -t tui 2>/dev/null | sed 's/\x1b\[39m//g; s/\x1b\[49m//g'; }
highlighted_tab() { screen_attrs | sed -n 2p | grep -q "$(printf '\033')\[[0-9;]*7m $1 "; }
start xterm-256color C.UTF-8
expect "period-1" "80x24: the paper's case"
# the status bar keeps whole fields, the most important first, and fits
status=$(screen | sed -n 23p)
echo "$status" | grep -E -q '^ ready \| conventional S:off N:off T:off \| period-1 \| p-p [0-9.e-]+ \| mean [0-9.e-]+( \||$)' ||
    fail "80x24: the status bar keeps state, model, period, p-p and mean whole: '$status'"
[ "${#status}" -le 80 ] || fail "80x24: the status bar is wider than the screen"
# every view has a tab, the current one highlighted
tabs=$(screen | sed -n 2p)
for k in 1 2 3 4 5 6 7 8 9 0 S B M; do
    echo "$tabs" | grep -q " $k " || echo "$tabs" | grep -q " $k\$" || fail "80x24: no tab for view $k: '$tabs'"
done
wait_until highlighted_tab "1 x(t)" || fail "80x24: the current tab (1 x(t)) is highlighted"
keys S
wait_until highlighted_tab "S spectrum" || fail "80x24: S highlights its tab, named in full"
keys 1
# a refused value's message and its valid range are whole, wrapped
keys / t e e t h _ g e a r Enter Enter C-u 3 Enter
expect "refused, kept 101" "a refused edit"
screen | tr '\n' ' ' | grep -q "expected an integer in \[5, 10000\]" || fail "the valid range is on the screen whole"
expect "teeth_gear                 101" "the old value stays"
# the help: the terminal's size, paged, searched; the look-alike keys said plainly
keys '?'
expect "S shows the spectrum view" "the help says what s and S do"
expect "1-" "the help's footer counts the lines"
first=$(screen | grep -o '[0-9]*-[0-9]* of [0-9]*' | head -n 1)
keys Space
wait_until sh -c "! tmux -L '$SOCK' capture-pane -p -t tui | grep -q -F -- '$first'" || fail "Space pages the help ($first)"
keys G
expect "redraw the screen" "G goes to the end of the help"
keys g
expect "Upper and lower case" "g goes back to the top"
keys / r e n d e r Enter
expect "render the view on screen to PNG" "/ finds a line of the help"
keys Escape
wait_for "tribodyn explorer: keys" absent || fail "Esc closes the help"
for size in 120x40 40x12 50x10; do
    tmux -L "$SOCK" resize-window -t tui -x "${size%x*}" -y "${size#*x}"
    keys '?'
    expect "tribodyn explorer: keys" "the help at $size"
    # the box's top right corner is on the screen
    screen | grep -q "tribodyn explorer: keys .*┐" || fail "the help fits at $size"
    keys Escape
    wait_for "tribodyn explorer: keys" absent || fail "Esc closes the help at $size"
done
# the too-small notice in words that fit
tmux -L "$SOCK" resize-window -t tui -x 20 -y 5
expect "tribodyn: the" "the too-small notice at 20x5"
expect "10); q quits" "its last words at 20x5"
tmux -L "$SOCK" resize-window -t tui -x 10 -y 4
expect "at least" "the too-small notice at 10x4"
expect "quits" "its last word at 10x4"
tmux -L "$SOCK" resize-window -t tui -x 80 -y 24
expect "ready" "back at 80x24"
# Poincare points within the tolerance are not spread over the axis
keys e
expect "enhanced S:on N:on T:on" "e: the enhanced model"
wait_for "running:" absent
keys 5 Y
expect "within the tolerance: axes held wider" "Poincare axes held at the tolerance"
# the legend sits on the right, off the y axis
keys o 1
expect "── conventional" "the overlay's legend"
col=$(screen | grep -F -- "── conventional" | head -n 1 | awk '{print index($0, "── conventional")}')
[ "${col:-0}" -gt 56 ] || fail "the legend is in a right-hand corner (column $col)"
# view 6: p and h over one x range (the same tick labels)
keys 6
expect "p (GPa)" "view 6"
expect "h (μm)" "view 6's film plot"
ticks=$(screen | grep -A1 '└' | grep -v '└' | grep -v '^--' | awk -F '│' '{print $2}' | tr -s ' ')
n1=$(echo "$ticks" | sed -n 1p)
n2=$(echo "$ticks" | sed -n 2p)
[ -n "$n1" ] && [ "$n1" = "$n2" ] || fail "view 6: p and h share one x range ('$n1' vs '$n2')"
# the difference view and physical units
keys 1 d
expect "enhanced - conventional: max" "d: the difference from the conventional model"
expect "difference in x = DTE/b" "its axis names what it is"
keys u
expect "difference in DTE (μm)" "u: the difference in micrometres"
keys d
expect "DTE (μm)" "u: the history in micrometres"
keys 4
expect "DTE rate (μm/s)" "u: the phase plane in physical units"
# the status bar too: p-p times b = 20 um
pp_um=$(screen | sed -n 's/.*| p-p \([0-9.]*\) μm |.*/\1/p' | head -n 1)
keys u
expect "v = dx/dt" "u again: dimensionless"
pp=$(screen | sed -n 's/.*| p-p \([0-9.]*\) |.*/\1/p' | head -n 1)
awk -v a="$pp_um" -v b="$pp" 'BEGIN { d = a - 20 * b; if (d < 0) d = -d; exit !(a != "" && b != "" && d <= 1e-3 * a) }' ||
    fail "the status bar's p-p under u ('$pp_um' um) is not 20 um times the dimensionless one ('$pp')"
# snapshots: keep two runs, list them, overlay them
keys 1 c
expect "kept snapshot #1 enhanced" "c keeps the run on screen"
keys e
expect "conventional S:off N:off T:off" "e: back to the conventional model"
wait_for "running:" absent
keys c
expect "kept snapshot #2 conventional" "c keeps a second run"
keys C
expect "snapshots" "C lists the snapshots"
expect "2   #2 conventional" "the list names them"
keys 1 2
expect "── #1 enhanced" "the pair drawn: the first"
expect "── #2 conventional" "the pair drawn: the second"
keys C BSpace
expect "snapshots off" "Backspace in the list: back to the run"
keys q
expect "EXITED-0" "q quits"
# ASCII: Poincare spelled out, in the tab and the help
start xterm-256color C
keys 5
expect " 5 Poincare " "LANG=C: the Poincare tab"
keys '?'
expect "view: Poincare map" "LANG=C: the help"
keys Escape q
expect "EXITED-0" "LANG=C: q quits"
# the mouse (SGR reports, as xterm sends them): a tab, a parameter, the wheel
click() { tmux -L "$SOCK" send-keys -t tui -l "$(printf '\033[<%d;%d;%dM\033[<%d;%d;%dm' "$1" "$2" "$3" "$1" "$2" "$3")"; }
start xterm-256color C.UTF-8
col=$(screen | sed -n 2p | awk '{print index($0, " 5 ")}')
click 0 $((col + 1)) 2
wait_until highlighted_tab "5 Poincaré" || fail "a click on tab 5 shows the Poincare view"
click 0 5 6
expect "[gear] module_mm (mm): module m" "a click on a parameter selects it"
click 0 5 6
expect "module_mm (mm) = 2.5" "a second click edits it"
keys Escape 1
expect "x = DTE/b" "back to view 1"
wait_until sh -c "tmux -L '$SOCK' capture-pane -p -t tui | grep -A1 '└' | grep -q '│ *0  *2.5 '" ||
    fail "view 1 shows periods 0-10"
tmux -L "$SOCK" send-keys -t tui -l "$(printf '\033[<64;60;10M')"
wait_until sh -c "tmux -L '$SOCK' capture-pane -p -t tui | grep -A1 '└' | grep -q '^.*│ *2.5 '" ||
    fail "the wheel up zooms the time axis in (2.5 at its left end)"
keys q
expect "EXITED-0" "q quits after the mouse"
# a long run is drawn whole (from its decimated copy): the time axis to its end
TUI_ARGS="--set solver.periods=5000"
start xterm-256color C.UTF-8
TUI_ARGS=""
keys a
expect "5000" "the whole 5000-period run on the time axis"
keys 4
expect "v = dx/dt" "the phase plane of the long run"
keys q
expect "EXITED-0" "q quits after the long run"

# the mouse: taken where the terminal reports it (xterm's mouse reporting,
# ESC [ ? ... 1000 h, asked for); [output] mouse = off and TRIBODYN_MOUSE=off
# leave it to the terminal
printf '%s\n' wait "key q" > "$WORK/mouse.script"
esc=$(printf '\033')
for mode in on preset env; do
    set -- ; extra=""
    [ $mode = preset ] && set -- --set output.mouse=off
    [ $mode = env ] && extra="TRIBODYN_MOUSE=off"
    (cd "$WORK" && env $extra TERM=xterm-256color "$BIN" tui --script mouse.script --set solver.ehl_nodes=241 "$@" \
        > "$WORK/mouse-$mode.out" 2> /dev/null) || fail "the scripted explorer failed (mouse $mode)"
    asked=$(grep -a -c "$esc\[?[0-9;]*1000h" "$WORK/mouse-$mode.out")
    if [ $mode = on ]; then
        [ "$asked" -ge 1 ] || fail "the mouse is on by default, but no mouse reporting was asked for"
    else
        [ "$asked" -eq 0 ] || fail "mouse off ($mode), yet mouse reporting was asked for"
    fi
done

# the oscillator: the status bar names it without the gear pair's film
# switches, and its p-p stays dimensionless under u (it has no backlash in um)
TUI_ARGS="--preset kahraman-singh --set oscillator.omega=0.8"
start xterm-256color C.UTF-8
TUI_ARGS=""
expect "oscillator omega 0.8" "the status bar names the oscillator"
expect " zeta " "the pane shows the [oscillator] keys in oscillator mode, not the unused [gear]"
on_screen "teeth_pinion" && fail "the pane starts at the gear pair's keys in oscillator mode"
# the status bar's p-p is the run's own, dimensionless (run --json of the same preset)
osc_pp=$("$BIN" run --preset kahraman-singh --set oscillator.omega=0.8 --json | sed -n 's/.*"steady_pp_x": *\([-0-9.eE+]*\).*/\1/p')
[ -n "$osc_pp" ] || fail "run --json reports no steady_pp_x for the oscillator"
osc_pp=$(printf '%.4g' "$osc_pp")
expect "p-p $osc_pp" "the oscillator's exact p-p, dimensionless"
on_screen "S:off" && fail "the oscillator's status bar shows the gear pair's film switches"
keys u
expect "units: the oscillator is dimensionless" "u in oscillator mode says it does not apply"
wait_for "p-p $osc_pp" || fail "u put the oscillator's p-p in um"
expect "x = DTE/b" "u in oscillator mode leaves the plot's axis dimensionless"
on_screen "DTE (" && fail "u in oscillator mode labelled the plot in um"
keys s
expect "the oscillator has no oil film" "s in oscillator mode says the film does not apply"
expect "nothing changed" "s in oscillator mode changes nothing"
on_screen "S:on" && fail "s in oscillator mode switched the film stiffness on"
keys 7
expect "are of the gear pair" "view 7 in oscillator mode says it is of the gear pair, wrapped to the pane"
on_screen "oil film table" && fail "view 7 in oscillator mode computed the gear pair's film table"
keys q
expect "EXITED-0" "q quits the oscillator"

for f in "$WORK"/tsan.*; do
    [ -e "$f" ] || continue
    echo "FAIL: ThreadSanitizer report ($f):"
    cat "$f"
    FAILED=1
done

if [ $FAILED -ne 0 ]; then
    echo "test_tui: FAILED"
    exit 1
fi
echo "test_tui: all passed"
exit 0
