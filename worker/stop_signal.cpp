#include "stop_signal.hpp"

#include <csignal>
#include <initializer_list>

namespace shearflow::worker {
namespace {

// Written only by the handler; sig_atomic_t stores are async-signal-safe.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void record_stop_signal(int signal_number) {
  g_stop_signal = signal_number;
}

}  // namespace

void install_stop_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = record_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // blocking I/O carries on; the loop polls the flag
  for (const int signal_number : {SIGTERM, SIGINT, SIGUSR1}) {
    sigaction(signal_number, &action, nullptr);
  }
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, nullptr);
}

bool stop_requested() {
  return g_stop_signal != 0;
}

int stop_signal_number() {
  return g_stop_signal;
}

void request_stop() {
  g_stop_signal = SIGTERM;
}

}  // namespace shearflow::worker
