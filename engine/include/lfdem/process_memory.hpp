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
#pragma once

namespace lfdem {

// Fixes glibc's bound for served-by-mapping allocations at 1 MiB (mallopt M_MMAP_THRESHOLD,
// which also turns the adaptive bound off). Call first thing in main(), once; it touches only
// the allocator's policy (no effect on results: the engine's vectorised kernels use arrays
// aligned by their own allocator, Aligned64 in float_factor.hpp).
void return_large_blocks_to_system();

}  // namespace lfdem
