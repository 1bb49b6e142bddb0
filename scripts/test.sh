#!/usr/bin/env bash
# The whole test suite, as README.md gives it and .ci/run runs it.
#
# Steps that need more than Cargo install what they need first, only when
# it is missing, so a fresh machine and a warm one run the same command.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --release

# `sheen farm` on a real one-node Slurm cluster on localhost (about a
# minute): installs Debian's slurm-wlm and munge with apt-get when they are
# missing (as root, or through sudo), and skips with a message where it
# cannot; stops every daemon it started.
scripts/slurm_test.sh target/release/sheen
