// Little-endian binary writing and bounds-checked reading for the checkpoint format.
// Private to the core library.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/learning/mlp.h"

namespace bamddpg {
namespace binary_io {

class Writer {
 public:
  template <typename T>
  void put(T value) {
    static_assert(std::is_trivially_copyable<T>::value, "plain values only");
    const auto* p = reinterpret_cast<const uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename T>
  void putArray(const T* data, size_t count) {
    put<uint64_t>(count);
    const auto* p = reinterpret_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + count * sizeof(T));
  }
  void putString(const std::string& s) { putArray(s.data(), s.size()); }
  void putShape(const MlpShape& shape) {
    put<uint32_t>(static_cast<uint32_t>(shape.layer_sizes.size()));
    for (int size : shape.layer_sizes) put<int32_t>(size);
    put<int32_t>(static_cast<int32_t>(shape.output_activation));
  }
  template <typename Engine>
  void putEngine(const Engine& engine) {
    std::ostringstream text;
    text << engine;
    putString(text.str());
  }
  std::vector<uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

class Reader {
 public:
  Reader(const std::vector<uint8_t>& bytes, size_t end, std::string path)
      : bytes_(bytes), end_(end), path_(std::move(path)) {}

  template <typename T>
  T get() {
    T value;
    need(sizeof(T));
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  template <typename T>
  std::vector<T> getArray(size_t expected_count) {
    const auto count = get<uint64_t>();
    if (count != expected_count) {
      fail("an array holds " + std::to_string(count) + " values where " + std::to_string(expected_count) +
           " were expected");
    }
    return getValues<T>(count);
  }
  template <typename T>
  std::vector<T> getAnyArray(size_t max_count) {
    const auto count = get<uint64_t>();
    if (count > max_count) fail("an array is larger than possible");
    return getValues<T>(count);
  }
  std::string getString() {
    const auto chars = getAnyArray<char>(1 << 20);
    return std::string(chars.begin(), chars.end());
  }
  MlpShape getShape() {
    MlpShape shape;
    const auto count = get<uint32_t>();
    if (count < 2 || count > 64) fail("a network has " + std::to_string(count) + " layer sizes");
    for (uint32_t i = 0; i < count; ++i) shape.layer_sizes.push_back(get<int32_t>());
    const auto activation = get<int32_t>();
    if (activation < 0 || activation > static_cast<int32_t>(Activation::kLinear)) fail("unknown activation");
    shape.output_activation = static_cast<Activation>(activation);
    try {
      shape.validate("network");
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    return shape;
  }
  template <typename Engine>
  Engine getEngine() {
    std::istringstream text(getString());
    Engine engine;
    text >> engine;
    if (!text) fail("a random generator state is unreadable");
    return engine;
  }
  [[noreturn]] void fail(const std::string& what) const { throw CheckpointError("checkpoint " + path_ + ": " + what); }

 private:
  void need(size_t n) const {
    if (pos_ + n > end_) fail("truncated (ends inside a record)");
  }
  template <typename T>
  std::vector<T> getValues(size_t count) {
    if (count > (end_ - pos_) / sizeof(T)) fail("truncated (an array runs past the end)");
    std::vector<T> values(count);
    if (count > 0) std::memcpy(values.data(), bytes_.data() + pos_, count * sizeof(T));  // data() may be null
    pos_ += count * sizeof(T);
    return values;
  }

  const std::vector<uint8_t>& bytes_;
  size_t end_;
  size_t pos_ = 0;
  std::string path_;
};

inline uint32_t crcOf(const uint8_t* data, size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed large buffers in pieces.
  while (size > 0) {
    const uInt piece = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
    crc = crc32(crc, data, piece);
    data += piece;
    size -= piece;
  }
  return static_cast<uint32_t>(crc);
}

}  // namespace binary_io
}  // namespace bamddpg
