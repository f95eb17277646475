// Reading .slugsin files with located errors.
#pragma once

#include <string>

#include "spec.hpp"

namespace gk {

/// Parses the text of a .slugsin file (`path` is used in messages only).
///
/// Format (SLUGS `doc/input_formats.md`): section headers `[INPUT] [OUTPUT] [ENV_INIT]
/// [SYS_INIT] [ENV_TRANS] [SYS_TRANS] [ENV_LIVENESS] [SYS_LIVENESS]`, each possibly repeated;
/// blank lines and lines starting with `#` are ignored; one bit name per line in INPUT/OUTPUT;
/// one prefix formula per line elsewhere over `! & | ^ 0 1`, bits `x` / `x'`, and memo
/// buffers `$ N f0 .. fN-1` (value fN-1) in which `? i` recalls entry i of the innermost
/// buffer. A formula may use only bits declared on earlier lines, and only those its
/// section allows (ENV_INIT: unprimed inputs; SYS_INIT: unprimed bits; ENV_TRANS: unprimed
/// bits and primed inputs; SYS_TRANS and the LIVENESS sections: all).
///
/// Returns the Spec; throws SpecError `path:line: error: ...` naming the token at fault.
Spec parse_slugsin(const std::string& text, const std::string& path);

/// Reads the file at `path` and parses it; throws SpecError if it cannot be read.
Spec read_slugsin(const std::string& path);

}  // namespace gk
