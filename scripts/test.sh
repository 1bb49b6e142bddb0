#!/usr/bin/env bash
# The whole test suite, as README.md gives it and .ci/run runs it.
#
# Steps that need more than Cargo install what they need first, only when
# it is missing, so a fresh machine and a warm one run the same command.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --release

# `sheen serve` in a real browser (crates/sheen/tests/serve_browser.rs):
# Debian's Chromium and its WebDriver, installed only when missing. The
# test is ignored by plain `cargo test`, so it is run here by name, and
# before the Python module is built: maturin builds sheen-ri with its own
# set of dependencies, after which cargo would build sheen-ri and sheen
# again for this test.
if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
    sudo=""
    if [ "$(id -u)" != 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium chromium-driver
fi
cargo test --release -p sheen --test serve_browser -- --ignored

# The Python module (python/, `import sheen`), tested with pytest. A virtual
# environment in target/py-venv, made only when missing (Debian's python3
# needs python3-venv for that), holds pinned maturin, numpy and pytest; the
# module is built in release into the workspace's target directory, so it
# reuses what `cargo test --release` just compiled, and installed there.
venv=target/py-venv
if [ ! -x "$venv/bin/python" ]; then
    if ! python3 -c "import ensurepip" 2>/dev/null; then
        sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
        $sudo apt-get update -qq && $sudo apt-get install -y -qq python3-venv
    fi
    python3 -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import maturin, numpy, pytest" 2>/dev/null; then
    "$venv/bin/pip" install -q maturin==1.16.0 numpy==2.4.6 pytest==9.2.0
fi
PATH="$PWD/$venv/bin:$PATH" CARGO_TARGET_DIR="$PWD/target" \
    "$venv/bin/pip" install -q --no-build-isolation --no-deps --force-reinstall ./python
"$venv/bin/python" -m pytest -q python/tests

# `sheen farm` on a real one-node Slurm cluster on localhost (a minute or
# two): installs Debian's slurm-wlm and munge with apt-get when they are
# missing (as root, or through sudo), and skips with a message where it
# cannot; stops every daemon it started.
scripts/slurm_test.sh target/release/sheen
