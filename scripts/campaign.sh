#!/usr/bin/env bash
# Runs a ride campaign on Dask with everything it needs: the FMUs (built if missing), the ride
# binary (built, or found up to date), the Python venv with dask (scripts/venv.sh). Arguments go to
# examples/ride/campaign/ride_campaign.py: the campaign file [examples/ride/campaign/example.toml]
# and its options (--scheduler tcp://HOST:PORT, --resume, --out DIR, --workers N ...).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f target/fmu/VehicleBody.fmu ] || [ ! -f target/fmu/ZenerCorner.fmu ]; then
    cargo run --release -q -p cargo-fmu -- build >&2
fi
cargo build --release -q -p ride --example ride
python=$(bash scripts/venv.sh)
if [ $# -eq 0 ] || [[ "$1" == -* ]]; then
    set -- examples/ride/campaign/example.toml "$@"
fi
exec "$python" examples/ride/campaign/ride_campaign.py "$@"
