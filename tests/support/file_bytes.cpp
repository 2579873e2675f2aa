#include "file_bytes.h"

#include <xxhash.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <stdexcept>

#include "svolod/format/records.h"

namespace svolod::test_support {

using namespace svolod::format;

std::size_t SectionEntry(const Bytes& file, SectionKind kind) {
  const std::uint32_t count = LoadU32(file.data() + 20);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::size_t e = kHeaderSize + i * kSectionEntrySize;
    if (LoadU32(file.data() + e) == static_cast<std::uint32_t>(kind)) return e;
  }
  return 0;
}

std::uint64_t SectionOffset(const Bytes& file, SectionKind kind) {
  return LoadU64(file.data() + SectionEntry(file, kind) + 8);
}

void ResealHeader(Bytes& file) {
  // A patched section count may claim more entries than the file holds: hash what is there.
  const std::size_t count = std::min<std::size_t>(LoadU32(file.data() + 20),
                                                  (file.size() - kHeaderSize) / kSectionEntrySize);
  XXH3_state_t* s = XXH3_createState();
  XXH3_64bits_reset(s);
  XXH3_64bits_update(s, file.data(), header_offset::kHeaderChecksum);
  XXH3_64bits_update(s, file.data() + kHeaderSize, count * kSectionEntrySize);
  StoreU64(file.data() + header_offset::kHeaderChecksum, XXH3_64bits_digest(s));
  XXH3_freeState(s);
}

void Reseal(Bytes& file) {
  const std::uint32_t count = LoadU32(file.data() + 20);
  for (std::uint32_t i = 0; i < count; ++i) {
    std::byte* e = file.data() + kHeaderSize + i * kSectionEntrySize;
    const std::uint64_t offset = LoadU64(e + 8), size = LoadU64(e + 16);
    if (offset + size <= file.size()) StoreU64(e + 24, XXH3_64bits(file.data() + offset, size));
  }
  ResealHeader(file);
}

Bytes ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Bytes out(chars.size());
  for (std::size_t i = 0; i < chars.size(); ++i) out[i] = static_cast<std::byte>(chars[i]);
  return out;
}

void WriteFile(const std::filesystem::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

TempDir::TempDir() {
  std::random_device rd;
  path_ = std::filesystem::temp_directory_path() /
          ("svolod-test-" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace svolod::test_support
