// BLAS threading policy; see lapack.h.
#include "flaps/solvers/lapack.h"

#include <cstdlib>
#include <mutex>

#ifdef FLAPS_OPENBLAS
extern "C" void openblas_set_num_threads(int);
#endif

namespace flaps::solvers {

void useSingleThreadedBlas() {
  static std::once_flag once;
  std::call_once(once, [] {
#ifdef FLAPS_OPENBLAS
    if (!std::getenv("OPENBLAS_NUM_THREADS")) openblas_set_num_threads(1);
#endif
  });
}

}  // namespace flaps::solvers
