#include "lfdem/process_memory.hpp"

#include <malloc.h>

namespace lfdem {

void return_large_blocks_to_system() {
  // Advice to the allocator only: if refused, the adaptive bound stays and nothing else changes.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
}

}  // namespace lfdem
