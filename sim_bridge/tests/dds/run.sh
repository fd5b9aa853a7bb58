#!/bin/sh
# sim_bridge/tests/dds/run.sh [FOLLA_SIM_BINARY]
# Runs the Cyclone DDS check of the folla_sim node inside a private network namespace.
# Default binary: $CARGO_TARGET_DIR/debug/folla_sim (or target/debug/folla_sim).
set -eu
root=$(cd "$(dirname "$0")/../../.." && pwd)
bin=${1:-${CARGO_TARGET_DIR:-$root/target}/debug/folla_sim}
exec "$root/launch_scripts/netns" "$root/.venv/bin/python" "$root/sim_bridge/tests/dds/check_sim_dds.py" "$bin"
