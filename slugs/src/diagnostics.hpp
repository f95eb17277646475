// Located errors for bad user input (contract C1: one line `file:line: error: message`).
#pragma once

#include <stdexcept>
#include <string>

namespace gk {

/// A user-facing error. `what()` is the complete one-line message, already located
/// (`file:line: error: ...`) when the error concerns a place in an input file.
class SpecError : public std::runtime_error {
public:
    explicit SpecError(const std::string& message) : std::runtime_error(message) {}
};

/// Builds the located message `file:line: error: message`.
inline SpecError located_error(const std::string& file, int line, const std::string& message) {
    return SpecError(file + ":" + std::to_string(line) + ": error: " + message);
}

}  // namespace gk
