// libFuzzer harness: the checkpoint loader on files whose checksum is right, so that the fuzzer
// gets past the CRC into the header and the sections (a crafted file passes it too). The input is
// the file between the magic and the checksum; a file is refused with CheckpointError, leaving
// the ensemble it was loaded into as it was, or loaded, and nothing else: no crash, no unbounded
// allocation (libFuzzer's -rss_limit_mb watches that).
#include <sys/mman.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "../../src/core/learning/binary_io.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/learning/ensemble.h"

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

// The ensemble of the last accepted header, kept while headers keep its shape: building one per
// input (a worker thread, every buffer) took most of the time, and loading into an ensemble that
// already holds weights is what the loader must get right anyway.
struct CachedEnsemble {
  bamddpg::CheckpointInfo shape;
  std::unique_ptr<bamddpg::Ensemble> ensemble;
};

bool sameShape(const bamddpg::CheckpointInfo& a, const bamddpg::CheckpointInfo& b) {
  return a.members == b.members && a.state_size == b.state_size && a.action_size == b.action_size &&
         a.actor == b.actor && a.critic == b.critic && a.twin_critics == b.twin_critics;
}

// crc32 of every member's networks and their targets.
uLong weightsCrc(const bamddpg::Ensemble& ensemble) {
  uLong crc = crc32(0L, Z_NULL, 0);
  for (int i = 0; i < ensemble.size(); ++i) {
    const bamddpg::DdpgMember& m = ensemble.member(i);
    for (const auto* net : {&m.actor(), &m.actorTarget(), &m.critic(), &m.criticTarget()}) {
      crc = crc32(crc, reinterpret_cast<const Bytef*>(net->params().data()),
                  static_cast<uInt>(sizeof(float) * static_cast<size_t>(net->params().size())));
    }
  }
  return crc;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char kMagic[8] = {'B', 'A', 'M', 'D', 'D', 'P', 'G', '\n'};
  static CachedEnsemble cached;
  std::vector<uint8_t> bytes(kMagic, kMagic + sizeof(kMagic));
  bytes.insert(bytes.end(), data, data + size);
  const uint32_t crc = bamddpg::binary_io::crcOf(bytes.data(), bytes.size());
  const auto* crc_bytes = reinterpret_cast<const uint8_t*>(&crc);
  bytes.insert(bytes.end(), crc_bytes, crc_bytes + sizeof(crc));
  writeFile(bytes);
  bamddpg::CheckpointInfo info;
  try {
    info = bamddpg::inspectCheckpoint(memoryFile());
  } catch (const bamddpg::CheckpointError&) {
    return 0;
  }
  // Building and filling a large ensemble takes long and runs the same code as a small one:
  // headers the loader accepts with more than 100000 parameters (an actors-only file's
  // critics; anything else must fit in the input) stop after the header.
  if (info.parameters() > 1e5) return 0;
  if (!cached.ensemble || !sameShape(cached.shape, info)) {
    bamddpg::EnsembleConfig config = bamddpg::ensembleConfigFor(info);
    config.threads = 1;
    cached.ensemble = std::make_unique<bamddpg::Ensemble>(config);
    cached.shape = info;
  }
  const uLong before = weightsCrc(*cached.ensemble);
  std::string run_state;
  try {
    bamddpg::loadCheckpoint(memoryFile(), *cached.ensemble, nullptr, info.has_run_state ? &run_state : nullptr);
  } catch (const bamddpg::CheckpointError&) {
    // A refused file leaves the caller's ensemble as it was.
    if (weightsCrc(*cached.ensemble) != before) std::abort();
  }
  return 0;
}
