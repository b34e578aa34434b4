#!/usr/bin/env bash
# The ban executable re-executes itself with glibc.malloc.hugetlb=1 where the kernel's
# transparent huge pages are "madvise" (tools/ban/huge_pages.hpp): `ban doctor` says so, the
# opt-outs are honoured, and nothing a command computes, prints or returns changes; the same for
# the heap's 64 MiB top pad (pad_heap_top).
set -euo pipefail
: "${BAN_CLI:?}" "${BAN_DATA_DIR:?}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mode=$(sed -n 's/.*\[\(.*\)\].*/\1/p' /sys/kernel/mm/transparent_hugepage/enabled 2>/dev/null || true)
status() { env "$@" "$BAN_CLI" doctor | sed -n 's/^heap huge pages: *//p'; }
case "$mode" in
  madvise)
    status | grep -q "^on (glibc.malloc.hugetlb=1; kernel transparent huge pages: madvise)$"
    # The caller's other tunables are kept beside it.
    status GLIBC_TUNABLES=glibc.malloc.arena_max=4 | grep -q "^on (glibc.malloc.hugetlb=1;"
    status BAN_HUGE_PAGES=0 | grep -q "^off (BAN_HUGE_PAGES=0;"
    status GLIBC_TUNABLES=glibc.malloc.hugetlb=0 | grep -q "^off (GLIBC_TUNABLES sets glibc.malloc.hugetlb=0;"
    # A re-executed process whose GLIBC_TUNABLES glibc dropped (set-user-ID) must not try again.
    timeout 60 env BAN_HUGE_PAGES_REEXECUTED=1 "$BAN_CLI" doctor >"$work/again.txt"
    grep -q "^heap huge pages: *off (" "$work/again.txt"
    ;;
  always) status | grep -q "^on (kernel transparent huge pages: always)$" ;;
  *) status | grep -q "^off (kernel transparent huge pages: " ;;
esac
clip="$BAN_DATA_DIR/cmu/running/02_03.amc"
"$BAN_CLI" convert "$clip" --asf "$BAN_DATA_DIR/cmu/asf/02.asf" -o "$work/clip.csv" >/dev/null
"$BAN_CLI" corrupt "$work/clip.csv" --protocol random:0.3 --seed 5 -o "$work/damaged.csv" >/dev/null
"$BAN_CLI" recover "$work/damaged.csv" -o "$work/on.csv" >"$work/on.txt"
BAN_HUGE_PAGES=0 "$BAN_CLI" recover "$work/damaged.csv" -o "$work/off.csv" >"$work/off.txt"
cmp "$work/on.csv" "$work/off.csv"
diff <(sed "s|$work/on.csv|OUT|" "$work/on.txt") <(sed "s|$work/off.csv|OUT|" "$work/off.txt")
# The heap's top pad (pad_heap_top) changes no value either; the caller's tunable wins.
status_pad() { env "$@" "$BAN_CLI" doctor | sed -n 's/^heap top pad: *//p'; }
status_pad | grep -q "^64 MiB (mallopt M_TOP_PAD)$"
status_pad GLIBC_TUNABLES=glibc.malloc.top_pad=131072 | grep -q "^the caller's (GLIBC_TUNABLES names glibc.malloc.top_pad)$"
GLIBC_TUNABLES=glibc.malloc.top_pad=131072 BAN_HUGE_PAGES=0 "$BAN_CLI" recover "$work/damaged.csv" -o "$work/nopad.csv" >"$work/nopad.txt"
cmp "$work/on.csv" "$work/nopad.csv"
diff <(sed "s|$work/on.csv|OUT|" "$work/on.txt") <(sed "s|$work/nopad.csv|OUT|" "$work/nopad.txt")
# Arguments, errors and exit codes pass through the re-execution unchanged.
set +e
"$BAN_CLI" recover "$work/missing file.csv" -o "$work/x.csv" 2>"$work/err-on.txt"
rc_on=$?
BAN_HUGE_PAGES=0 "$BAN_CLI" recover "$work/missing file.csv" -o "$work/x.csv" 2>"$work/err-off.txt"
rc_off=$?
set -e
[ "$rc_on" -eq 1 ] && [ "$rc_off" -eq 1 ] || { echo "exit codes $rc_on and $rc_off, expected 1"; exit 1; }
cmp "$work/err-on.txt" "$work/err-off.txt"
grep -q "missing file.csv" "$work/err-on.txt"
[ ! -e "$work/x.csv" ]
echo "huge pages: $mode, checked"
