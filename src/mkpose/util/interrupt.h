// Ctrl-C (SIGINT) and SIGTERM end a long pass cleanly: the first one sets a
// flag that the passes check between frame sets (and a sweep between its
// runs), so they throw Interrupted and their writers remove what they had
// half-written (DIR.partial/), as on any other failure. A second signal
// kills the process as the default action does.
#pragma once

#include <stdexcept>

namespace mkpose {

class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

// Installs the handlers (the mkpose command does, first thing).
void InstallInterruptHandlers();
// The signal that came (SIGINT or SIGTERM), 0 while none has.
int InterruptSignal();
inline void ThrowIfInterrupted() {
  if (InterruptSignal() != 0) throw Interrupted();
}

}  // namespace mkpose
