#!/usr/bin/env bash
# launch-prefix for nodes whose input a test node creates first (a trained model):
#   wait_for_file.sh FILE TIMEOUT_S command args...
# waits until FILE exists (at most TIMEOUT_S seconds, then fails loudly), then runs the command.
set -euo pipefail
file="$1"
timeout_s="$2"
shift 2
deadline=$((SECONDS + timeout_s))
while [ ! -e "$file" ]; do
  if [ "$SECONDS" -ge "$deadline" ]; then
    echo "wait_for_file.sh: $file did not appear within ${timeout_s} s; not starting $1" >&2
    exit 1
  fi
  sleep 0.2
done
exec "$@"
