// libFuzzer harness: the checkpoint loader on files whose checksum is right, so that the fuzzer
// gets past the CRC into the header and the sections (a crafted file passes it too). The input is
// the file between the magic and the checksum; a file is refused with CheckpointError or loaded,
// and nothing else: no crash, no unbounded allocation (libFuzzer's -rss_limit_mb watches that).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "../../src/core/binary_io.h"
#include "bamddpg/checkpoint.h"
#include "bamddpg/ensemble.h"

namespace {

// One in-memory file for the whole run: loading goes through a path, as it does for real files.
const std::string& memoryFile() {
  static const std::string path = [] {
    const int fd = memfd_create("bamddpg_fuzz_checkpoint", 0);
    if (fd < 0) std::abort();
    return "/proc/self/fd/" + std::to_string(fd);
  }();
  return path;
}

void writeFile(const std::vector<uint8_t>& bytes) {
  const int fd = std::stoi(memoryFile().substr(std::strlen("/proc/self/fd/")));
  if (ftruncate(fd, 0) != 0) std::abort();
  if (pwrite(fd, bytes.data(), bytes.size(), 0) != static_cast<ssize_t>(bytes.size())) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char kMagic[8] = {'B', 'A', 'M', 'D', 'D', 'P', 'G', '\n'};
  std::vector<uint8_t> bytes(kMagic, kMagic + sizeof(kMagic));
  bytes.insert(bytes.end(), data, data + size);
  const uint32_t crc = bamddpg::binary_io::crcOf(bytes.data(), bytes.size());
  const auto* crc_bytes = reinterpret_cast<const uint8_t*>(&crc);
  bytes.insert(bytes.end(), crc_bytes, crc_bytes + sizeof(crc));
  writeFile(bytes);
  try {
    const bamddpg::CheckpointInfo info = bamddpg::inspectCheckpoint(memoryFile());
    // Building and filling a large ensemble takes long and runs the same code as a small one:
    // headers the loader accepts with more than 100000 parameters (an actors-only file's
    // critics; anything else must fit in the input) stop after the header.
    if (info.parameters() > 1e5) return 0;
    bamddpg::EnsembleConfig config = bamddpg::ensembleConfigFor(info);
    config.threads = 1;
    bamddpg::Ensemble ensemble(config);
    std::string run_state;
    bamddpg::loadCheckpoint(memoryFile(), ensemble, nullptr, info.has_run_state ? &run_state : nullptr);
  } catch (const bamddpg::CheckpointError&) {
  }
  return 0;
}
