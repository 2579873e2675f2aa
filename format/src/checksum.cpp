#include "checksum.h"

#include <xxhash.h>

#include "svolod/format/spec.h"

namespace svolod::format {

std::uint64_t Checksum(std::span<const std::byte> bytes) {
  return XXH3_64bits(bytes.data(), bytes.size());
}

std::uint64_t HeaderChecksum(const std::byte* header, std::span<const std::byte> section_table) {
  XXH3_state_t* state = XXH3_createState();
  XXH3_64bits_reset(state);
  XXH3_64bits_update(state, header, header_offset::kHeaderChecksum);
  XXH3_64bits_update(state, section_table.data(), section_table.size());
  const std::uint64_t digest = XXH3_64bits_digest(state);
  XXH3_freeState(state);
  return digest;
}

}  // namespace svolod::format
