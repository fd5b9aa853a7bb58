# launch_scripts/lib/build.sh — the one release build of every launch script. Sourced (POSIX
# sh, also from bash) after the script has set ROOT to the workspace root:
#   . "$ROOT/launch_scripts/lib/build.sh"
#
#   folla_build                 builds every binary any script runs into $FOLLA_RELEASE_DIR;
#                               cargo's output goes to stderr; returns cargo's status.
#   folla_bin_dir PREFIX BIN... sets BIN_DIR for scripts that honour FOLLA_BIN_DIR /
#                               FOLLA_NO_BUILD: FOLLA_BIN_DIR if set (never builds); else
#                               $FOLLA_RELEASE_DIR, after folla_build unless FOLLA_NO_BUILD=1
#                               and every BIN is there. A failed build falls back to existing
#                               BINs (with a warning), or exits 1; PREFIX starts the messages.
#
# Every script builds the same packages with the same profile: cargo unifies features over
# the packages of one invocation, so a different -p set builds the shared dependencies
# (folla_ros, ros2-client, tokio, ...) with other features, and each script would rebuild
# what the previous one built.

FOLLA_RELEASE_DIR=$ROOT/target/release
FOLLA_PACKAGES="folla_run folla_sim folla_perception folla_planner folla_controller folla_safety folla_tools"
# Every binary the scripts, folla_run (the DDS run's nodes and recorder) and
# folla.launch.py start; not the test peers.
FOLLA_BINS="folla_run folla_sim folla_perception folla_planner folla_controller folla_safety folla_record folla_goal folla_link"
folla_build() {
    (
        # rustup's cargo is not on PATH in a shell started before setup installed it.
        if [ -x "$HOME/.cargo/bin/cargo" ]; then PATH="$HOME/.cargo/bin:$PATH"; export PATH; fi
        set --
        for p in $FOLLA_PACKAGES; do set -- "$@" -p "$p"; done
        for b in $FOLLA_BINS; do set -- "$@" --bin "$b"; done
        # The scripts run the binaries from $ROOT/target, whatever CARGO_TARGET_DIR says.
        cd "$ROOT" && CARGO_TARGET_DIR="$ROOT/target" cargo build --release -q "$@"
    ) >&2
}

folla_have_all() {
    for folla_b in "$@"; do [ -x "$BIN_DIR/$folla_b" ] || return 1; done
}

folla_bin_dir() {
    folla_prefix=$1
    shift
    if [ -n "${FOLLA_BIN_DIR:-}" ]; then
        BIN_DIR=$FOLLA_BIN_DIR
        return 0
    fi
    BIN_DIR=$FOLLA_RELEASE_DIR
    if [ "${FOLLA_NO_BUILD:-}" = "1" ] && folla_have_all "$@"; then
        return 0
    fi
    if ! folla_build; then
        folla_have_all "$@" || { echo "$folla_prefix build failed" >&2; exit 1; }
        if [ "$#" -eq 1 ]; then
            echo "$folla_prefix build failed, using the existing $BIN_DIR/$1" >&2
        else
            echo "$folla_prefix build failed, using the existing binaries in $BIN_DIR" >&2
        fi
    fi
}
