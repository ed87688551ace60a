// The exit codes of every hmcl app, in one place (README "Exit codes", docs/conventions.md).
#pragma once

#include <stdexcept>

namespace hmcl {

enum ExitCode : int {
  kExitOk = 0,           // done (warnings on stderr may say what was missing)
  kExitError = 1,        // a run-time or config error; the message names the file, key or channel
  kExitUsage = 2,        // a bad command line: unknown or conflicting options, a malformed --set
  kExitUnusableInput = 3,  // the input cannot give a result: not an LCM log, a needed channel missing
  kExitRefused = 4,      // an output would overwrite an input; nothing was written
  kExitInterrupted = 130,  // Ctrl-C / SIGTERM in batch mode; outputs left as they were
};

// A bad command line found after parsing: conflicting flags, a malformed flag value (kExitUsage).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An input that is readable but cannot give a result (exit code kExitUnusableInput).
class UnusableInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An output that resolves to an input (exit code kExitRefused).
class RefusedOutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The exit code an app returns for an exception that ended it (the types above; else kExitError).
inline int exitCodeOf(const std::exception& e) {
  if (dynamic_cast<const UsageError*>(&e)) return kExitUsage;
  if (dynamic_cast<const UnusableInputError*>(&e)) return kExitUnusableInput;
  if (dynamic_cast<const RefusedOutputError*>(&e)) return kExitRefused;
  return kExitError;
}

}  // namespace hmcl
