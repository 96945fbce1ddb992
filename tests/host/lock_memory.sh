#!/bin/sh
# --lock-memory (host/src/memory.c): the process's memory locked and resident while it runs
# (/proc/PID/status VmLck within 64 kB of VmRSS, both under the 64 MiB of flock@.service's
# LimitMEMLOCK=); without CAP_IPC_LOCK and under a 64 kB RLIMIT_MEMLOCK, one line naming the
# limit and exit 4. An AddressSanitizer build refuses the option (exit 4, its own line).
# usage: lock_memory.sh PROGRAM ARG... (a command line that runs about 2 s on memq://; the
# process must be able to drop CAP_IPC_LOCK: setpriv, prlimit from util-linux)
set -eu
err=$(mktemp)
trap 'rm -f "$err"' EXIT
"$@" --lock-memory 2>"$err" &
pid=$!
sleep 1
if ! kill -0 $pid 2>/dev/null; then
  rc=0
  wait $pid || rc=$?
  if [ $rc = 4 ] && grep -q "in an AddressSanitizer build" "$err"; then
    echo "lock_memory: refused in this AddressSanitizer build, as documented"
    exit 0
  fi
  echo "FAILED: the program ended at once (exit $rc): $(cat "$err")"
  exit 1
fi
lck=$(awk '/^VmLck:/ {print $2}' /proc/$pid/status)
rss=$(awk '/^VmRSS:/ {print $2}' /proc/$pid/status)
wait $pid
echo "lock_memory: VmLck $lck kB, VmRSS $rss kB"
if [ -z "$lck" ] || [ -z "$rss" ] || [ "$lck" -lt $((rss - 64)) ] || [ "$lck" -gt $((64 * 1024)) ]; then
  echo "FAILED: locked memory $lck kB: not the resident $rss kB (within 64 kB), or over LimitMEMLOCK=64M"
  exit 1
fi
rc=0
setpriv --inh-caps=-ipc_lock --bounding-set=-ipc_lock prlimit --memlock=65536 "$@" --lock-memory 2>"$err" || rc=$?
if [ $rc != 4 ] || [ "$(wc -l <"$err")" != 1 ] || ! grep -q "cannot lock its memory (mlockall: .*RLIMIT_MEMLOCK 64 kB" "$err"; then
  echo "FAILED: under a 64 kB limit without CAP_IPC_LOCK: exit 4 and one line naming the limit (exit $rc: $(cat "$err"))"
  exit 1
fi
echo "lock_memory: refused under a 64 kB limit: $(cat "$err")"
