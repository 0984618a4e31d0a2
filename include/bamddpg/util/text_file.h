// Result files (tables, summaries, a run's logs): written and read whole, with their directory created, or a clear
// error.
#pragma once

#include <cstddef>
#include <string>

namespace bamddpg {

// Writes `text` to `path`, creating the missing directories above it, atomically (as
// writeFileAtomically). Throws std::runtime_error naming the path when it cannot (a table silently
// missing after a long run is a loss).
void writeTextFile(const std::string& path, const std::string& text);

// Writes to PATH.tmp.PID, fsyncs it and renames it over `path`: a kill, a crash or a full disk
// leaves the old file or the new one, never a part (a run's learning curve is in no checkpoint).
// Throws std::system_error (the OS's error, what() naming the path); no temporary is left but a
// killed one.
void writeFileAtomically(const std::string& path, const void* data, size_t size);

// The whole file. Throws std::runtime_error naming the path when it cannot be read.
std::string readTextFile(const std::string& path);

}  // namespace bamddpg
