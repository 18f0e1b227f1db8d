#include <unistd.h>

#include <cstdlib>
#include <string>

#include "cli/app.h"
#include "math/blas.h"

int main(int argc, char** argv) {
  // OpenBLAS reads OPENBLAS_CORETYPE when it loads (before main): to run its AVX-512 kernels on
  // CPUs it would otherwise give AVX2 ones (math::openblas_coretype_to_choose), restart once
  // with the variable set. The variable is then set, so the restart cannot repeat; when exec
  // fails the program just goes on with OpenBLAS's own choice.
  const std::string core = relight::math::openblas_coretype_to_choose();
  if (!core.empty() && setenv("OPENBLAS_CORETYPE", core.c_str(), 1) == 0 &&
      setenv(relight::math::kChosenCoretypeVariable, core.c_str(), 1) == 0) {
    execv("/proc/self/exe", argv);
    unsetenv("OPENBLAS_CORETYPE");
    unsetenv(relight::math::kChosenCoretypeVariable);
  }
  return relight::cli::main(argc, argv);
}
