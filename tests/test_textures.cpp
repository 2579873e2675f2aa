// Textured triangles at render time (runtime/render_scene.h, runtime/src/render/texture_lookup.h):
//  - RenderScene::Intersect looks a triangle's textures up at the hit's interpolated UV with the
//    baker's conventions: OBJ-style UVs (v up, (0, 0) the image's bottom-left), 8-bit base colour
//    linearized from sRGB and multiplying base_color, roughness and metallic files taken as data
//    (first channel replaces), glTF metallic_roughness (G, B multiply), results clamped to [0, 1];
//  - the ray cone's footprint widens the filter (a wide cone averages a checker);
//  - missing files and absent UVs keep the constants;
//  - a render under a constant environment follows the texture: each quadrant of a textured quad
//    matches a render of constant quads of the expected linear colours.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "support/file_bytes.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "svolod/runtime/disney_brdf.h"
#include "svolod/runtime/path_tracer.h"
#include "svolod/runtime/render_scene.h"

namespace svolod::runtime {
namespace {

// The baker's sRGB decoding (baker/src/texture_cache.cpp).
float SrgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}
float Lin8(int v) {
  return SrgbToLinear(static_cast<float>(v) / 255.0f);
}

// Writes a w x h image with `channels` channels, texel(x, y) with y = 0 the top row.
void WriteImage(const std::filesystem::path& path, int w, int h, int channels, OIIO::TypeDesc type,
                const std::function<std::array<float, 4>(int, int)>& texel) {
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  const OIIO::ImageSpec spec(w, h, channels, type);
  ASSERT_TRUE(out->open(path.string(), spec));
  std::vector<float> pixels;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto t = texel(x, y);
      for (int c = 0; c < channels; ++c) pixels.push_back(t[static_cast<std::size_t>(c)]);
    }
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
  ASSERT_TRUE(out->close());
}

DisneyTextures Files(std::string base_color, std::string roughness = "", std::string metallic = "",
                     std::string metallic_roughness = "") {
  DisneyTextures t;
  t.base_color = std::move(base_color);
  t.roughness = std::move(roughness);
  t.metallic = std::move(metallic);
  t.metallic_roughness = std::move(metallic_roughness);
  return t;
}

// The quad [-1, 1]^2 at z = 0 facing +Z, UV (0, 0) at (-1, -1) and (1, 1) at (1, 1).
void AddTexturedQuad(RenderScene& scene, const DisneyMaterial& m, const DisneyTextures& t,
                     bool with_uvs = true) {
  const std::vector<Vec3f> p = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  const std::vector<std::array<std::uint32_t, 3>> tri = {{0, 1, 2}, {0, 2, 3}};
  const std::vector<Vec2f> uv = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  std::vector<Vec2f> corner_uvs = with_uvs ? uv : std::vector<Vec2f>{};
  scene.AddTriangles(p, {}, tri, {}, {&m, 1}, Transform::Identity(), corner_uvs, {&t, 1});
}

// The material at UV (u, v) of the quad, seen straight down -Z with a cone of width `width`.
DisneyMaterial At(const RenderScene& scene, float u, float v, float width = 0) {
  SceneRay ray;
  ray.origin = {2 * u - 1, 2 * v - 1, 3};
  ray.direction = {0, 0, -1};
  ray.width = width;
  const auto hit = scene.Intersect(ray);
  EXPECT_TRUE(hit);
  return hit ? hit->material : DisneyMaterial{};
}

// 16 x 16, one 8-bit colour per quadrant (8 x 8 texels each).
constexpr int kTopLeft[3] = {200, 10, 30}, kTopRight[3] = {20, 180, 60},
              kBottomLeft[3] = {90, 40, 250}, kBottomRight[3] = {128, 64, 255};
void WriteQuadrants(const std::filesystem::path& path) {
  WriteImage(path, 16, 16, 3, OIIO::TypeDesc::UINT8, [](int x, int y) {
    const int* c = y < 8 ? (x < 8 ? kTopLeft : kTopRight) : (x < 8 ? kBottomLeft : kBottomRight);
    return std::array<float, 4>{static_cast<float>(c[0]) / 255.0f,
                                static_cast<float>(c[1]) / 255.0f,
                                static_cast<float>(c[2]) / 255.0f, 1};
  });
}

TEST(TexturedTriangles, BaseColourFollowsUvsAndIsLinearizedFromSrgb) {
  const test_support::TempDir dir;
  const auto path = dir.path() / "quadrants.png";
  WriteQuadrants(path);
  RenderScene scene;
  DisneyMaterial m;
  m.base_color = {0.5f, 1.0f, 0.25f};
  AddTexturedQuad(scene, m, Files(path.string()));
  scene.Commit();
  const struct {
    float u, v;
    const int* texel;
  } cases[] = {{0.25f, 0.75f, kTopLeft},
               {0.75f, 0.75f, kTopRight},
               {0.25f, 0.25f, kBottomLeft},
               {0.75f, 0.25f, kBottomRight}};
  for (const auto& c : cases) {
    const DisneyMaterial got = At(scene, c.u, c.v);
    const Vec3f want{m.base_color[0] * Lin8(c.texel[0]), m.base_color[1] * Lin8(c.texel[1]),
                     m.base_color[2] * Lin8(c.texel[2])};
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(got.base_color[k], want[k], 1e-4f) << "uv " << c.u << " " << c.v << " ch " << k;
    EXPECT_EQ(got.roughness, m.roughness);
    EXPECT_EQ(got.metallic, m.metallic);
  }
  // Linearized, not the encoded value: 8-bit 128 (0.502 encoded) is 0.2158 linear.
  EXPECT_NEAR(At(scene, 0.75f, 0.25f).base_color[0], 0.5f * 0.2158f, 1e-4f);
}

TEST(TexturedTriangles, RoughnessMetallicAndGltfMetallicRoughnessAreData) {
  const test_support::TempDir dir;
  const auto rough = dir.path() / "rough.exr", metal = dir.path() / "metal.png",
             packed = dir.path() / "mr.png";
  WriteImage(rough, 4, 4, 1, OIIO::TypeDesc::FLOAT, [](int, int) {
    return std::array<float, 4>{0.3f, 0, 0, 0};
  });
  WriteImage(metal, 4, 4, 1, OIIO::TypeDesc::UINT8, [](int, int) {
    return std::array<float, 4>{128 / 255.0f, 0, 0, 0};
  });
  WriteImage(packed, 4, 4, 3, OIIO::TypeDesc::UINT8, [](int, int) {
    return std::array<float, 4>{1, 64 / 255.0f, 192 / 255.0f, 0};
  });
  DisneyMaterial m;
  m.roughness = 0.8f;
  m.metallic = 0.5f;
  {
    RenderScene scene;
    AddTexturedQuad(scene, m, Files("", rough.string(), metal.string()));
    scene.Commit();
    const DisneyMaterial got = At(scene, 0.4f, 0.6f);
    EXPECT_NEAR(got.roughness, 0.3f, 1e-5f);                 // replaces, float file: linear
    EXPECT_NEAR(got.metallic, 128 / 255.0f, 1e-4f);          // replaces, 8-bit data not linearized
    EXPECT_NEAR(got.base_color[0], m.base_color[0], 1e-6f);  // untouched
  }
  {
    RenderScene scene;
    AddTexturedQuad(scene, m, Files("", "", "", packed.string()));
    scene.Commit();
    const DisneyMaterial got = At(scene, 0.4f, 0.6f);
    EXPECT_NEAR(got.roughness, 0.8f * 64 / 255.0f, 1e-4f);  // green multiplies roughness
    EXPECT_NEAR(got.metallic, 0.5f * 192 / 255.0f, 1e-4f);  // blue multiplies metallic
  }
}

TEST(TexturedTriangles, WideFootprintAveragesTheTexture) {
  const test_support::TempDir dir;
  const auto path = dir.path() / "checker.exr";
  // 4 x 4 blocks of 4 x 4 texels, alternating 0 and 1 (float: no sRGB decoding).
  WriteImage(path, 16, 16, 3, OIIO::TypeDesc::FLOAT, [](int x, int y) {
    const float c = ((x / 4 + y / 4) % 2) ? 1.0f : 0.0f;
    return std::array<float, 4>{c, c, c, 0};
  });
  RenderScene scene;
  DisneyMaterial m;
  m.base_color = {1, 1, 1};
  AddTexturedQuad(scene, m, Files(path.string()));
  scene.Commit();
  // Block centres: u = 0.125 is block column 0; v = 0.875 is image row block 0 (top).
  EXPECT_NEAR(At(scene, 0.125f, 0.875f).base_color[0], 0.0f, 1e-4f);
  EXPECT_NEAR(At(scene, 0.375f, 0.875f).base_color[0], 1.0f, 1e-4f);
  // A cone as wide as the quad (2 world units = 1 UV unit) sees the average.
  EXPECT_NEAR(At(scene, 0.375f, 0.875f, 2.0f).base_color[0], 0.5f, 0.1f);
}

TEST(TexturedTriangles, MissingFilesAndAbsentUvsKeepTheConstants) {
  const test_support::TempDir dir;
  const auto path = dir.path() / "quadrants.png";
  WriteQuadrants(path);
  DisneyMaterial m;
  m.base_color = {0.3f, 0.6f, 0.9f};
  m.roughness = 0.7f;
  {
    RenderScene scene;
    AddTexturedQuad(
        scene, m,
        Files((dir.path() / "missing.png").string(), (dir.path() / "missing.exr").string()));
    scene.Commit();
    const DisneyMaterial got = At(scene, 0.25f, 0.75f);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(got.base_color[k], m.base_color[k]);
    EXPECT_EQ(got.roughness, m.roughness);
  }
  {
    RenderScene scene;
    AddTexturedQuad(scene, m, Files(path.string()), /*with_uvs=*/false);
    scene.Commit();
    const DisneyMaterial got = At(scene, 0.25f, 0.75f);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(got.base_color[k], m.base_color[k]);
  }
}

// Mean of one channel over the pixels [x0, x1) x [y0, y1) and its standard error.
struct RegionStats {
  double mean = 0, se = 0;
};
RegionStats Region(const Image& image, int channel, int x0, int x1, int y0, int y1) {
  std::vector<double> v;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      v.push_back(image.rgb[3 * static_cast<std::size_t>(y * image.width + x) +
                            static_cast<std::size_t>(channel)]);
  double sum = 0, sq = 0;
  for (double x : v) sum += x;
  const double n = static_cast<double>(v.size()), mean = sum / n;
  for (double x : v) sq += (x - mean) * (x - mean);
  return {mean, std::sqrt(sq / (n - 1) / n)};
}

TEST(TexturedTriangles, RenderFollowsTheTextureLikeConstantQuads) {
  const test_support::TempDir dir;
  const auto path = dir.path() / "quadrants.png";
  WriteQuadrants(path);
  DisneyMaterial m;
  m.base_color = {1, 1, 1};
  m.specular = 0;
  RenderScene textured;
  AddTexturedQuad(textured, m, Files(path.string()));
  textured.Commit();
  // The reference: four constant quads of the expected linear colours.
  RenderScene reference;
  for (int q = 0; q < 4; ++q) {
    const bool right = q & 1, top = q & 2;
    const int* c = top ? (right ? kTopRight : kTopLeft) : (right ? kBottomRight : kBottomLeft);
    DisneyMaterial mq = m;
    mq.base_color = {Lin8(c[0]), Lin8(c[1]), Lin8(c[2])};
    const float x0 = right ? 0.0f : -1.0f, y0 = top ? 0.0f : -1.0f;
    const std::vector<Vec3f> p = {
        {x0, y0, 0}, {x0 + 1, y0, 0}, {x0 + 1, y0 + 1, 0}, {x0, y0 + 1, 0}};
    const std::vector<std::array<std::uint32_t, 3>> tri = {{0, 1, 2}, {0, 2, 3}};
    reference.AddTriangles(p, {}, tri, {}, {&mq, 1}, Transform::Identity());
  }
  reference.Commit();
  Camera camera;
  camera.eye = {0, 0, 5};
  camera.target = {0, 0, 0};
  camera.up = {0, 1, 0};
  camera.vertical_fov_degrees = 20;  // sees [-0.88, 0.88]^2 of the quad
  RenderSettings s;
  s.width = s.height = 32;
  s.spp = 16;
  s.max_bounces = 1;
  const Environment env = Environment::Constant({1, 1, 1});
  s.seed = 1;
  const Image a = RenderImage(textured, camera, env, Sun{}, s);
  s.seed = 2;
  const Image b = RenderImage(reference, camera, env, Sun{}, s);
  // Quadrant interiors (image rows from the top), away from the filter's blend at the seams.
  const struct {
    int x0, y0;
    const int* texel;
  } quadrants[] = {
      {4, 4, kTopLeft}, {20, 4, kTopRight}, {4, 20, kBottomLeft}, {20, 20, kBottomRight}};
  for (const auto& q : quadrants)
    for (int c = 0; c < 3; ++c) {
      const RegionStats ra = Region(a, c, q.x0, q.x0 + 8, q.y0, q.y0 + 8);
      const RegionStats rb = Region(b, c, q.x0, q.x0 + 8, q.y0, q.y0 + 8);
      EXPECT_NEAR(ra.mean, rb.mean, 5 * std::hypot(ra.se, rb.se) + 2e-3)
          << "quadrant at " << q.x0 << "," << q.y0 << " channel " << c;
    }
  // Left vs right in red (top row): 200 vs 20 encoded, linear 0.578 vs 0.0070.
  const double left = Region(a, 0, 4, 12, 4, 12).mean, right = Region(a, 0, 20, 28, 4, 12).mean;
  EXPECT_GT(left, 20 * right);
}

}  // namespace
}  // namespace svolod::runtime
