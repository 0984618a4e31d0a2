#include "bamddpg/util/text_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace bamddpg {

namespace {

// After a rename only a sync of the directory makes the new name survive a power cut.
void syncDirectoryOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const int fd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void writeFileAtomically(const std::string& path, const void* data, size_t size) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) throw std::system_error(errno, std::generic_category(), "cannot create " + temporary);
  const bool written =
      std::fwrite(data, 1, size, file) == size && std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
  int error = written ? 0 : errno;
  const bool closed = std::fclose(file) == 0;
  if (error == 0 && !closed) error = errno;
  const bool renamed = written && closed && std::rename(temporary.c_str(), path.c_str()) == 0;
  if (error == 0 && !renamed) error = errno;
  if (!renamed) {
    std::remove(temporary.c_str());
    throw std::system_error(error, std::generic_category(), "cannot write " + path);
  }
  syncDirectoryOf(path);
}

void writeTextFile(const std::string& path, const std::string& text) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code error;
  if (!parent.empty()) std::filesystem::create_directories(parent, error);
  if (error) throw std::runtime_error("cannot create the directory " + parent.string() + ": " + error.message());
  writeFileAtomically(path, text.data(), text.size());
}

std::string readTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read " + path);
  return text;
}

}  // namespace bamddpg
