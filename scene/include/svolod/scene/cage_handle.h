// A mesh asset's cage, held, or imported again when asked for. A scene rendered at lambda 1
// draws most of its meshes from cached SVOs and never needs their cages: loaded with
// CageResidency::kOnDemand (scene.h), it keeps of each cage only what the selection, the memory
// prediction and the cache keys read (MeshAsset's bounds, counts and content hash), and imports
// the cage when a group bakes it or renders it as triangles.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "svolod/baker/mesh.h"

namespace svolod::scene {

class CageHandle {
 public:
  using Import = std::function<std::shared_ptr<const baker::PolyMesh>()>;

  CageHandle();                               // an empty cage, held
  explicit CageHandle(baker::PolyMesh cage);  // held for good
  // Imported by `import` when first asked for and held until Release. Copies share one cage.
  explicit CageHandle(Import import);

  // The cage, imported once however many threads ask at once. Throws what the import throws.
  std::shared_ptr<const baker::PolyMesh> Get() const;
  // Drops an on-demand cage (whoever holds a Get() keeps theirs); a cage held for good stays.
  void Release() const;
  bool resident() const;
  bool on_demand() const;

 private:
  struct State;
  std::shared_ptr<State> state_;
};

}  // namespace svolod::scene
