#include "svolod/scene/lod_selection.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace svolod::scene {

namespace {

void Normalize3(double v[3]) {
  const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (len > 0)
    for (int a = 0; a < 3; ++a) v[a] /= len;
}

Box3d EmptyBox() {
  Box3d b;
  for (int a = 0; a < 3; ++a) b.min[a] = 1e300, b.max[a] = -1e300;
  return b;
}

void Grow(Box3d& b, const Box3d& other) {
  for (int a = 0; a < 3; ++a) {
    b.min[a] = std::min(b.min[a], other.min[a]);
    b.max[a] = std::max(b.max[a], other.max[a]);
  }
}

bool IsEmpty(const Box3d& b) {
  return b.min[0] > b.max[0];
}

// The selection's working state: per-node effective mode and lambda (inheritance resolved),
// subtree boxes, and whether a subtree may be baked as a whole.
class Selector {
 public:
  Selector(std::span<const LodNode> nodes, std::span<const LodItem> items, const LodView& view,
           const LodSettings& settings)
      : nodes_(nodes),
        items_(items),
        view_(view),
        settings_(settings),
        mode_(nodes.size(), LodMode::kAuto),
        lambda_(nodes.size(), settings.lambda),
        box_(nodes.size(), EmptyBox()),
        whole_(nodes.size(), true),
        state_(nodes.size(), 0) {}

  void Resolve(int n, LodMode parent_mode, double parent_lambda) {
    auto& state = state_[static_cast<std::size_t>(n)];
    if (state != 0) return;  // shared or cyclic links are the scene reader's to refuse
    state = 1;
    const LodNode& node = nodes_[static_cast<std::size_t>(n)];
    const auto i = static_cast<std::size_t>(n);
    mode_[i] = node.mode == LodMode::kInherit ? parent_mode : node.mode;
    lambda_[i] = node.lambda >= 0 ? node.lambda : parent_lambda;
    bool whole = mode_[i] != LodMode::kNever;
    for (int item : node.items) {
      Grow(box_[i], items_[static_cast<std::size_t>(item)].box);
      whole = whole && items_[static_cast<std::size_t>(item)].bakeable;
    }
    for (int c : node.children) {
      Resolve(c, mode_[i], lambda_[i]);
      Grow(box_[i], box_[static_cast<std::size_t>(c)]);
      // A child with its own settings is decided on its own, never inside its parent's group.
      whole = whole && whole_[static_cast<std::size_t>(c)] && !Overrides(c);
    }
    whole_[i] = whole;
  }

  // Step one, in the logical hierarchy.
  void Select(int n) {
    const auto i = static_cast<std::size_t>(n);
    const LodNode& node = nodes_[i];
    if (IsEmpty(box_[i])) return;
    if (mode_[i] == LodMode::kNever) {
      for (int item : node.items) out_.triangle_items.push_back(item);
      for (int c : node.children) Select(c);
      return;
    }
    if (mode_[i] == LodMode::kAlways) {
      LodGroup g;
      g.node = n;
      g.forced = true;
      CollectAlways(n, g.items);
      if (g.items.empty()) return;
      g.box = BoxOf(g.items);
      TestGroup(view_, settings_, lambda_[i], g);
      out_.groups.push_back(std::move(g));
      return;
    }
    if (whole_[i]) {
      LodGroup g;
      g.node = n;
      g.box = box_[i];
      if (TestGroup(view_, settings_, lambda_[i], g)) {
        CollectAll(n, g.items);
        out_.groups.push_back(std::move(g));
        return;
      }
    }
    Aggregate(n);
  }

  LodSelection Take() { return std::move(out_); }

 private:
  // An element of the spatial hierarchy H_spa over a node's first descendants.
  struct Element {
    bool is_node;
    int id;
    Box3d box;
  };

  bool Overrides(int n) const {
    const LodNode& node = nodes_[static_cast<std::size_t>(n)];
    return node.mode != LodMode::kInherit || node.lambda >= 0;
  }

  // Step two: H_spa over the children and own items of a node that failed.
  void Aggregate(int n) {
    const auto i = static_cast<std::size_t>(n);
    const LodNode& node = nodes_[i];
    std::vector<Element> elements;
    for (int c : node.children) {
      const auto ci = static_cast<std::size_t>(c);
      if (IsEmpty(box_[ci])) continue;
      if (Overrides(c) || !whole_[ci])
        Select(c);  // decided on its own (or it holds what may not be baked)
      else
        elements.push_back({true, c, box_[ci]});
    }
    for (int item : node.items) {
      const LodItem& it = items_[static_cast<std::size_t>(item)];
      if (it.bakeable)
        elements.push_back({false, item, it.box});
      else
        out_.triangle_items.push_back(item);
    }
    // When nothing was pulled out, the whole set is the node that just failed: no retest.
    const bool all = elements.size() == node.children.size() + node.items.size();
    Visit(n, elements, 0, elements.size(), /*skip_test=*/all && whole_[i]);
  }

  // Top-down through a median-split hierarchy over elements[begin, end): a spatial node whose
  // elements pass together is one group; a single element goes back to the logical hierarchy.
  void Visit(int n, std::vector<Element>& elements, std::size_t begin, std::size_t end,
             bool skip_test) {
    if (end <= begin) return;
    const double lambda = lambda_[static_cast<std::size_t>(n)];
    if (end - begin == 1) {
      const Element& e = elements[begin];
      if (e.is_node) {
        Select(e.id);
        return;
      }
      LodGroup g;
      g.node = n;
      g.box = e.box;
      g.items = {e.id};
      if (TestGroup(view_, settings_, lambda, g))
        out_.groups.push_back(std::move(g));
      else
        out_.triangle_items.push_back(e.id);
      return;
    }
    Box3d box = EmptyBox();
    Box3d centroids = EmptyBox();
    for (std::size_t k = begin; k < end; ++k) {
      Grow(box, elements[k].box);
      Box3d c;
      for (int a = 0; a < 3; ++a)
        c.min[a] = c.max[a] = 0.5 * (elements[k].box.min[a] + elements[k].box.max[a]);
      Grow(centroids, c);
    }
    if (!skip_test) {
      LodGroup g;
      g.node = n;
      g.box = box;
      if (TestGroup(view_, settings_, lambda, g)) {
        for (std::size_t k = begin; k < end; ++k) {
          if (elements[k].is_node)
            CollectAll(elements[k].id, g.items);
          else
            g.items.push_back(elements[k].id);
        }
        out_.groups.push_back(std::move(g));
        return;
      }
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (centroids.max[a] - centroids.min[a] > centroids.max[axis] - centroids.min[axis]) axis = a;
    const std::size_t mid = begin + (end - begin) / 2;
    const auto centre = [axis](const Element& e) { return e.box.min[axis] + e.box.max[axis]; };
    std::nth_element(elements.begin() + static_cast<std::ptrdiff_t>(begin),
                     elements.begin() + static_cast<std::ptrdiff_t>(mid),
                     elements.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](const Element& a, const Element& b) {
                       // Ties broken by identity so the split, and the groups, are deterministic.
                       return centre(a) != centre(b)
                                  ? centre(a) < centre(b)
                                  : std::pair(a.is_node, a.id) < std::pair(b.is_node, b.id);
                     });
    Visit(n, elements, begin, mid, false);
    Visit(n, elements, mid, end, false);
  }

  void CollectAll(int n, std::vector<int>& out) const {
    const LodNode& node = nodes_[static_cast<std::size_t>(n)];
    out.insert(out.end(), node.items.begin(), node.items.end());
    for (int c : node.children) CollectAll(c, out);
  }

  // "always": everything below that may be baked, except subtrees that say "never" themselves
  // (rendered as triangles) — the nearest override wins.
  void CollectAlways(int n, std::vector<int>& out) {
    const LodNode& node = nodes_[static_cast<std::size_t>(n)];
    if (mode_[static_cast<std::size_t>(n)] == LodMode::kNever) {
      Select(n);
      return;
    }
    for (int item : node.items) {
      if (items_[static_cast<std::size_t>(item)].bakeable)
        out.push_back(item);
      else
        out_.triangle_items.push_back(item);
    }
    for (int c : node.children) CollectAlways(c, out);
  }

  Box3d BoxOf(const std::vector<int>& items) const {
    Box3d b = EmptyBox();
    for (int item : items) Grow(b, items_[static_cast<std::size_t>(item)].box);
    return b;
  }

  std::span<const LodNode> nodes_;
  std::span<const LodItem> items_;
  const LodView& view_;
  const LodSettings& settings_;
  std::vector<LodMode> mode_;
  std::vector<double> lambda_;
  std::vector<Box3d> box_;
  std::vector<bool> whole_;
  std::vector<int> state_;
  LodSelection out_;
};

}  // namespace

LodView MakeLodView(const runtime::Camera& camera, int width, int height) {
  LodView v;
  const Vec3f f = Normalize(camera.target - camera.eye);
  const Vec3f r = Normalize(Cross(f, camera.up));
  const Vec3f u = Cross(r, f);
  for (int a = 0; a < 3; ++a) {
    v.pinhole.eye[a] = camera.eye[a];
    v.forward[a] = f[a], v.right[a] = r[a], v.up[a] = u[a];
  }
  Normalize3(v.forward), Normalize3(v.right), Normalize3(v.up);
  v.pinhole.vertical_fov_radians = camera.vertical_fov_degrees * M_PI / 180;
  v.pinhole.image_height = static_cast<std::uint32_t>(std::max(height, 1));
  v.tan_half_y = std::tan(0.5 * v.pinhole.vertical_fov_radians);
  v.tan_half_x = v.tan_half_y * static_cast<double>(std::max(width, 1)) / std::max(height, 1);
  return v;
}

bool OutsideFrustum(const LodView& view, const Box3d& box) {
  // Inward normals of the four side planes through the eye, and the near plane at the eye.
  double planes[5][3];
  for (int a = 0; a < 3; ++a) {
    planes[0][a] = view.forward[a] * view.tan_half_x + view.right[a];
    planes[1][a] = view.forward[a] * view.tan_half_x - view.right[a];
    planes[2][a] = view.forward[a] * view.tan_half_y + view.up[a];
    planes[3][a] = view.forward[a] * view.tan_half_y - view.up[a];
    planes[4][a] = view.forward[a];
  }
  for (const auto& n : planes) {
    bool all_outside = true;
    for (int corner = 0; corner < 8 && all_outside; ++corner) {
      double d = 0;
      for (int a = 0; a < 3; ++a)
        d += n[a] * (((corner >> a) & 1 ? box.max[a] : box.min[a]) - view.pinhole.eye[a]);
      all_outside = d < 0;
    }
    if (all_outside) return true;
  }
  return false;
}

bool TestGroup(const LodView& view, const LodSettings& settings, double lambda, LodGroup& group) {
  group.vres = RequiredResolution(view.pinhole, group.box);  // Eq. (1)
  group.offscreen = OutsideFrustum(view, group.box);
  group.lambda = lambda * (group.offscreen ? settings.offscreen_multiplier : 1);
  const auto vmax = static_cast<std::uint32_t>(std::max(1.0, settings.vmax));
  group.bake_vres = BakeResolution(group.vres, group.lambda, vmax);
  return group.lambda > 0 && PassesLodTest(group.vres, group.lambda, settings.vmax);  // (2)
}

LodSelection SelectLod(std::span<const LodNode> nodes, std::span<const int> roots,
                       std::span<const LodItem> items, const LodView& view,
                       const LodSettings& settings) {
  if (!(settings.lambda > 0)) {  // the ground truth: nothing is baked
    LodSelection all;
    all.triangle_items.resize(items.size());
    std::iota(all.triangle_items.begin(), all.triangle_items.end(), 0);
    return all;
  }
  if (roots.size() == 1) {
    Selector selector(nodes, items, view, settings);
    selector.Resolve(roots[0], LodMode::kAuto, settings.lambda);
    selector.Select(roots[0]);
    return selector.Take();
  }
  // A virtual root over the scene's roots, so the roots aggregate like any siblings.
  std::vector<LodNode> with_root(nodes.begin(), nodes.end());
  LodNode root;
  root.children.assign(roots.begin(), roots.end());
  root.mode = LodMode::kAuto;
  root.lambda = settings.lambda;
  with_root.push_back(root);
  const int root_id = static_cast<int>(with_root.size() - 1);
  Selector selector(with_root, items, view, settings);
  selector.Resolve(root_id, LodMode::kAuto, settings.lambda);
  selector.Select(root_id);
  LodSelection out = selector.Take();
  for (LodGroup& g : out.groups)
    if (g.node == root_id) g.node = -1;
  return out;
}

}  // namespace svolod::scene
