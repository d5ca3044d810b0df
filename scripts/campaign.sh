#!/usr/bin/env bash
# Runs a ride campaign on Dask with everything it needs: the FMUs (built if missing), the ride
# binary (built, or found up to date), the Python venv with dask (scripts/venv.sh). Arguments go to
# examples/ride/campaign/ride_campaign.py: the campaign file [examples/ride/campaign/example.toml]
# and its options (--scheduler tcp://HOST:PORT, --resume, --out DIR, --workers N ...).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f target/fmu/VehicleBody.fmu ] || [ ! -f target/fmu/ZenerCorner.fmu ]; then
    echo "campaign.sh: building the FMUs (cargo run --release -p cargo-fmu -- build)" >&2
    cargo run --release -q -p cargo-fmu -- build >&2
fi
# The book's command (docs/campaigns.md), from the workspace root: the same features, so the binary that
# `cargo run --release --example ride` built is up to date here (`-p ride` would unify the
# features of ride's dependencies alone, a different build). Cargo's progress shows on stderr.
echo "campaign.sh: the ride binary (cargo build --release --example ride)" >&2
cargo build --release --example ride >&2
python=$(bash scripts/venv.sh)
if [ $# -eq 0 ] || [[ "$1" == -* ]]; then
    set -- examples/ride/campaign/example.toml "$@"
fi
exec "$python" examples/ride/campaign/ride_campaign.py "$@"
