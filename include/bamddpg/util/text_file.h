// Result files (tables, summaries, a run's logs): written and read whole, with their directory created, or a clear
// error.
#pragma once

#include <string>

namespace bamddpg {

// Writes `text` to `path`, creating the missing directories above it. Throws std::runtime_error
// naming the path when it cannot (a table silently missing after a long run is a loss).
void writeTextFile(const std::string& path, const std::string& text);

// The whole file. Throws std::runtime_error naming the path when it cannot be read.
std::string readTextFile(const std::string& path);

}  // namespace bamddpg
