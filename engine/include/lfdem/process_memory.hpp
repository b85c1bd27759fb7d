// Process-level memory policy of the engine.
//
// glibc serves a large allocation with its own mapping and returns it to the system on free,
// but the first time such a block of up to 32 MiB is freed it raises that size bound to the
// block's size: from then on the solver's per-factorisation blocks of a few to a few tens of
// MiB (CHOLMOD's update workspace, the single-precision factor, the matrix arrays when the
// pattern grows) come from the main heap, where freed space is kept and holes between live
// blocks cannot go back. Measured (engine/bench/growth.sh, validation/growth_*.txt): peak
// resident memory of an N = 2000 run over 0.03 strain 163 MiB with glibc's adaptive bound,
// 113 MiB with it fixed at 1 MiB, CPU time within the noise.
//
// The price of returning those blocks is that every factorisation touches fresh pages: the
// factor's values (whose pages the single-precision copy hands back, FloatFactor::take_values)
// and the copy itself are faulted in again, 4 KiB at a time. So blocks of kHugePageBlock bytes
// and more are advised to the kernel as transparent huge pages (madvise MADV_HUGEPAGE; honoured
// when /sys/kernel/mm/transparent_hugepage/enabled is "madvise" or "always", a no-op under
// "never"), which makes those faults 512 times fewer. Measured in engine/README.md.
#pragma once

#include <cstddef>

namespace lfdem {

// Blocks from one huge page on are advised as huge pages and start on a huge-page boundary
// (those of CHOLMOD and of the engine's own aligned allocator); their last huge page may be
// partly unused, so each such block may cost up to 2 MiB more resident memory than its size.
inline constexpr std::size_t kHugePage = std::size_t(2) << 20;  // x86-64's transparent huge page
inline constexpr std::size_t kHugePageBlock = kHugePage;

// Fixes glibc's bound for served-by-mapping allocations at 1 MiB (mallopt M_MMAP_THRESHOLD,
// which also turns the adaptive bound off) and routes CHOLMOD's allocations through
// advise_huge_pages. Call first thing in main(), once; it touches only the allocator's policy
// (no effect on results: the engine's vectorised kernels use arrays aligned by their own
// allocator, Aligned64 in float_factor.hpp).
void set_process_memory_policy();

// Advises the whole pages inside [p, p + bytes) as transparent huge pages if bytes >=
// kHugePageBlock. Advice only: refused or unsupported, nothing changes.
void advise_huge_pages(void* p, std::size_t bytes);

// While one lives, CHOLMOD's allocations of exactly `bytes` bytes on this thread are not
// advised as huge pages. For the supernodal factorisation's update workspace (maxcsize
// doubles, allocated afresh by each factorisation): it is touched only in part, and as huge
// pages its touched 2 MiB extents would be resident whole (+16 MB at N = 8000, for no speed).
class NoHugePagesForSize {
 public:
  explicit NoHugePagesForSize(std::size_t bytes);
  ~NoHugePagesForSize();
  NoHugePagesForSize(const NoHugePagesForSize&) = delete;
  NoHugePagesForSize& operator=(const NoHugePagesForSize&) = delete;

 private:
  std::size_t previous_;
};

// Returns the memory of the whole kHugePage-aligned extents inside [p, p + bytes) to the system
// (madvise MADV_DONTNEED: they read as zeros afterwards and cost nothing until written), so
// that a huge page is never split by giving back part of it (a split extent would be faulted
// in again 4 KiB at a time). Returns the end of the last extent given back (p if none).
char* drop_huge_extents(char* p, std::size_t bytes);

}  // namespace lfdem
