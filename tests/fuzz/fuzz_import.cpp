// libFuzzer target for a mesh importer: any byte string, saved with the extension this target is
// built for (SVOLOD_FUZZ_EXTENSION: .obj .ply .off .stl .gltf .drc), is either imported or
// refused with InputError naming the file; never a crash, an out-of-bounds access, a leak of
// the error contract or an allocation past libFuzzer's limits.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "svolod/baker/error.h"
#include "svolod/baker/import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path =
      "/tmp/svolod-fuzz-import-" + std::to_string(getpid()) + SVOLOD_FUZZ_EXTENSION;
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    const svolod::baker::PolyMesh mesh = svolod::baker::ImportMesh(path);
    (void)mesh;
  } catch (const svolod::baker::InputError& e) {
    if (std::string(e.what()).rfind(path + ": ", 0) != 0) __builtin_trap();  // names the file
  }
  return 0;
}
