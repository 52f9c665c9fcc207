#include "sim/ode_runtime.h"

#include <ode/ode.h>

#include <cstdlib>
#include <mutex>

namespace msnav::sim {

void ensure_ode_ready() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    std::atexit([] { dCloseODE(); });
  });
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

}  // namespace msnav::sim
