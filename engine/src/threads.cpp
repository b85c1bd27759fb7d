#include "lfdem/threads.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>

namespace lfdem {

void limit_openmp_threads(char** argv) {
  if (std::getenv("OMP_THREAD_LIMIT") != nullptr) return;
  if (setenv("OMP_THREAD_LIMIT", "1", 1) != 0) return;
  // OpenBLAS reads its own variable the same way; one BLAS thread per simulation.
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) setenv("OPENBLAS_NUM_THREADS", "1", 1);
  execv("/proc/self/exe", argv);
  // execv returned: carry on with the runtime's default limit.
}

std::string blas_kernels() {
  using Name = char* (*)();
  const auto name = reinterpret_cast<Name>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  return name ? std::string("OpenBLAS ") + name() : std::string("not OpenBLAS");
}

}  // namespace lfdem
