// Transparent huge pages for the `ban` process's heap (docs/recovery.md, "Speed").
//
// On a kernel whose transparent huge pages are "madvise" (Debian's default), every 4 KiB page a
// tensor or buffer first touches is one page fault: 170,000 of them (0.8 s of system time) in a
// `ban recover` of a 10,000-frame clip. glibc's tunable glibc.malloc.hugetlb=1 makes malloc
// advise the kernel to back its heap with 2 MiB pages instead, but glibc reads tunables only at
// process start, so the executable re-executes itself once with the tunable added. Nothing
// computed changes: the same instructions run on the same values, with fewer page faults.
#pragma once

#include <string>

namespace ban::cli {

// Re-executes /proc/self/exe with `argv` and glibc.malloc.hugetlb=1 appended to GLIBC_TUNABLES,
// once, before anything else runs (the re-executed process, told by a marker variable it removes
// at once, never tries again). Returns (doing nothing) when BAN_HUGE_PAGES=0, when
// GLIBC_TUNABLES already names glibc.malloc.hugetlb (the re-executed process, or the caller's
// own choice), when the kernel's transparent huge pages are not "madvise" ("always" needs no
// advice, "never" ignores it), or when the exec fails (the environment is then restored).
void reexec_with_huge_pages(char** argv);

// Keeps 64 MiB of freed memory at the top of each malloc heap mapped (mallopt M_TOP_PAD, the
// tunable glibc.malloc.top_pad), where glibc's default of 128 KiB gives the pages of every
// large tensor freed at the top back to the kernel, only for the next one to fault them in again
// (cleared) a moment later. `ban recover` of a 10,000-frame clip: 1.96 -> 1.72 s, system time
// 0.57 -> 0.34 s, peak memory +24 MiB (docs/recovery.md, "Speed"). Does nothing when
// GLIBC_TUNABLES names glibc.malloc.top_pad (the caller's own choice). Call first in main.
void pad_heap_top();

// One line for `ban doctor`: "64 MiB (mallopt M_TOP_PAD)", or the caller's tunable.
std::string heap_top_pad_status();

// One line for `ban doctor`: whether this process's heap uses huge pages, and why, e.g.
// "on (glibc.malloc.hugetlb=1; kernel transparent huge pages: madvise)".
std::string huge_pages_status();

}  // namespace ban::cli
