#include "svolod/scene/cage_handle.h"

#include <oneapi/tbb/task_arena.h>

#include <mutex>

namespace svolod::scene {

struct CageHandle::State {
  Import import;  // empty: held for good
  std::mutex mutex;
  std::shared_ptr<const baker::PolyMesh> cage;
};

CageHandle::CageHandle() : CageHandle(baker::PolyMesh{}) {}

CageHandle::CageHandle(baker::PolyMesh cage) : state_(std::make_shared<State>()) {
  state_->cage = std::make_shared<const baker::PolyMesh>(std::move(cage));
}

CageHandle::CageHandle(Import import) : state_(std::make_shared<State>()) {
  state_->import = std::move(import);
}

std::shared_ptr<const baker::PolyMesh> CageHandle::Get() const {
  const std::lock_guard<std::mutex> lock(state_->mutex);
  // Isolated: an import that runs TBB loops of its own (none of svolod's importers does today; a
  // caller's Import may) would let a thread waiting in one take an outer task that asks for this
  // cage, or one whose mutex another such thread holds, while it holds this mutex: a deadlock.
  if (!state_->cage)
    oneapi::tbb::this_task_arena::isolate([&] { state_->cage = state_->import(); });
  return state_->cage;
}

void CageHandle::Release() const {
  const std::lock_guard<std::mutex> lock(state_->mutex);
  if (state_->import) state_->cage.reset();
}

bool CageHandle::resident() const {
  const std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->cage != nullptr;
}

bool CageHandle::on_demand() const {
  return static_cast<bool>(state_->import);
}

}  // namespace svolod::scene
