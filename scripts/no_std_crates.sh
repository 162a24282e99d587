#!/usr/bin/env bash
# The workspace's #![no_std] crates that exist in this checkout (built for thumbv7em in CI).
cd "$(dirname "$0")/.."
for crate in fmath lugre ukf rig_model abs_rt; do
    [ -f "crates/$crate/Cargo.toml" ] && echo "$crate"
done
exit 0
