#!/usr/bin/env bash
# Build the HTML documentation with warnings as errors.
#   docs/build.sh           incremental build into docs/_build/html
#   docs/build.sh --clean   remove docs/_build, docs/_generated and docs/api/generated first
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-}" == "--clean" ]]; then
    rm -rf docs/_build docs/_generated docs/api/generated
    shift
fi
python -m sphinx -W --keep-going -b html "$@" docs docs/_build/html
echo "docs built: docs/_build/html/index.html"
