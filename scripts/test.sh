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
# test is ignored by plain `cargo test`, so it is run here by name.
if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
    sudo=""
    if [ "$(id -u)" != 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium chromium-driver
fi
cargo test --release -p sheen --test serve_browser -- --ignored
