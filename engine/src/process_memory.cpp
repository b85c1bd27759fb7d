#include "lfdem/process_memory.hpp"

#include <SuiteSparse_config.h>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

namespace lfdem {
namespace {

thread_local std::size_t t_no_huge_size = 0;  // NoHugePagesForSize's size on this thread (0: none)

bool wants_huge(size_t n) { return n >= kHugePageBlock && n != t_no_huge_size; }

// CHOLMOD's allocator (SuiteSparse_config's function pointers): the C library's, with the
// large blocks advised. calloc of a fresh mapping does not touch it, so the advice comes before
// the first fault either way.
void* cholmod_malloc(size_t n) {
  if (!wants_huge(n)) return std::malloc(n);
  // Large blocks start on a huge-page boundary, so that none of their extents straddles one.
  void* p = std::aligned_alloc(kHugePage, (n + kHugePage - 1) / kHugePage * kHugePage);
  advise_huge_pages(p, n);
  return p;
}
void* cholmod_calloc(size_t n, size_t size) {
  void* p = std::calloc(n, size);
  if ((size == 0 || n <= SIZE_MAX / size) && wants_huge(n * size)) advise_huge_pages(p, n * size);
  return p;
}
void* cholmod_realloc(void* old, size_t n) {
  void* p = std::realloc(old, n);
  if (wants_huge(n)) advise_huge_pages(p, n);
  return p;
}

// The whole units of `unit` bytes (aligned to `unit`) inside [p, p + bytes): begin and end,
// end <= begin when there is none.
struct Units {
  std::uintptr_t begin, end;
};
Units whole_units(const void* p, std::size_t bytes, std::uintptr_t unit) {
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  return {(at + unit - 1) / unit * unit, (at + bytes) / unit * unit};
}

}  // namespace

void advise_huge_pages(void* p, std::size_t bytes) {
  if (p == nullptr || bytes < kHugePageBlock) return;
  const long page = sysconf(_SC_PAGESIZE);
  if (page <= 0) return;
  const Units u = whole_units(p, bytes, static_cast<std::uintptr_t>(page));
  if (u.end > u.begin) madvise(reinterpret_cast<void*>(u.begin), u.end - u.begin, MADV_HUGEPAGE);
}

NoHugePagesForSize::NoHugePagesForSize(std::size_t bytes) : previous_(t_no_huge_size) {
  t_no_huge_size = bytes;
}
NoHugePagesForSize::~NoHugePagesForSize() { t_no_huge_size = previous_; }

char* drop_huge_extents(char* p, std::size_t bytes) {
  const Units u = whole_units(p, bytes, kHugePage);
  if (u.end <= u.begin) return p;
  // Advice only: if the kernel refuses, the pages simply stay resident.
  madvise(reinterpret_cast<void*>(u.begin), u.end - u.begin, MADV_DONTNEED);
  return reinterpret_cast<char*>(u.end);
}

void set_process_memory_policy() {
  // Advice to the allocator only: if refused, the adaptive bound stays and nothing else changes.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  SuiteSparse_config.malloc_func = cholmod_malloc;
  SuiteSparse_config.calloc_func = cholmod_calloc;
  SuiteSparse_config.realloc_func = cholmod_realloc;
  SuiteSparse_config.free_func = std::free;
}

}  // namespace lfdem
