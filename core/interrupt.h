#pragma once
// Ctrl-C (SIGINT) and SIGTERM as a flag that long loops poll, so they can save their work
// (a checkpoint, a finished shard) and exit cleanly instead of dying mid-write.
namespace nerp {

// Installs the handlers (idempotent). A second Ctrl-C while the first is being handled kills
// the process the usual way.
void install_interrupt_handler();
bool interrupted();
// For tests: pretend Ctrl-C was (or was not) pressed.
void set_interrupted(bool value);

}  // namespace nerp
