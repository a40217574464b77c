#pragma once
/// The process-wide interruption flag: SIGINT / SIGTERM ask long computations to stop.
///
/// The `cafes` executable installs the handlers (install_interrupt_handlers); the first
/// signal only sets the flag, a second one ends the process at once (exit 128 + signal).
/// Library code polls the flag where stopping is safe: the planner (through
/// PlanOptions::terminate, set by the CLI), the design pipeline between solves and the
/// simulation's integration loop (throw_if_interrupted). A caller stops one call with its own
/// `terminate` instead (PlanOptions, design_greenhouse, SimulationSettings), as the Python
/// module does on Ctrl-C. Without installed handlers the flag stays clear and nothing
/// changes. Polling is one relaxed atomic load.
#include <functional>
#include <stdexcept>
#include <string>

namespace cafes {

/// Thrown by throw_if_interrupted() and by the computations a caller's `terminate` stops
/// (design_greenhouse, simulate); the CLI maps it to exit 130 (nothing is written).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& what = "interrupted by a signal") : std::runtime_error(what) {}
};

/// Installs SIGINT and SIGTERM handlers: the first signal sets the flag, the second
/// calls _exit(128 + signal). Idempotent.
void install_interrupt_handlers();
/// Registers a function the handler calls before a second signal ends the process (e.g.
/// to unlink a temporary output file). It runs inside the signal handler: only
/// async-signal-safe calls (unlink, write). nullptr clears it.
void on_abort(void (*cleanup)());
/// True once a signal has arrived (or request_interrupt() was called).
bool interrupted();
/// The signal that arrived first (SIGINT, SIGTERM), 0 if none or set by request_interrupt().
int interrupt_signal();
/// Sets the flag as a signal would (tests, embedding applications).
void request_interrupt();
/// Clears the flag (tests, embedding applications).
void clear_interrupt();
/// Throws Interrupted when the flag is set.
void throw_if_interrupted();
/// The same, and then Interrupted(what) when the caller's `terminate` (if set) returns true.
void throw_if_interrupted(const std::function<bool()>& terminate, const char* what);

}  // namespace cafes
