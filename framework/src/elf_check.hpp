#pragma once
// Internal: a shared library checked before dlopen() maps it. The dynamic loader maps each
// loadable segment straight from the file, so a truncated library (a copy cut short, a full
// disk) is mapped past the file's end and the first touch of those pages is SIGBUS: a crash no
// error handling can catch. Checking the ELF headers against the file size turns it into an error.
#include <string>

namespace mavplan::detail {

// Why `path` is not a complete 64-bit ELF shared object for this machine, or "".
std::string elfProblem(const std::string& path);

}  // namespace mavplan::detail
