#include "mkpose/util/interrupt.h"

#include <csignal>

namespace mkpose {

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void OnInterrupt(int signal) { g_signal = signal; }

}  // namespace

void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  // The second signal takes the default action; SA_RESTART so that reads and
  // writes in progress finish instead of failing with EINTR.
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  for (int signal : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    sigaction(signal, nullptr, &old);
    // One ignored at start (a background job of a script, nohup) stays so.
    if (old.sa_handler != SIG_IGN) sigaction(signal, &action, nullptr);
  }
}

int InterruptSignal() { return g_signal; }

}  // namespace mkpose
