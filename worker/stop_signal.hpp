#pragma once

namespace shearflow::worker {

// Installs handlers for SIGTERM, SIGINT and SIGUSR1 (the signal Slurm sends before a
// time limit) that only record the signal, and ignores SIGPIPE.
void install_stop_signal_handlers();
// True once one of the signals arrived (or request_stop() was called).
bool stop_requested();
// The signal that asked to stop, 0 if none.
int stop_signal_number();
// Asks the worker to stop as a signal would (tests, embedding).
void request_stop();

}  // namespace shearflow::worker
