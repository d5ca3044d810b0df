#!/usr/bin/env bash
# Creates .venv with the pinned Python packages the tests use (once; again when the pins change) and
# prints its python's path.
set -euo pipefail
cd "$(dirname "$0")/.."
req=tests/python/requirements.txt
stamp=.venv/.requirements
if [ ! -x .venv/bin/python ] || ! cmp -s "$req" "$stamp"; then
    python3 -m venv .venv >&2
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r "$req" >&2
    cp "$req" "$stamp"
fi
echo "$PWD/.venv/bin/python"
