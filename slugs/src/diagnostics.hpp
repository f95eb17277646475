// Located errors for bad user input (one line `file:line: error: message`, docs/slugs.md).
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

/// `text` with control characters shown as \xNN, so that a message stays one printable line.
inline std::string printable(const std::string& text) {
    static const char* hex = "0123456789abcdef";
    std::string out;
    for (unsigned char c : text) {
        if (c < 0x20 || c == 0x7f) {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        } else {
            out += static_cast<char>(c);
        }
    }
    return out;
}

/// Builds the located message `file:line: error: message`.
inline SpecError located_error(const std::string& file, int line, const std::string& message) {
    return SpecError(printable(file + ":" + std::to_string(line) + ": error: " + message));
}

}  // namespace gk
