#pragma once
// Reading an input file (URDF, YAML, OctoMap) whole, safely: only a regular file of bounded size.
// A directory, a FIFO (whose open waits for a writer) or a device such as /dev/zero (which never
// ends) given as a file is refused, so that a wrong path can neither hang a program nor exhaust
// its memory. Every reader of Tandem's input files goes through this one function.
#include <cstddef>
#include <string>

namespace tandem {

/// The bytes of the regular file `path`. Throws tandem::Error "PATH: ..." naming `what` (e.g.
/// "URDF file") when the file cannot be opened, is not a regular file, or holds more than
/// `max_bytes` (also when it grows beyond them while it is read).
std::string read_regular_file(const std::string& path, std::size_t max_bytes,
                              const std::string& what);

}  // namespace tandem
