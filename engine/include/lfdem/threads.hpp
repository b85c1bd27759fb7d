// Process-level threading policy of the engine.
//
// Debian's CHOLMOD opens OpenMP teams of a fixed size (more threads than this machine has
// cores) inside its supernodal factorisation; with several simulations per process, or any
// other load, the teams spend most of their time in futex waits. OpenMP reads its thread limit
// from the environment once, when the runtime loads, so the only reliable fix is to set
// OMP_THREAD_LIMIT before the process starts.
#pragma once

#include <string>

namespace lfdem {

// The BLAS must be a thread-safe build (Debian's libopenblas0-pthread, not -serial, whose
// shared buffers corrupt concurrent factorisations); OPENBLAS_NUM_THREADS is set to 1 too.
//
// Call first thing in main(). If OMP_THREAD_LIMIT is unset, sets it to 1 and re-executes the
// program with the same arguments; returns normally when the limit is already set (by the
// user, or by the re-execution) or when re-execution is impossible.
void limit_openmp_threads(char** argv);

// The BLAS kernels the process runs, for benchmark headers: "OpenBLAS <core>" (after the
// engine's own choice of OpenBLAS's AVX-512 kernels where they apply, solver_cholmod.cpp), else
// "not OpenBLAS".
std::string blas_kernels();

}  // namespace lfdem
