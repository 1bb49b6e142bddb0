#!/usr/bin/env bash
# The whole test suite, as README.md gives it and .ci/run runs it.
#
# Steps that need more than Cargo install what they need first, only when
# it is missing, so a fresh machine and a warm one run the same command.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --release
