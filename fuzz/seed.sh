#!/bin/sh
# Refresh the seed corpora from the shipped models and the test fixtures (run from anywhere).
set -e
here=$(cd "$(dirname "$0")" && pwd)
root="$here/.."
u="$here/seeds/parse_urdf"
s="$here/seeds/parse_scenario"
mkdir -p "$u" "$s"
for f in "$root"/robots/*.urdf "$root"/tests/fixtures/*/*.urdf; do
    [ -f "$f" ] || continue
    cp "$f" "$u/$(basename "$(dirname "$f")")_$(basename "$f")"
done
for f in "$root"/robots/*.json "$root"/tests/fixtures/*/*.json; do
    [ -f "$f" ] || continue
    case "$f" in */pinocchio/*) continue ;; esac
    cp "$f" "$s/$(basename "$(dirname "$f")")_$(basename "$f")"
done
# The CSV files the scenarios name, next to them (the target reads scenarios as if they were
# seeds/parse_scenario/fuzz.json).
for f in "$root"/robots/*.csv "$root"/tests/fixtures/*/*.csv; do
    [ -f "$f" ] || continue
    cp "$f" "$s/$(basename "$f")"
done
echo "seeds: $(ls "$u" | wc -l) URDF, $(ls "$s" | wc -l) scenario files"
